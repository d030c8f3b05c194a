// org.segue.filter: a 2-pole state-variable filter (segue/core/dsp/Svf.h, the same kernel as the core's
// "filter" node) in lowpass, highpass, bandpass (0 dB at the centre) or notch. Cutoff and q are smoothed
// over 10 ms (cutoff in log-frequency) and the coefficients follow per sample, so it stays stable when
// the cutoff is modulated at audio rate (parameter events on every frame).
#include "common/Builtin.h"
#include "segue/core/dsp/Svf.h"

#include <algorithm>
#include <array>

namespace segue::builtin {

namespace {

using dsp::SvfShape;
using sdk::AudioBlock;

enum : uint32_t { kMode, kCutoffHz, kQ, kBypass };

const char* const kFeatures[] = {SEGUE_FEATURE_FILTER, SEGUE_FEATURE_STEREO, nullptr};

constexpr double kSmoothingSeconds = 0.010; // cutoff and q glide over this long

class FilterPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;
    static constexpr int kChannels = 2;

    explicit FilterPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::enumParam(kMode, "mode", {"lowpass", "highpass", "bandpass", "notch"}));
        addParam(sdk::numberParam(kCutoffHz, "cutoff_hz", "Hz", 20.0, 20000.0, 1000.0));
        addParam(sdk::numberParam(kQ, "q", "", 0.5, 20.0, 0.7071067811865476));
        addParam(sdk::bypassParam(kBypass));
        setAudioPorts(kChannels, kChannels, true);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        m_log2Cutoff.setLength(sampleRate, kSmoothingSeconds);
        m_q.setLength(sampleRate, kSmoothingSeconds);
        return true;
    }
    void reset() noexcept override {
        m_state = {};
        m_log2Cutoff.snap();
        m_q.snap();
        design();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        if (id == kCutoffHz)
            m_log2Cutoff.setTarget(std::log2(value));
        else if (id == kQ)
            m_q.setTarget(value);
        else if (id == kMode)
            m_shape = shapeOf(int(value));
        if (id == kMode) design();
    }
    uint32_t tailFrames() const noexcept override {
        // A 2-pole section decays with time constant 2q / (2 pi fc): ln(10^6) of them for -100 dB below a
        // full-scale input (with margin for the resonance peak), at the target cutoff and q, plus the
        // smoothing on the way there. From the targets only: they change at events, never while the
        // input stays silent, so the frame the helper sleeps at does not depend on the host's blocks.
        const double fc = std::exp2(m_log2Cutoff.target());
        const double q = m_q.target();
        const double seconds = std::log(1e6) * 2.0 * q / (2.0 * std::numbers::pi * fc);
        return uint32_t(std::ceil(seconds * sampleRate())) + uint32_t(kSmoothingSeconds * sampleRate()) + 64;
    }

    static SvfShape shapeOf(int mode) noexcept {
        switch (mode) {
        case 1:
            return SvfShape::Highpass;
        case 2:
            return SvfShape::Bandpass;
        case 3:
            return SvfShape::Notch;
        default:
            return SvfShape::Lowpass;
        }
    }
    void design() noexcept {
        m_design =
            dsp::svfDesign(m_shape, std::exp2(m_log2Cutoff.current()), m_q.current(), 0.0, sampleRate());
        m_coefficients = dsp::SvfCoefficients::make(m_design.g, m_design.k);
    }

    void render(const AudioBlock& block) override {
        const float* in[kChannels] = {block.in(0), block.in(1)};
        float* out[kChannels] = {block.out(0), block.out(1)};
        for (uint32_t i = 0; i < block.frames; ++i) {
            if (!m_log2Cutoff.settled() || !m_q.settled()) {
                m_log2Cutoff.next();
                m_q.next();
                design();
            }
            for (int c = 0; c < kChannels; ++c) {
                const double x = in[c][i];
                const dsp::SvfState::Outputs y = m_state[size_t(c)].step(m_coefficients, x);
                out[c][i] = float(m_design.mix(x, y));
            }
        }
    }

    sdk::LinearSmoother m_log2Cutoff, m_q;
    SvfShape m_shape = SvfShape::Lowpass;
    dsp::SvfDesign m_design;
    dsp::SvfCoefficients m_coefficients;
    std::array<dsp::SvfState, kChannels> m_state{};
};

const segue_plugin_descriptor FilterPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT,
    "org.segue.filter",
    "Segue Filter",
    kVendor,
    kVersion,
    "State-variable filter (TPT), stable under audio-rate modulation",
    SEGUE_PLUGIN_EFFECT,
    kFeatures};

} // namespace

const segue_plugin_factory* filterFactory() {
    return sdk::factoryOf<FilterPlugin>();
}

} // namespace segue::builtin
