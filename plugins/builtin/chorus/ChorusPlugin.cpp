// org.segue.chorus: a stereo chorus.
//
// Each channel reads its own delay line at delay_ms + depth_ms * sin(2 pi rate_hz t + phase) (cubic
// interpolation), the right channel's LFO spread_deg ahead of the left one's; out = (1 - mix) x + mix w,
// and feedback * w goes back into the line. One LFO (a phase in [0, 1) advanced per frame) per instance,
// held at 0 after a reset until the first non-zero input frame: the lines are empty until then, and a
// wake-up from sleep (a reset) then gives the same output whatever frame the host's block started on.
#include "common/Builtin.h"
#include "common/DelayLine.h"

#include <algorithm>
#include <array>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;

enum : uint32_t { kRateHz, kDepthMs, kDelayMs, kFeedback, kMix, kSpreadDeg, kBypass };

const char* const kFeatures[] = {SEGUE_FEATURE_CHORUS, SEGUE_FEATURE_STEREO, nullptr};
constexpr int kChannels = 2;
constexpr double kMaxDelayMs = 25.0, kMaxDepthMs = 8.0, kMaxFeedback = 0.7;

class ChorusPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit ChorusPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::numberParam(kRateHz, "rate_hz", "Hz", 0.05, 5.0, 0.8));
        addParam(sdk::numberParam(kDepthMs, "depth_ms", "ms", 0.0, kMaxDepthMs, 2.5));
        addParam(sdk::numberParam(kDelayMs, "delay_ms", "ms", 2.0, kMaxDelayMs, 10.0));
        addParam(sdk::numberParam(kFeedback, "feedback", "", 0.0, kMaxFeedback, 0.0));
        addParam(sdk::numberParam(kMix, "mix", "", 0.0, 1.0, 0.5));
        addParam(sdk::numberParam(kSpreadDeg, "spread_deg", "deg", 0.0, 180.0, 90.0));
        addParam(sdk::bypassParam(kBypass));
        setAudioPorts(kChannels, kChannels, true);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        const double maxFrames = (kMaxDelayMs + kMaxDepthMs) * sampleRate / 1000.0;
        for (DelayLine& line : m_lines)
            line.allocate(size_t(std::ceil(maxFrames)) + 4);
        for (sdk::LinearSmoother* s : {&m_depth, &m_delay, &m_feedback, &m_mix, &m_spread})
            s->setLength(sampleRate, 0.020);
        return true;
    }
    void reset() noexcept override {
        for (DelayLine& line : m_lines)
            line.clear();
        m_phase = 0.0;
        m_lfoRunning = false;
        for (sdk::LinearSmoother* s : {&m_depth, &m_delay, &m_feedback, &m_mix, &m_spread})
            s->snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        const double framesPerMs = sampleRate() / 1000.0;
        switch (id) {
        case kRateHz:
            m_step = value / sampleRate();
            break;
        case kDepthMs:
            m_depth.setTarget(value * framesPerMs);
            break;
        case kDelayMs:
            m_delay.setTarget(value * framesPerMs);
            break;
        case kFeedback:
            m_feedback.setTarget(value);
            break;
        case kMix:
            m_mix.setTarget(value);
            break;
        case kSpreadDeg:
            m_spread.setTarget(value / 360.0);
            break;
        default:
            break;
        }
    }
    uint32_t tailFrames() const noexcept override {
        // The longest path through the line, repeated until feedback^n < 10^-6, plus the 20 ms glide.
        // From the target only: it changes at events, never while the input stays silent, so the frame
        // the helper sleeps at does not depend on the host's blocks.
        const double feedback = m_feedback.target();
        const double repeats = feedback <= 0.0 ? 1.0 : std::ceil(std::log(1e-6) / std::log(feedback)) + 1.0;
        const double longest = (kMaxDelayMs + kMaxDepthMs) * sampleRate() / 1000.0 + 4.0;
        return uint32_t(std::ceil((repeats + 1.0) * longest + 0.020 * sampleRate())) + 64;
    }

    void render(const AudioBlock& block) override {
        const float* in[kChannels] = {block.in(0), block.in(1)};
        float* out[kChannels] = {block.out(0), block.out(1)};
        constexpr double twoPi = 2.0 * std::numbers::pi;
        for (uint32_t i = 0; i < block.frames; ++i) {
            const double depth = m_depth.next(), delay = m_delay.next(), feedback = m_feedback.next();
            const double mix = m_mix.next(), spread = m_spread.next();
            m_lfoRunning = m_lfoRunning || in[0][i] != 0.0f || in[1][i] != 0.0f;
            const double lfo[kChannels] = {std::sin(twoPi * m_phase), std::sin(twoPi * (m_phase + spread))};
            if (m_lfoRunning) m_phase += m_step;
            if (m_phase >= 1.0) m_phase -= 1.0;
            for (int c = 0; c < kChannels; ++c) {
                const double x = in[c][i];
                const double wet = m_lines[size_t(c)].readCubic(delay + depth * lfo[c]);
                m_lines[size_t(c)].write(float(dsp::flushTiny(x + feedback * wet)));
                out[c][i] = float((1.0 - mix) * x + mix * wet);
            }
        }
    }

    std::array<DelayLine, kChannels> m_lines;
    double m_phase = 0.0, m_step = 0.0;
    bool m_lfoRunning = false; // since the last reset, a non-zero input frame came
    sdk::LinearSmoother m_depth, m_delay, m_feedback, m_mix, m_spread;
};

const segue_plugin_descriptor ChorusPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT,       "org.segue.chorus",  "Segue Chorus", kVendor, kVersion,
    "Stereo modulated-delay chorus", SEGUE_PLUGIN_EFFECT, kFeatures};

} // namespace

const segue_plugin_factory* chorusFactory() {
    return sdk::factoryOf<ChorusPlugin>();
}

} // namespace segue::builtin
