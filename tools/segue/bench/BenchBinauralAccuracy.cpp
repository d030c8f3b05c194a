// The accuracy half of `segue bench binaural` (BenchBinauralAccuracy.h).
#include "BenchBinauralAccuracy.h"

#include "segue/core/spatial/BinauralRenderer.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace segue::cli {

using namespace segue::spatial;

namespace {

constexpr int kRate = 48000;
constexpr int kGrid = 128;

// BinauralRenderer's model, in double: the same tables, the same choices, no float on the way.
class DoubleBinaural {
public:
    explicit DoubleBinaural(const Hrtf& h) : m_h(h) {}

    void setTarget(const Vec3& direction, double distance) {
        Set& target = m_first ? m_sets[m_current] : m_sets[1 - m_current];
        compute(target, direction, distance);
        if (m_first) {
            m_first = false;
            return;
        }
        m_fading = true;
        m_position = 0;
    }

    // Output frame m of the input x (x before 0 is silence).
    void frame(const std::vector<double>& x, int64_t m, double& left, double& right) {
        double out[2];
        for (int ear = 0; ear < 2; ++ear) {
            const double a = convolve(m_sets[m_current], ear, x, m);
            if (!m_fading) {
                out[ear] = a;
                continue;
            }
            const double b = convolve(m_sets[1 - m_current], ear, x, m);
            const double g = double(m_position + 1) / double(kGrid);
            out[ear] = a + g * (b - a);
        }
        if (m_fading && ++m_position == kGrid) {
            m_fading = false;
            m_current = 1 - m_current;
        }
        left = out[0];
        right = out[1];
    }

private:
    struct Set {
        std::vector<double> taps[2];
        int whole[2] = {0, 0};
    };

    void compute(Set& set, const Vec3& direction, double distance) const {
        const HrtfWeights w = m_h.weights(direction);
        double gains[2];
        nearFieldGains(direction, distance, m_h.distanceMetres(), BinauralConfig{}, gains[0], gains[1]);
        const int L = m_h.filterFrames();
        for (int ear = 0; ear < 2; ++ear) {
            double delay = 0.0;
            for (int k = 0; k < 3; ++k)
                delay += w.weight[size_t(k)] * m_h.delayFrames(w.measurement[size_t(k)], Ear(ear));
            double whole = std::floor(delay);
            int phase = int(std::lround((delay - whole) * Hrtf::kDelayPhases));
            if (phase == Hrtf::kDelayPhases) phase = 0, whole += 1.0;
            set.whole[ear] = int(whole);
            std::vector<double>& taps = set.taps[ear];
            taps.assign(size_t(L), 0.0);
            double target = 0.0, energy = 0.0;
            for (int k = 0; k < 3; ++k) {
                const int m = w.measurement[size_t(k)];
                const float* f = m_h.alignedFilter(m, Ear(ear), phase);
                for (int n = 0; n < L; ++n)
                    taps[size_t(n)] += w.weight[size_t(k)] * double(f[n]);
                target += w.weight[size_t(k)] * m_h.alignedEnergy(m, Ear(ear), phase);
            }
            for (const double v : taps)
                energy += v * v;
            const double scale = gains[ear] * std::sqrt(target / energy);
            for (double& v : taps)
                v *= scale;
        }
    }

    static double convolve(const Set& s, int ear, const std::vector<double>& x, int64_t m) {
        double y = 0.0;
        for (size_t n = 0; n < s.taps[ear].size(); ++n) {
            const int64_t i = m - s.whole[ear] - int64_t(n);
            if (i >= 0) y += s.taps[ear][n] * x[size_t(i)];
        }
        return y;
    }

    const Hrtf& m_h;
    Set m_sets[2];
    int m_current = 0;
    bool m_first = true, m_fading = false;
    int64_t m_position = 0;
};

Vec3 sweepDirection(int64_t frame, int frames) {
    const double t = double(frame) / double(frames);
    return Hrtf::directionFromAngles(2.0 * std::numbers::pi * t, 20.0 * std::numbers::pi / 180.0);
}

} // namespace

