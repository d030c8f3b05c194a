// SofaReference: the raw SOFA data and the double-precision measures (SofaReference.h).
#include "SofaReference.h"

#include <mysofa.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace segue::spatial::reference {

const RawMeasurement* RawSofa::at(double azimuthDeg, double elevationDeg) const {
    for (const RawMeasurement& m : measurements) {
        const double da = std::fmod(std::fabs(m.azimuthDeg - azimuthDeg) + 360.0, 360.0);
        if (std::min(da, 360.0 - da) < 1e-3 && std::fabs(m.elevationDeg - elevationDeg) < 1e-3) return &m;
    }
    return nullptr;
}

RawSofa readRawSofa(const std::string& path) {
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
            const unsigned receiver = unsigned(ear == 0 ? left : 1 - left);
            const float* ir = h->DataIR.values + (size_t(m) * h->R + receiver) * h->N;
            r.ear[ear].assign(ir, ir + h->N);
        }
        out.measurements.push_back(std::move(r));
    }
    mysofa_free(h);
    return out;
}

double sincAt(const std::vector<double>& x, double t, double cutoff) {
    constexpr int kHalf = 64;
    double sum = 0.0;
    const int centre = int(std::floor(t));
    for (int k = std::max(0, centre - kHalf + 1); k <= std::min(int(x.size()) - 1, centre + kHalf); ++k) {
        const double u = t - k;
        if (std::fabs(u) >= kHalf) continue;
        const double w = 0.42 + 0.5 * std::cos(std::numbers::pi * u / kHalf) +
                         0.08 * std::cos(2.0 * std::numbers::pi * u / kHalf);
        const double s =
            u == 0.0 ? 2.0 * cutoff : std::sin(2.0 * std::numbers::pi * cutoff * u) / (std::numbers::pi * u);
        sum += x[size_t(k)] * s * w;
    }
    return sum;
}

std::vector<double> resampled(const std::vector<double>& x, double sourceRate, double rate, int frames) {
    std::vector<double> y(static_cast<size_t>(frames));
    for (int n = 0; n < frames; ++n)
        y[size_t(n)] = sincAt(x, n * sourceRate / rate, 0.5);
    return y;
}

double crossCorrelationItd(const std::vector<double>& left, const std::vector<double>& right, int maxLag) {
    const int n = int(std::min(left.size(), right.size()));
    std::vector<double> r(static_cast<size_t>(2 * maxLag + 1));
    for (int k = -maxLag; k <= maxLag; ++k) {
        double s = 0.0;
        for (int i = std::max(0, -k); i < std::min(n, n - k); ++i)
            s += left[size_t(i)] * right[size_t(i + k)];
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

double energy(const std::vector<double>& x) {
    double e = 0.0;
    for (const double v : x)
        e += v * v;
    return e;
}

std::vector<double> thirdOctaveLevelsDb(const std::vector<double>& ir, double rate) {
    constexpr int kSize = 4096, kBands = 19;
    std::vector<double> bands(kBands, 0.0);
    const double edge = std::pow(2.0, 1.0 / 6.0);
    const int top = std::min(kSize / 2, int(std::ceil(16000.0 * edge / rate * kSize)) + 1);
    for (int k = 1; k < top; ++k) {
        const double f = k * rate / kSize;
        const int band = int(std::floor(3.0 * std::log2(f / 250.0) + 0.5));
        if (band < 0 || band >= kBands) continue;
        std::complex<double> sum = 0.0;
        const std::complex<double> step = std::polar(1.0, -2.0 * std::numbers::pi * k / kSize);
        std::complex<double> w = 1.0;
        for (size_t n = 0; n < ir.size() && n < size_t(kSize); ++n, w *= step)
            sum += ir[n] * w;
        bands[size_t(band)] += std::norm(sum);
    }
    for (double& b : bands)
        b = 10.0 * std::log10(std::max(b, 1e-30));
    return bands;
}

} // namespace segue::spatial::reference
