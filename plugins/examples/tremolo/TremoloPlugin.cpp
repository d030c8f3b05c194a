// org.example.tremolo: a third-party plug-in, written against the installed Segue plug-in SDK only.
//
// A tremolo: the signal's gain follows a sine LFO, gain = 1 - depth x (1 + sin(phase)) / 2, so depth 0
// leaves the signal untouched and depth 1 swings it between full level and silence. Rate and depth are
// smoothed over 20 ms; the LFO's phase is kept as a double and wrapped each cycle, so it does not drift.
// Stereo in, stereo out, no latency, no tail.
//
// Threads: see segue_plugin/cpp/Plugin.h ([main] construction and activate, [audio] render).
#include <segue_plugin/cpp/Factory.h>
#include <segue_plugin/cpp/Smoothing.h>

#include <cmath>

namespace {

enum : uint32_t { kRateHz, kDepth };

constexpr double kTwoPi = 6.283185307179586476925286766559;
const char* const kFeatures[] = {SEGUE_FEATURE_STEREO, nullptr};

class TremoloPlugin final : public segue::sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;
    static constexpr int kChannels = 2;

    explicit TremoloPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(segue::sdk::numberParam(kRateHz, "rate_hz", "Hz", 0.1, 20.0, 5.0));
        addParam(segue::sdk::numberParam(kDepth, "depth", "", 0.0, 1.0, 0.5));
        setAudioPorts(kChannels, kChannels, true);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        m_rate.setLength(sampleRate, 0.020);
        m_depth.setLength(sampleRate, 0.020);
        return true;
    }
    void reset() noexcept override {
        m_phase = 0.0;
        m_rate.setTarget(param(kRateHz));
        m_depth.setTarget(param(kDepth));
        m_rate.snap();
        m_depth.snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        if (id == kRateHz) m_rate.setTarget(value);
        if (id == kDepth) m_depth.setTarget(value);
    }
    void render(const segue::sdk::AudioBlock& block) override {
        const double rate = sampleRate();
        for (uint32_t i = 0; i < block.frames; ++i) {
            const double gain = 1.0 - m_depth.next() * 0.5 * (1.0 + std::sin(m_phase));
            m_phase += kTwoPi * m_rate.next() / rate;
            if (m_phase >= kTwoPi) m_phase -= kTwoPi;
            for (uint32_t c = 0; c < kChannels; ++c)
                block.out(c)[i] = float(gain * block.in(c)[i]);
        }
    }

    segue::sdk::LinearSmoother m_rate, m_depth;
    double m_phase = 0.0;
};

const segue_plugin_descriptor TremoloPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT,
    "org.example.tremolo",
    "Example Tremolo",
    "Example Audio",
    "1.0.0",
    "A sine tremolo: the out-of-tree example plug-in of the Segue SDK",
    SEGUE_PLUGIN_EFFECT,
    kFeatures};

} // namespace

SEGUE_PLUGIN_ENTRY(segue::sdk::factoryOf<TremoloPlugin>())
