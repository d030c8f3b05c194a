// org.segue.delay: a stereo feedback delay with tempo sync.
//
// Each channel: out = (1 - mix) x + mix w, where w is the line read `delay` frames back and the line is
// fed x + feedback * lowpass(w): the first echo is the input exactly (at the delay's frame), later ones
// are darkened by the one-pole damping lowpass in the loop.
//
// The delay is time_ms, or with sync set a note value at the host's tempo: 60 / tempo_bpm seconds per
// quarter note times the note's length in quarter notes (1/8 = 0.5, dotted 1/8 = 0.75, 1/8 triplet =
// 1/3). The tempo comes from the transport events (120 bpm until the first one). The delay glides to a
// new value over 50 ms (the read position moves, fractional positions are interpolated linearly), so
// automation and tempo changes do not click. At most 4 s: longer synced values are clamped.
#include "common/Builtin.h"
#include "common/DelayLine.h"

#include <algorithm>
#include <array>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;

enum : uint32_t { kTimeMs, kSync, kFeedback, kMix, kDampingHz, kBypass };

const char* const kFeatures[] = {SEGUE_FEATURE_DELAY, SEGUE_FEATURE_STEREO, nullptr};
constexpr int kChannels = 2;
constexpr double kMaxDelaySeconds = 4.0;
constexpr double kDefaultTempoBpm = 120.0;

// Sync choices and their length in quarter notes (index 0: off).
constexpr std::array<double, 11> kSyncBeats{0.0,  4.0, 2.0,       1.5,  1.0,  2.0 / 3.0,
                                            0.75, 0.5, 1.0 / 3.0, 0.25, 0.125};

class DelayPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit DelayPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::numberParam(kTimeMs, "time_ms", "ms", 1.0, 2000.0, 375.0));
        addParam(sdk::enumParam(
            kSync, "sync",
            {"off", "1/1", "1/2", "1/4d", "1/4", "1/4t", "1/8d", "1/8", "1/8t", "1/16", "1/32"}));
        addParam(sdk::numberParam(kFeedback, "feedback", "", 0.0, 0.95, 0.35));
        addParam(sdk::numberParam(kMix, "mix", "", 0.0, 1.0, 0.3));
        addParam(sdk::numberParam(kDampingHz, "damping_hz", "Hz", 500.0, 20000.0, 8000.0));
        addParam(sdk::bypassParam(kBypass));
        setAudioPorts(kChannels, kChannels, true);
    }

    // [any] The delay in frames for these settings (what the plug-in glides to).
    static double delayFrames(double timeMs, int sync, double tempoBpm, double sampleRate) noexcept {
        const double seconds = sync <= 0 ? timeMs / 1000.0 : 60.0 / tempoBpm * kSyncBeats[size_t(sync)];
        const double frames = std::clamp(seconds, 1.0 / sampleRate, kMaxDelaySeconds) * sampleRate;
        // Rounding of 60 / bpm x beats x rate must not turn a whole number of frames into an interpolated
        // read: within a millionth of a frame of a whole number, it is that number.
        const double whole = std::round(frames);
        return std::fabs(frames - whole) < 1e-6 ? whole : frames;
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        for (DelayLine& line : m_lines)
            line.allocate(size_t(std::ceil(kMaxDelaySeconds * sampleRate)) + 2);
        m_delay.setLength(sampleRate, 0.050);
        m_mix.setLength(sampleRate, 0.010);
        m_feedback.setLength(sampleRate, 0.010);
        return true;
    }
    void reset() noexcept override {
        for (DelayLine& line : m_lines)
            line.clear();
        m_damp = {};
        m_delay.snap(), m_mix.snap(), m_feedback.snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        if (id == kMix)
            m_mix.setTarget(value);
        else if (id == kFeedback)
            m_feedback.setTarget(value);
        else if (id == kDampingHz)
            m_dampCoefficient =
                1.0 - std::exp(-2.0 * std::numbers::pi * std::min(value, 0.45 * sampleRate()) / sampleRate());
        updateDelay();
    }
    void transport(const segue_event_transport& t) noexcept override {
        if (std::isfinite(t.tempo_bpm) && t.tempo_bpm > 0.0) {
            m_tempoBpm = std::clamp(t.tempo_bpm, 1.0, 1000.0);
            updateDelay();
        }
    }
    void updateDelay() noexcept {
        m_delay.setTarget(delayFrames(param(kTimeMs), int(param(kSync)), m_tempoBpm, sampleRate()));
    }
    uint32_t tailFrames() const noexcept override {
        // Echo n has at most feedback^(n-1) of the input: -120 dB below full scale after n repeats, plus
        // the 50 ms glide of the time. From the targets only: they change at events, never while the
        // input stays silent, so the frame the helper sleeps at does not depend on the host's blocks.
        const double feedback = m_feedback.target();
        const double repeats = feedback <= 0.0 ? 1.0 : std::ceil(std::log(1e-6) / std::log(feedback)) + 1.0;
        const double longest = m_delay.target();
        return uint32_t(std::min((repeats + 1.0) * (longest + 1.0) + 0.050 * sampleRate(), 4.0e9)) + 64;
    }

    void render(const AudioBlock& block) override {
        const float* in[kChannels] = {block.in(0), block.in(1)};
        float* out[kChannels] = {block.out(0), block.out(1)};
        for (uint32_t i = 0; i < block.frames; ++i) {
            const double delay = m_delay.next();
            const double mix = m_mix.next();
            const double feedback = m_feedback.next();
            for (int c = 0; c < kChannels; ++c) {
                const double x = in[c][i];
                const double wet = m_lines[size_t(c)].readLinear(delay);
                double& damp = m_damp[size_t(c)];
                damp = dsp::flushTiny(damp + m_dampCoefficient * (wet - damp));
                m_lines[size_t(c)].write(float(dsp::flushTiny(x + feedback * damp)));
                out[c][i] = float((1.0 - mix) * x + mix * wet);
            }
        }
    }

    std::array<DelayLine, kChannels> m_lines;
    std::array<double, kChannels> m_damp{};
    double m_dampCoefficient = 0.5;
    double m_tempoBpm = kDefaultTempoBpm;
    sdk::LinearSmoother m_delay, m_mix, m_feedback;
};

const segue_plugin_descriptor DelayPlugin::descriptor = {SEGUE_PLUGIN_VERSION_INIT,
                                                         "org.segue.delay",
                                                         "Segue Delay",
                                                         kVendor,
                                                         kVersion,
                                                         "Stereo feedback delay with tempo sync",
                                                         SEGUE_PLUGIN_EFFECT,
                                                         kFeatures};

} // namespace

const segue_plugin_factory* delayFactory() {
    return sdk::factoryOf<DelayPlugin>();
}

} // namespace segue::builtin
