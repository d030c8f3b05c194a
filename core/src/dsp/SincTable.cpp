#include "dsp/SincTable.h"

#include <cmath>
#include <numbers>

namespace segue {

namespace {

// Modified Bessel function of the first kind, order 0 (power series; converges quickly for x < 50).
double besselI0(double x) {
    double sum = 1.0;
    double term = 1.0;
    const double halfX = 0.5 * x;
    for (int k = 1; k < 200; ++k) {
        term *= (halfX / k) * (halfX / k);
        sum += term;
        if (term < sum * 1e-18) break;
    }
    return sum;
}

// Prototype kernel at offset t (prototype units: source frames at stretch 1).
double prototype(double t, double beta, double invI0Beta) {
    const double edge = SincTable::kBaseHalfTaps;
    if (std::abs(t) >= edge) return 0.0;
    const double r = t / edge;
    const double window = besselI0(beta * std::sqrt(1.0 - r * r)) * invI0Beta;
    const double x = std::numbers::pi * t;
    const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(x) / x;
    return sinc * window;
}

constexpr size_t kAlignFloats = 16; // 64 bytes

size_t alignUp(size_t n) {
    return (n + kAlignFloats - 1) / kAlignFloats * kAlignFloats;
}

} // namespace

SincTable::SincTable() {
    // Stretches: 1, then 2^(k / kScalesPerOctave) up to kMaxStretch (the last one clamped to it).
    std::vector<double> stretches{1.0};
    for (int k = 1;; ++k) {
        double s = std::exp2(double(k) / kScalesPerOctave);
        if (s >= kMaxStretch) {
            stretches.push_back(kMaxStretch);
            break;
        }
        stretches.push_back(s);
    }

    scales.resize(stretches.size());
    size_t total = 0;
    for (size_t i = 0; i < stretches.size(); ++i) {
        Scale& scale = scales[i];
        scale.stretch = stretches[i];
        const double support = kBaseHalfTaps * scale.stretch; // window half-width in source frames
        scale.half = int(std::ceil(support / 4.0 - 1e-9)) * 4;
        scale.taps = 2 * scale.half;
        // The stretched kernel is smoother by the stretch: fewer rows per source frame give the same
        // interpolation error between rows.
        scale.phases = uint32_t(std::ceil(double(kBasePhases) / scale.stretch));
        if (i == 0) {
            scale.maxStep = kFixedOne;
        } else if (i + 1 == stretches.size()) {
            scale.maxStep = kMaxStep;
        } else {
            scale.maxStep = uint64_t(std::floor(scale.stretch * double(kFixedOne)));
        }
        total += alignUp(size_t(scale.phases + 1) * size_t(scale.taps));
    }

    m_storage.reset(new float[total + kAlignFloats]);
    float* base = m_storage.get();
    while (reinterpret_cast<uintptr_t>(base) % (kAlignFloats * sizeof(float)) != 0)
        ++base;

    const double invI0Beta = 1.0 / besselI0(kKaiserBeta);
    std::vector<double> row;
    for (Scale& scale : scales) {
        scale.rows = base;
        row.resize(size_t(scale.taps));
        for (uint32_t p = 0; p <= scale.phases; ++p) {
            const double frac = double(p) / scale.phases;
            double sum = 0.0;
            for (int i = 0; i < scale.taps; ++i) {
                const double offset = double(i - (scale.half - 1)) - frac; // source frames from pos
                row[size_t(i)] = prototype(offset / scale.stretch, kKaiserBeta, invI0Beta);
                sum += row[size_t(i)];
            }
            float* out = base + size_t(p) * size_t(scale.taps);
            for (int i = 0; i < scale.taps; ++i)
                out[i] = float(row[size_t(i)] / sum);
        }
        base += alignUp(size_t(scale.phases + 1) * size_t(scale.taps));
    }
}

const SincTable& sincTable() noexcept {
    static const SincTable table;
    return table;
}

} // namespace segue
