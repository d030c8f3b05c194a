// The true-peak interpolator (see io/TruePeak.h). The inner loop runs over output positions with the taps
// outermost, so each tap is one vector multiply and add over 8 (AVX, chosen at run time) or 4 (SSE2)
// positions. Each position's sum runs over the taps in the same order on every path, without fused
// multiply-add, so the paths give identical peaks.
#include "io/TruePeak.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SEGUE_HAVE_AVX_TRUE_PEAK 1
#endif

namespace segue::io {

namespace {

// Largest |y| over y[n] = sum_k h[k] x[n - k], n = 0 .. count - 1 (x[-length + 1 .. count - 1] readable),
// from position `n` on; the positions before `n` are already in `peak`.
float branchPeakFrom(const float* x, int64_t n, int64_t count, const float* h, int length, float peak) {
#ifdef __SSE2__
    const __m128 absMask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    __m128 peak4 = _mm_setzero_ps();
    for (; n + 4 <= count; n += 4) {
        __m128 acc = _mm_setzero_ps();
        for (int k = 0; k < length; ++k)
            acc = _mm_add_ps(acc, _mm_mul_ps(_mm_set1_ps(h[k]), _mm_loadu_ps(x + n - k)));
        peak4 = _mm_max_ps(peak4, _mm_and_ps(acc, absMask));
    }
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, peak4);
    peak = std::max(peak, std::max(std::max(lanes[0], lanes[1]), std::max(lanes[2], lanes[3])));
#endif
    for (; n < count; ++n) {
        float acc = 0.0f;
        for (int k = 0; k < length; ++k)
            acc += h[k] * x[n - k];
        peak = std::max(peak, std::fabs(acc));
    }
    return peak;
}

#ifdef SEGUE_HAVE_AVX_TRUE_PEAK
__attribute__((target("avx"))) float branchPeakAvx(const float* x, int64_t count, const float* h,
                                                   int length) {
    const __m256 absMask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
    __m256 peak8 = _mm256_setzero_ps();
    int64_t n = 0;
    for (; n + 8 <= count; n += 8) {
        __m256 acc = _mm256_setzero_ps();
        for (int k = 0; k < length; ++k)
            acc = _mm256_add_ps(acc, _mm256_mul_ps(_mm256_set1_ps(h[k]), _mm256_loadu_ps(x + n - k)));
        peak8 = _mm256_max_ps(peak8, _mm256_and_ps(acc, absMask));
    }
    alignas(32) float lanes[8];
    _mm256_store_ps(lanes, peak8);
    float peak = 0.0f;
    for (float lane : lanes)
        peak = std::max(peak, lane);
    return branchPeakFrom(x, n, count, h, length, peak);
}
#endif

float branchPeak(const float* x, int64_t count, const float* h, int length) {
#ifdef SEGUE_HAVE_AVX_TRUE_PEAK
    static const bool avx = __builtin_cpu_supports("avx");
    if (avx) return branchPeakAvx(x, count, h, length);
#endif
    return branchPeakFrom(x, 0, count, h, length, 0.0f);
}

} // namespace

TruePeakMeter::TruePeakMeter(int channels, int sampleRate)
    : m_channels(std::max(channels, 0)), m_peaks(size_t(std::max(channels, 0)), 0.0f) {
    m_factor = sampleRate < 96000 ? 4 : sampleRate < 192000 ? 2 : 1;
    m_length = (kTaps + m_factor - 1) / m_factor;
    m_coefficients.assign(size_t(m_factor) * size_t(m_length), 0.0f);
    std::vector<int> nonZero(size_t(m_factor), 0);
    for (int j = 0; j < kTaps; ++j) {
        const double m = double(j) - double(kTaps - 1) / 2.0;
        double c = 1.0;
        if (std::fabs(m) > 1e-6)
            c = std::sin(m * std::numbers::pi / m_factor) / (m * std::numbers::pi / m_factor);
        c *= 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * j / (kTaps - 1)));
        if (std::fabs(c) <= 1e-6) continue;
        const int branch = j % m_factor;
        m_coefficients[size_t(branch) * size_t(m_length) + size_t(j / m_factor)] = float(c);
        ++nonZero[size_t(branch)];
    }
    // A branch with one tap of 1 at the centre is the input delayed: its peak is the sample peak.
    for (int f = 0; f < m_factor; ++f)
        if (nonZero[size_t(f)] > 1) m_activeBranches.push_back(f);
    m_history.assign(size_t(m_channels), std::vector<float>(size_t(m_length - 1 + kChunkFrames), 0.0f));
}

void TruePeakMeter::add(const float* interleaved, int64_t frames) {
    const int past = m_length - 1;
    for (int64_t done = 0; done < frames; done += kChunkFrames) {
        const int64_t count = std::min(kChunkFrames, frames - done);
        for (int c = 0; c < m_channels; ++c) {
            std::vector<float>& h = m_history[size_t(c)];
            float* x = h.data() + past;
            float samplePeak = m_peaks[size_t(c)];
            for (int64_t n = 0; n < count; ++n) {
                x[n] = interleaved[(done + n) * m_channels + c];
                samplePeak = std::max(samplePeak, std::fabs(x[n]));
            }
            float peak = samplePeak;
            for (int f : m_activeBranches)
                peak =
                    std::max(peak, branchPeak(x, count, m_coefficients.data() + size_t(f) * size_t(m_length),
                                              m_length));
            m_peaks[size_t(c)] = peak;
            std::copy(x + count - past, x + count, h.begin()); // the newest samples become the past
        }
    }
}

} // namespace segue::io
