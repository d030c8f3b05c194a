#pragma once
// The spatial tests' independent view of a SOFA file: the raw HRIRs as libmysofa reads them (no Segue code
// on the way), a double-precision windowed-sinc resampler of their own, and the two ITD estimators the
// tests compare with (interaural cross-correlation, and the onset of each ear).
#include <mysofa.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace segue::test {

inline const std::string kKemarSofa = "/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa";

struct RawMeasurement {
    int index = 0;               // in the file (M)
    double azimuthDeg = 0.0;     // SOFA spherical: positive to the left
    double elevationDeg = 0.0;
    double distanceMetres = 0.0;
    std::vector<double> ear[2];  // left, right (by receiver position: +y is left)
};

struct RawSofa {
    double sampleRate = 0.0;
    std::vector<RawMeasurement> measurements;
    // The measurement at (azimuth, elevation) in degrees, or nullptr.
    const RawMeasurement* at(double azimuthDeg, double elevationDeg) const {
        for (const RawMeasurement& m : measurements) {
            const double da = std::fmod(std::fabs(m.azimuthDeg - azimuthDeg) + 360.0, 360.0);
            if (std::min(da, 360.0 - da) < 1e-3 && std::fabs(m.elevationDeg - elevationDeg) < 1e-3) return &m;
        }
        return nullptr;
    }
};

inline RawSofa readRawSofa(const std::string& path) {
    RawSofa out;
    int err = 0;
    MYSOFA_HRTF* h = mysofa_load(path.c_str(), &err);
    if (!h) return out;
    // The left ear is the receiver at +y (Cartesian, before the positions are made spherical).
    mysofa_tocartesian(h);
    const int left = h->ReceiverPosition.values[1] > h->ReceiverPosition.values[4] ? 0 : 1;
    mysofa_tospherical(h);
    out.sampleRate = h->DataSamplingRate.values[0];
    for (unsigned m = 0; m < h->M; ++m) {
        RawMeasurement r;
        r.index = int(m);
        r.azimuthDeg = h->SourcePosition.values[3 * m];
        r.elevationDeg = h->SourcePosition.values[3 * m + 1];
        r.distanceMetres = h->SourcePosition.values[3 * m + 2];
        for (int ear = 0; ear < 2; ++ear) {
            const float* ir = h->DataIR.values + (size_t(m) * h->R + size_t(ear == 0 ? left : 1 - left)) * h->N;
            r.ear[ear].assign(ir, ir + h->N);
        }
        out.measurements.push_back(std::move(r));
    }
    mysofa_free(h);
    return out;
}

// x(t) for t in source samples (fractional), by a Blackman-windowed sinc of 64 zero crossings each side,
// cut off at `cutoff` (fraction of the source rate, <= 0.5).
inline double sincAt(const std::vector<double>& x, double t, double cutoff = 0.5) {
    constexpr int kHalf = 64;
    double sum = 0.0;
    const int centre = int(std::floor(t));
    for (int k = centre - kHalf + 1; k <= centre + kHalf; ++k) {
        if (k < 0 || k >= int(x.size())) continue;
        const double u = t - k;
        const double w = 0.42 + 0.5 * std::cos(std::numbers::pi * u / kHalf) +
                         0.08 * std::cos(2.0 * std::numbers::pi * u / kHalf);
        const double s = u == 0.0 ? 1.0 : std::sin(2.0 * std::numbers::pi * cutoff * u) / (std::numbers::pi * u);
        sum += x[size_t(k)] * (u == 0.0 ? 2.0 * cutoff : s) * (std::fabs(u) < kHalf ? w : 0.0);
    }
    return sum;
}

// The response resampled to `rate`: y[n] = x(n * sourceRate / rate), frames of it.
inline std::vector<double> resampled(const std::vector<double>& x, double sourceRate, double rate, int frames) {
    std::vector<double> y(static_cast<size_t>(frames));
    const double cutoff = 0.5 * std::min(1.0, rate / sourceRate);
    for (int n = 0; n < frames; ++n)
        y[size_t(n)] = sincAt(x, n * sourceRate / rate, cutoff) * (rate < sourceRate ? rate / sourceRate : 1.0);
    return y;
}

// The ITD in samples of a pair: the lag of the interaural cross-correlation's peak within +-maxLag,
// refined by a parabola; positive when the right ear lags (the left hears it first).
inline double crossCorrelationItd(const std::vector<double>& left, const std::vector<double>& right, int maxLag) {
    const int n = int(std::min(left.size(), right.size()));
    std::vector<double> r(static_cast<size_t>(2 * maxLag + 1));
    for (int k = -maxLag; k <= maxLag; ++k) {
        double s = 0.0;
        for (int i = 0; i < n; ++i)
            if (i + k >= 0 && i + k < n) s += left[size_t(i)] * right[size_t(i + k)];
        r[size_t(k + maxLag)] = s;
    }
    const int best = int(std::max_element(r.begin(), r.end()) - r.begin());
    double lag = best - maxLag;
    if (best > 0 && best < 2 * maxLag) {
        const double a = r[size_t(best - 1)], b = r[size_t(best)], c = r[size_t(best + 1)];
        const double d = a - 2.0 * b + c;
        if (d < 0.0) lag += 0.5 * (a - c) / d;
    }
    return lag;
}

inline double energy(const std::vector<double>& x) {
    double e = 0.0;
    for (const double v : x)
        e += v * v;
    return e;
}

inline std::vector<double> toDouble(const std::vector<float>& x) {
    return std::vector<double>(x.begin(), x.end());
}

} // namespace segue::test
