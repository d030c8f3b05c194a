// org.segue.eq: a five-band parametric equaliser: a low shelf, three peaks (bells) and a high shelf, in
// series, each a topology-preserving state-variable section (segue/core/dsp/Svf.h, Simper's designs:
// SvfShape::LowShelf, Bell, HighShelf with the band's frequency, q and gain). The response of the whole EQ
// is therefore known exactly: the product of dsp::svfResponse() of the five designs times the output gain
// (what `segue bench plugins` measures the plug-in against). A bell has its set gain at its centre
// frequency; a shelf has half its gain (in dB) at its frequency.
//
// Frequencies are smoothed over 10 ms in log-frequency, gains in dB and q linearly; while a band moves its
// coefficients follow per sample (the SVF stays stable under that, unlike a direct-form biquad).
#include "common/Builtin.h"
#include "segue/core/dsp/Svf.h"

#include <algorithm>
#include <array>

namespace segue::builtin {

namespace {

using dsp::SvfShape;
using sdk::AudioBlock;

constexpr int kBands = 5;
constexpr int kChannels = 2;
// Parameter ids: band b has frequency 3b, gain 3b + 1, q 3b + 2; then the output gain and bypass.
constexpr uint32_t kOutputGainDb = 3 * kBands;
constexpr uint32_t kBypass = kOutputGainDb + 1;

const char* const kFeatures[] = {SEGUE_FEATURE_EQUALIZER, SEGUE_FEATURE_STEREO, nullptr};

struct BandInfo {
    const char* frequencyName;
    const char* gainName;
    const char* qName;
    SvfShape shape;
    double defaultHz;
};
constexpr std::array<BandInfo, kBands> kBandInfo{{
    {"low_shelf_hz", "low_shelf_gain_db", "low_shelf_q", SvfShape::LowShelf, 100.0},
    {"peak1_hz", "peak1_gain_db", "peak1_q", SvfShape::Bell, 400.0},
    {"peak2_hz", "peak2_gain_db", "peak2_q", SvfShape::Bell, 1500.0},
    {"peak3_hz", "peak3_gain_db", "peak3_q", SvfShape::Bell, 5000.0},
    {"high_shelf_hz", "high_shelf_gain_db", "high_shelf_q", SvfShape::HighShelf, 10000.0},
}};

struct Band {
    sdk::LinearSmoother log2Hz, gainDb, q;
    dsp::SvfDesign design;
    dsp::SvfCoefficients coefficients;
    std::array<dsp::SvfState, kChannels> state{};
    bool flat = true; // 0 dB: the section is skipped (its state is kept at rest)

    bool settled() const noexcept { return log2Hz.settled() && gainDb.settled() && q.settled(); }
};

class EqPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit EqPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        for (int b = 0; b < kBands; ++b) {
            const BandInfo& info = kBandInfo[size_t(b)];
            addParam(
                sdk::numberParam(uint32_t(3 * b), info.frequencyName, "Hz", 20.0, 20000.0, info.defaultHz));
            addParam(sdk::numberParam(uint32_t(3 * b + 1), info.gainName, "dB", -24.0, 24.0, 0.0));
            addParam(sdk::numberParam(uint32_t(3 * b + 2), info.qName, "", 0.3, 10.0, 0.7071067811865476));
        }
        addParam(sdk::numberParam(kOutputGainDb, "output_gain_db", "dB", -24.0, 24.0, 0.0));
        addParam(sdk::bypassParam(kBypass));
        setAudioPorts(kChannels, kChannels, true);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        for (Band& band : m_bands) {
            band.log2Hz.setLength(sampleRate, 0.010);
            band.gainDb.setLength(sampleRate, 0.010);
            band.q.setLength(sampleRate, 0.010);
        }
        m_outputGain.setLength(sampleRate, 0.010);
        return true;
    }
    void reset() noexcept override {
        for (int b = 0; b < kBands; ++b) {
            Band& band = m_bands[size_t(b)];
            band.state = {};
            band.log2Hz.snap(), band.gainDb.snap(), band.q.snap();
            design(b);
        }
        m_outputGain.snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        if (id == kOutputGainDb) {
            m_outputGain.setTarget(dbToGain(value));
            return;
        }
        if (id >= kOutputGainDb) return;
        Band& band = m_bands[id / 3];
        switch (id % 3) {
        case 0:
            band.log2Hz.setTarget(std::log2(value));
            break;
        case 1:
            band.gainDb.setTarget(value);
            break;
        default:
            band.q.setTarget(value);
            break;
        }
    }
    void design(int b) noexcept {
        Band& band = m_bands[size_t(b)];
        band.design = dsp::svfDesign(kBandInfo[size_t(b)].shape, std::exp2(band.log2Hz.current()),
                                     band.q.current(), band.gainDb.current(), sampleRate());
        band.coefficients = dsp::SvfCoefficients::make(band.design.g, band.design.k);
        const bool flat = band.gainDb.current() == 0.0;
        if (flat && !band.flat) band.state = {};
        band.flat = flat;
    }
    uint32_t tailFrames() const noexcept override {
        // Each section rings with the slowest pole of s^2 + k s + 1 (in units of its g-mapped frequency):
        // real part k / 2 when underdamped, (k - sqrt(k^2 - 4)) / 2 otherwise. ln(10^7) time constants
        // bring a full-scale resonance (up to +24 dB) below -100 dBFS; the sections in series add up.
        double seconds = 0.0;
        for (const Band& band : m_bands) {
            if (band.flat && band.settled()) continue;
            const double k = band.design.k;
            const double real = k < 2.0 ? 0.5 * k : 0.5 * (k - std::sqrt(k * k - 4.0));
            const double omega = 2.0 * sampleRate() * std::atan(band.design.g);
            seconds += std::log(1e7) / (std::max(real, 1e-6) * std::max(omega, 1e-6));
        }
        return uint32_t(std::min(std::ceil(seconds * 1.25 * sampleRate()), 4.0e9)) + 64;
    }

    void render(const AudioBlock& block) override {
        const float* in[kChannels] = {block.in(0), block.in(1)};
        float* out[kChannels] = {block.out(0), block.out(1)};
        for (uint32_t i = 0; i < block.frames; ++i) {
            for (int b = 0; b < kBands; ++b) {
                Band& band = m_bands[size_t(b)];
                if (band.settled()) continue;
                band.log2Hz.next(), band.gainDb.next(), band.q.next();
                design(b);
            }
            const double gain = m_outputGain.next();
            // Both channels per band: two independent chains for the CPU to overlap.
            double x[kChannels] = {in[0][i], in[1][i]};
            for (Band& band : m_bands) {
                if (band.flat) continue;
                for (int c = 0; c < kChannels; ++c)
                    x[c] = band.design.mix(x[c], band.state[size_t(c)].step(band.coefficients, x[c]));
            }
            for (int c = 0; c < kChannels; ++c)
                out[c][i] = float(x[c] * gain);
        }
    }

    std::array<Band, kBands> m_bands;
    sdk::LinearSmoother m_outputGain;
};

const segue_plugin_descriptor EqPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT,
    "org.segue.eq",
    "Segue EQ",
    kVendor,
    kVersion,
    "Five-band parametric EQ (low shelf, three peaks, high shelf; TPT state-variable sections)",
    SEGUE_PLUGIN_EFFECT,
    kFeatures};

} // namespace

const segue_plugin_factory* eqFactory() {
    return sdk::factoryOf<EqPlugin>();
}

} // namespace segue::builtin
