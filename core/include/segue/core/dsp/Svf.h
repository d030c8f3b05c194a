#pragma once
// Svf: the kernel of a 2-pole state-variable filter in topology-preserving (trapezoidal,
// zero-delay-feedback) form, after Zavalishin ("The Art of VA Filter Design") and Simper (Cytomic
// technical papers). Unlike a direct-form biquad its state stays meaningful when the coefficients change
// every sample, so it stays bounded under audio-rate cutoff modulation.
//
// Shared by the core's "filter" node (core/src/nodes/FilterNode) and the plug-ins of plugins/builtin
// (filter, EQ, synth), so the DSP exists once. Header-only, no allocation, [any] thread: the caller owns
// the state.
//
// One step gives the three outputs low, band and high. Any second-order response (lowpass, highpass,
// bandpass, notch, peak, bell, shelves) is a mix m0 * input + m1 * band + m2 * low of them with the
// right g and k (SvfDesign). svfResponse() is the exact analytic frequency response of that mix: the
// analog prototype H(s) = m0 + (m1 s + m2) / (s^2 + k s + 1) at s = j tan(pi f / rate) / g.

#include <cmath>
#include <complex>
#include <numbers>

namespace segue::dsp {

// Below this magnitude (-300 dB) recursive state is set to exactly 0: no denormal can arise, whatever the
// thread's flush-to-zero flags say.
constexpr double kStateFloor = 1e-15;
inline double flushTiny(double x) noexcept {
    return (x < kStateFloor && x > -kStateFloor) ? 0.0 : x;
}

struct SvfCoefficients {
    double a1 = 1.0, a2 = 0.0, a3 = 0.0;
    double k = 1.0; // 1 / q (damping)

    // g = tan(pi * cutoff / sampleRate)
    static SvfCoefficients make(double g, double k) noexcept {
        SvfCoefficients c;
        c.k = k;
        c.a1 = 1.0 / (1.0 + g * (g + k));
        c.a2 = g * c.a1;
        c.a3 = g * c.a2;
        return c;
    }
};

struct SvfState {
    double ic1 = 0.0, ic2 = 0.0; // the two integrators' trapezoidal memories

    struct Outputs {
        double low, band, high;
    };
    Outputs step(const SvfCoefficients& c, double input) noexcept {
        const double v3 = input - ic2;
        const double v1 = c.a1 * ic1 + c.a2 * v3;
        const double v2 = ic2 + c.a2 * ic1 + c.a3 * v3;
        ic1 = flushTiny(2.0 * v1 - ic1);
        ic2 = flushTiny(2.0 * v2 - ic2);
        return {v2, v1, input - c.k * v1 - v2};
    }
    bool zero() const noexcept { return ic1 == 0.0 && ic2 == 0.0; }
};

// A response as the mix of the input, band and low outputs, with the g and k it needs.
struct SvfDesign {
    double g = 0.0, k = 1.0;
    double m0 = 0.0, m1 = 0.0, m2 = 1.0;

    double mix(double input, const SvfState::Outputs& y) const noexcept {
        return m0 * input + m1 * y.band + m2 * y.low;
    }
};

enum class SvfShape { Lowpass, Highpass, Bandpass, Notch, Bell, LowShelf, HighShelf };

// [any] g from a cutoff, with the cutoff held below 0.49 x the rate.
inline double svfG(double cutoffHz, double sampleRate) noexcept {
    const double f = std::fmin(cutoffHz, 0.49 * sampleRate);
    return std::tan(std::numbers::pi * f / sampleRate);
}

// [any] Simper's designs. Bandpass has 0 dB at the centre; gainDb is used by Bell and the shelves.
inline SvfDesign svfDesign(SvfShape shape, double cutoffHz, double q, double gainDb, double sampleRate) noexcept {
    SvfDesign d;
    const double g = svfG(cutoffHz, sampleRate);
    const double A = std::pow(10.0, gainDb / 40.0);
    d.g = g;
    d.k = 1.0 / q;
    switch (shape) {
    case SvfShape::Lowpass: d.m0 = 0.0, d.m1 = 0.0, d.m2 = 1.0; break;
    case SvfShape::Highpass: d.m0 = 1.0, d.m1 = -d.k, d.m2 = -1.0; break;
    case SvfShape::Bandpass: d.m0 = 0.0, d.m1 = d.k, d.m2 = 0.0; break;
    case SvfShape::Notch: d.m0 = 1.0, d.m1 = -d.k, d.m2 = 0.0; break;
    case SvfShape::Bell:
        d.k = 1.0 / (q * A);
        d.m0 = 1.0, d.m1 = d.k * (A * A - 1.0), d.m2 = 0.0;
        break;
    case SvfShape::LowShelf:
        d.g = g / std::sqrt(A);
        d.m0 = 1.0, d.m1 = d.k * (A - 1.0), d.m2 = A * A - 1.0;
        break;
    case SvfShape::HighShelf:
        d.g = g * std::sqrt(A);
        d.m0 = A * A, d.m1 = d.k * (1.0 - A) * A, d.m2 = 1.0 - A * A;
        break;
    }
    return d;
}

// [any] The exact frequency response of a design at `frequencyHz` (the bilinear transform of the analog
// prototype: what the filter computes, up to rounding).
inline std::complex<double> svfResponse(const SvfDesign& d, double frequencyHz, double sampleRate) noexcept {
    const std::complex<double> s(0.0, std::tan(std::numbers::pi * frequencyHz / sampleRate) / d.g);
    return d.m0 + (d.m1 * s + d.m2) / (s * s + d.k * s + 1.0);
}

} // namespace segue::dsp
