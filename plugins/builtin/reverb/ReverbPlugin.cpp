// org.segue.reverb: a feedback-delay-network reverb.
//
// The input (mono sum) goes through a predelay and two allpass diffusers into 8 delay lines mixed by a
// Hadamard matrix (orthogonal: energy-preserving), each line with a gain that makes every line lose 60 dB
// in decay_s, and a one-pole lowpass (damping_hz) in its loop. Left takes the even lines, right the odd
// ones; width blends them. Line lengths scale with the sample rate (allocated in activate).
#include "common/Builtin.h"

#include <algorithm>
#include <array>
#include <vector>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;

enum : uint32_t { kDecayS, kPredelayS, kDampingHz, kMix, kWidth };

const char* const kFeatures[] = {SEGUE_FEATURE_REVERB, SEGUE_FEATURE_STEREO, nullptr};

constexpr int kLines = 8;
constexpr double kMaxPredelayS = 0.25;
// Line and diffuser lengths at 48 kHz (mutually prime, 30..60 ms).
constexpr std::array<int, kLines> kLineFrames48k{1433, 1601, 1867, 2053, 2251, 2399, 2617, 2797};
constexpr std::array<int, 2> kDiffuserFrames48k{142, 379};
constexpr double kDiffuserGain = 0.6;

// A delay line of a fixed length, allocated in activate.
struct Delay {
    std::vector<float> buffer;
    size_t at = 0;
    void allocate(size_t frames) {
        buffer.assign(std::max<size_t>(frames, 1), 0.0f);
        at = 0;
    }
    float read() const noexcept { return buffer[at]; }
    void write(float x) noexcept {
        buffer[at] = x;
        if (++at == buffer.size()) at = 0;
    }
    void clear() noexcept {
        std::fill(buffer.begin(), buffer.end(), 0.0f);
        at = 0;
    }
};

class ReverbPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit ReverbPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::numberParam(kDecayS, "decay_s", "s", 0.1, 20.0, 2.0));
        addParam(sdk::numberParam(kPredelayS, "predelay_s", "s", 0.0, kMaxPredelayS, 0.02));
        addParam(sdk::numberParam(kDampingHz, "damping_hz", "Hz", 500.0, 20000.0, 8000.0));
        addParam(sdk::numberParam(kMix, "mix", "", 0.0, 1.0, 0.3));
        addParam(sdk::numberParam(kWidth, "width", "", 0.0, 1.0, 1.0));
        setAudioPorts(2, 2, true);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        const double scale = sampleRate / 48000.0;
        for (int i = 0; i < kLines; ++i) {
            m_lineFrames[size_t(i)] = std::max(1, int(std::lround(kLineFrames48k[size_t(i)] * scale)));
            m_lines[size_t(i)].allocate(size_t(m_lineFrames[size_t(i)]));
        }
        for (int i = 0; i < 2; ++i)
            m_diffusers[size_t(i)].allocate(size_t(std::max(1L, std::lround(kDiffuserFrames48k[size_t(i)] * scale))));
        m_predelay.allocate(size_t(std::ceil(kMaxPredelayS * sampleRate)) + 1);
        m_mix.setLength(sampleRate, 0.010);
        m_width.setLength(sampleRate, 0.010);
        return true;
    }
    void reset() noexcept override {
        for (Delay& d : m_lines) d.clear();
        for (Delay& d : m_diffusers) d.clear();
        m_predelay.clear();
        m_damp = {};
        m_mix.snap();
        m_width.snap();
        updateGains();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        if (id == kMix) m_mix.setTarget(value);
        else if (id == kWidth) m_width.setTarget(value);
        else updateGains();
    }
    void updateGains() noexcept {
        const double rate = sampleRate();
        const double decay = param(kDecayS);
        for (int i = 0; i < kLines; ++i)
            m_lineGain[size_t(i)] = std::pow(10.0, -3.0 * m_lineFrames[size_t(i)] / (decay * rate));
        m_dampCoefficient = 1.0 - std::exp(-2.0 * std::numbers::pi * std::min(param(kDampingHz), 0.45 * rate) / rate);
        m_predelayFrames = std::clamp<size_t>(size_t(std::lround(param(kPredelayS) * rate)), 0, m_predelay.buffer.size() - 1);
    }
    uint32_t tailFrames() const noexcept override {
        // 60 dB per decay_s; count 140 dB (the network's level can sit well above its input's), plus the
        // predelay and the longest path through lines and diffusers.
        const double seconds = param(kDecayS) * 140.0 / 60.0 + param(kPredelayS) + 0.1;
        return uint32_t(std::ceil(seconds * sampleRate()));
    }

    void render(const AudioBlock& block) override {
        const size_t predelaySize = m_predelay.buffer.size();
        for (uint32_t i = 0; i < block.frames; ++i) {
            const double inL = block.in(0)[i], inR = block.in(1)[i];
            // Predelay: write, then read predelayFrames behind.
            m_predelay.buffer[m_predelay.at] = float(0.5 * (inL + inR));
            const size_t readAt = (m_predelay.at + predelaySize - m_predelayFrames) % predelaySize;
            double x = m_predelay.buffer[readAt];
            if (++m_predelay.at == predelaySize) m_predelay.at = 0;
            for (Delay& d : m_diffusers) { // Schroeder allpass
                const double delayed = d.read();
                const double v = x + kDiffuserGain * delayed;
                d.write(float(dsp::flushTiny(v)));
                x = delayed - kDiffuserGain * v;
            }
            std::array<double, kLines> y{};
            for (int l = 0; l < kLines; ++l) {
                const double out = m_lines[size_t(l)].read();
                m_damp[size_t(l)] = dsp::flushTiny(m_damp[size_t(l)] + m_dampCoefficient * (out - m_damp[size_t(l)]));
                y[size_t(l)] = m_damp[size_t(l)] * m_lineGain[size_t(l)];
            }
            // Fast Walsh-Hadamard transform, scaled to be orthogonal.
            for (int h = 1; h < kLines; h *= 2)
                for (int a = 0; a < kLines; a += 2 * h)
                    for (int b = a; b < a + h; ++b) {
                        const double u = y[size_t(b)], w = y[size_t(b + h)];
                        y[size_t(b)] = u + w;
                        y[size_t(b + h)] = u - w;
                    }
            const double norm = 1.0 / std::sqrt(double(kLines));
            double wetL = 0.0, wetR = 0.0;
            for (int l = 0; l < kLines; ++l) {
                const double feedback = y[size_t(l)] * norm;
                const double sign = (l & 2) ? -1.0 : 1.0;
                m_lines[size_t(l)].write(float(dsp::flushTiny(feedback + sign * x)));
                if (l & 1) wetR += m_damp[size_t(l)];
                else wetL += m_damp[size_t(l)];
            }
            wetL *= 0.35, wetR *= 0.35;
            const double width = m_width.next();
            const double mid = 0.5 * (wetL + wetR), side = 0.5 * (wetL - wetR) * width;
            const double mix = m_mix.next();
            block.out(0)[i] = float((1.0 - mix) * inL + mix * (mid + side));
            block.out(1)[i] = float((1.0 - mix) * inR + mix * (mid - side));
        }
    }

    std::array<Delay, kLines> m_lines;
    std::array<Delay, 2> m_diffusers;
    Delay m_predelay;
    std::array<int, kLines> m_lineFrames{};
    std::array<double, kLines> m_lineGain{};
    std::array<double, kLines> m_damp{};
    double m_dampCoefficient = 0.5;
    size_t m_predelayFrames = 0;
    sdk::LinearSmoother m_mix, m_width;
};

const segue_plugin_descriptor ReverbPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT, "org.segue.reverb", "Segue Reverb", kVendor, kVersion,
    "Feedback-delay-network reverb", SEGUE_PLUGIN_EFFECT, kFeatures};

} // namespace

const segue_plugin_factory* reverbFactory() { return sdk::factoryOf<ReverbPlugin>(); }

} // namespace segue::builtin