double modelErrorDb(const std::shared_ptr<const Hrtf>& hrtf, int frames) {
    std::mt19937 random(3);
    std::uniform_real_distribution<float> noise(-0.5f, 0.5f);
    std::vector<float> input(static_cast<size_t>(frames));
    for (float& v : input)
        v = noise(random);
    const std::vector<double> x(input.begin(), input.end());
    BinauralRenderer renderer;
    if (!renderer.prepare(hrtf)) return 0.0;
    DoubleBinaural model(*hrtf);
    std::vector<float> left(static_cast<size_t>(frames), 0.0f), right(static_cast<size_t>(frames), 0.0f);
    double error = 0.0, signal = 0.0;
    for (int at = 0; at < frames; at += kGrid) {
        const double distance = 1.4 - 1.1 * double(at) / double(frames);
        renderer.setTarget(sweepDirection(at, frames), distance, kGrid);
        model.setTarget(sweepDirection(at, frames), distance);
        const int n = std::min(kGrid, frames - at);
        renderer.render(input.data() + at, left.data() + at, right.data() + at, n);
        for (int i = at; i < at + n; ++i) {
            double l = 0.0, r = 0.0;
            model.frame(x, i, l, r);
            error += (left[size_t(i)] - l) * (left[size_t(i)] - l) +
                     (right[size_t(i)] - r) * (right[size_t(i)] - r);
            signal += l * l + r * r;
        }
    }
    return 10.0 * std::log10(std::max(error, 1e-300) / signal);
}

SofaAccuracy accuracyAgainstSofa(const reference::RawSofa& raw, int stride, const ImpulseResponse& ir) {
    constexpr int kFrames = 640, kMaxLag = 48;
    SofaAccuracy out;
    std::vector<std::vector<double>> differences; // [direction * 2 + ear][band]
    std::vector<double> itdErrors, ildErrors;
    int seen = 0;
    for (const reference::RawMeasurement& m : raw.measurements) {
        if (std::fabs(m.elevationDeg) > 40.0 + 1e-6 || seen++ % stride != 0) continue;
        const Vec3 d = Hrtf::directionFromAngles(m.azimuthDeg * std::numbers::pi / 180.0,
                                                 m.elevationDeg * std::numbers::pi / 180.0);
        std::vector<double> l, r;
        if (!ir(d, l, r)) return out;
        std::vector<double> refL = reference::resampled(m.ear[0], raw.sampleRate, kRate, kFrames);
        std::vector<double> refR = reference::resampled(m.ear[1], raw.sampleRate, kRate, kFrames);
        itdErrors.push_back(std::fabs(reference::crossCorrelationItd(l, r, kMaxLag) -
                                      reference::crossCorrelationItd(refL, refR, kMaxLag)));
        const double ild = 10.0 * std::log10(reference::energy(l) / reference::energy(r));
        const double ildData = 10.0 * std::log10(reference::energy(refL) / reference::energy(refR));
        ildErrors.push_back(std::fabs(ild - ildData));
        const std::vector<double>* ours[2] = {&l, &r};
        const std::vector<double>* data[2] = {&refL, &refR};
        for (int ear = 0; ear < 2; ++ear) {
            std::vector<double> a = reference::thirdOctaveLevelsDb(*ours[ear], kRate);
            const std::vector<double> b = reference::thirdOctaveLevelsDb(*data[ear], kRate);
            for (size_t k = 0; k < a.size(); ++k)
                a[k] -= b[k];
            differences.push_back(std::move(a));
        }
    }
    if (itdErrors.empty()) return out;
    // The direction-independent part (per ear and band) is an equalisation, not an error.
    const size_t bands = differences[0].size();
    std::vector<double> eq(2 * bands, 0.0);
    for (size_t i = 0; i < differences.size(); ++i)
        for (size_t k = 0; k < bands; ++k)
            eq[(i % 2) * bands + k] += differences[i][k] / double(differences.size() / 2);
    double sum = 0.0;
    for (size_t dir = 0; dir < differences.size() / 2; ++dir) {
        double dirSum = 0.0;
        for (size_t ear = 0; ear < 2; ++ear)
            for (size_t k = 0; k < bands; ++k) {
                const double e = differences[dir * 2 + ear][k] - eq[ear * bands + k];
                dirSum += e * e;
            }
        sum += dirSum;
        out.spectralMaxDb = std::max(out.spectralMaxDb, std::sqrt(dirSum / double(2 * bands)));
    }
    out.spectralRmsDb = std::sqrt(sum / double(differences.size() * bands));
    out.directions = int(itdErrors.size());
    for (size_t i = 0; i < itdErrors.size(); ++i) {
        out.itdMeanFrames += itdErrors[i] / double(itdErrors.size());
        out.ildMeanDb += ildErrors[i] / double(ildErrors.size());
        out.itdMaxFrames = std::max(out.itdMaxFrames, itdErrors[i]);
        out.ildMaxDb = std::max(out.ildMaxDb, ildErrors[i]);
    }
    std::vector<double> l, r;
    if (ir({-1.0, 0.0, 0.0}, l, r)) out.itdAt90Frames = reference::crossCorrelationItd(l, r, kMaxLag);
    out.ran = true;
    return out;
}

} // namespace segue::cli
