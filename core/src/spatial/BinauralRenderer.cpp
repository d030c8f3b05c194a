// BinauralRenderer: direct convolution with crossfaded, onset-aligned HRIRs (BinauralRenderer.h).
//
// Inner loop: per ear and filter set, a run of consecutive output frames convolved at once,
//   y[i] = sum over j of reversed[j] * x[i + j]   (x: the history window of output frame 0),
// 8 output frames to a vector: each tap is broadcast and multiplied with 8 consecutive history samples,
// four vectors (32 frames) in flight so the additions do not wait on each other. Taps are stored reversed
// so the history runs forward. Every path sums each output frame in the same order, tap 0 first, one
// tap at a time, so the scalar, SSE2 and AVX paths are bit-identical (as the resampler's are,
// dsp/Interpolation.cpp), and a run cut anywhere gives the same frames.
#include "segue/core/spatial/BinauralRenderer.h"

#include "dsp/SimdPath.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SEGUE_HAVE_AVX_HRIR 1
#endif

namespace segue::spatial {

namespace {

constexpr int kChunkFrames = 64; // frames written to the history before they are convolved

// y[i] = sum_j taps[j] * x[i + j] for i in [0, count), tap 0 first.
void runScalar(const float* taps, int n, const float* x, float* y, int count) noexcept {
    for (int i = 0; i < count; ++i) {
        float acc = 0.0f;
        for (int j = 0; j < n; ++j)
            acc = acc + taps[j] * x[i + j];
        y[i] = acc;
    }
}

#ifdef __SSE2__
void runSse(const float* taps, int n, const float* x, float* y, int count) noexcept {
    int i = 0;
    for (; i + 16 <= count; i += 16) {
        __m128 a0 = _mm_setzero_ps(), a1 = _mm_setzero_ps(), a2 = _mm_setzero_ps(), a3 = _mm_setzero_ps();
        const float* p = x + i;
        for (int j = 0; j < n; ++j) {
            const __m128 t = _mm_set1_ps(taps[j]);
            a0 = _mm_add_ps(a0, _mm_mul_ps(t, _mm_loadu_ps(p + j)));
            a1 = _mm_add_ps(a1, _mm_mul_ps(t, _mm_loadu_ps(p + j + 4)));
            a2 = _mm_add_ps(a2, _mm_mul_ps(t, _mm_loadu_ps(p + j + 8)));
            a3 = _mm_add_ps(a3, _mm_mul_ps(t, _mm_loadu_ps(p + j + 12)));
        }
        _mm_storeu_ps(y + i, a0);
        _mm_storeu_ps(y + i + 4, a1);
        _mm_storeu_ps(y + i + 8, a2);
        _mm_storeu_ps(y + i + 12, a3);
    }
    for (; i + 4 <= count; i += 4) {
        __m128 a = _mm_setzero_ps();
        for (int j = 0; j < n; ++j)
            a = _mm_add_ps(a, _mm_mul_ps(_mm_set1_ps(taps[j]), _mm_loadu_ps(x + i + j)));
        _mm_storeu_ps(y + i, a);
    }
    runScalar(taps, n, x + i, y + i, count - i);
}
#endif

#ifdef SEGUE_HAVE_AVX_HRIR
__attribute__((target("avx"))) void runAvx(const float* taps, int n, const float* x, float* y,
                                           int count) noexcept {
    int i = 0;
    for (; i + 32 <= count; i += 32) {
        __m256 a0 = _mm256_setzero_ps(), a1 = _mm256_setzero_ps(), a2 = _mm256_setzero_ps(),
               a3 = _mm256_setzero_ps();
        const float* p = x + i;
        for (int j = 0; j < n; ++j) {
            const __m256 t = _mm256_broadcast_ss(taps + j);
            a0 = _mm256_add_ps(a0, _mm256_mul_ps(t, _mm256_loadu_ps(p + j)));
            a1 = _mm256_add_ps(a1, _mm256_mul_ps(t, _mm256_loadu_ps(p + j + 8)));
            a2 = _mm256_add_ps(a2, _mm256_mul_ps(t, _mm256_loadu_ps(p + j + 16)));
            a3 = _mm256_add_ps(a3, _mm256_mul_ps(t, _mm256_loadu_ps(p + j + 24)));
        }
        _mm256_storeu_ps(y + i, a0);
        _mm256_storeu_ps(y + i + 8, a1);
        _mm256_storeu_ps(y + i + 16, a2);
        _mm256_storeu_ps(y + i + 24, a3);
    }
    for (; i + 8 <= count; i += 8) {
        __m256 a = _mm256_setzero_ps();
        for (int j = 0; j < n; ++j)
            a = _mm256_add_ps(a, _mm256_mul_ps(_mm256_broadcast_ss(taps + j), _mm256_loadu_ps(x + i + j)));
        _mm256_storeu_ps(y + i, a);
    }
    for (; i + 4 <= count; i += 4) { // the SSE form inside the AVX function: the same order
        __m128 a = _mm_setzero_ps();
        for (int j = 0; j < n; ++j)
            a = _mm_add_ps(a, _mm_mul_ps(_mm_broadcast_ss(taps + j), _mm_loadu_ps(x + i + j)));
        _mm_storeu_ps(y + i, a);
    }
    for (; i < count; ++i) {
        float acc = 0.0f;
        for (int j = 0; j < n; ++j)
            acc = acc + taps[j] * x[i + j];
        y[i] = acc;
    }
}
#endif

using RunKernel = void (*)(const float*, int, const float*, float*, int) noexcept;

RunKernel runKernel() noexcept {
    switch (dsp::activeSimdPath()) {
#ifdef SEGUE_HAVE_AVX_HRIR
    case dsp::SimdPath::Avx:
        return runAvx;
#endif
#ifdef __SSE2__
    case dsp::SimdPath::Sse2:
        return runSse;
#endif
    default:
        return runScalar;
    }
}

} // namespace

void nearFieldGains(const Vec3& direction, double distanceMetres, double measuredMetres,
                    const BinauralConfig& config, double& leftGain, double& rightGain) noexcept {
    leftGain = rightGain = 1.0;
    if (!(distanceMetres < measuredMetres)) return;
    const Vec3 u = length(direction) > 0.0 ? normalized(direction) : Vec3{0.0, 0.0, -1.0};
    const double r = std::max(distanceMetres, config.nearFieldMinMetres);
    const Vec3 leftEar{-config.headRadiusMetres, 0.0, 0.0}, rightEar{config.headRadiusMetres, 0.0, 0.0};
    const auto gain = [&](const Vec3& ear) {
        const double near = r / length(u * r - ear), far = measuredMetres / length(u * measuredMetres - ear);
        return near / far;
    };
    leftGain = gain(leftEar);
    rightGain = gain(rightEar);
}

Result<void> BinauralRenderer::prepare(std::shared_ptr<const Hrtf> hrtf, const BinauralConfig& config) {
    if (!hrtf) return makeError(ErrorCode::InvalidArgument, "BinauralRenderer::prepare: no Hrtf");
    if (!(config.headRadiusMetres > 0.0 && config.headRadiusMetres < 0.5) ||
        !(config.nearFieldMinMetres > config.headRadiusMetres))
        return makeError(ErrorCode::InvalidArgument,
                         "BinauralRenderer::prepare: BinauralConfig.headRadiusMetres must be in (0, 0.5) m "
                         "and nearFieldMinMetres above it");
    m_taps = hrtf->filterFrames();
    const int needed = int(std::ceil(hrtf->maxDelayFrames())) + 2 + m_taps + kChunkFrames;
    m_capacity = 1;
    while (m_capacity < needed)
        m_capacity *= 2;
    m_ring.assign(size_t(m_capacity) * 2, 0.0f);
    m_scratch.assign(size_t(m_taps), 0.0f);
    for (FilterSet& set : m_sets)
        for (auto& r : set.reversed)
            r.assign(size_t(m_taps), 0.0f);
    m_hrtf = std::move(hrtf);
    m_config = config;
    reset();
    return {};
}

void BinauralRenderer::reset() noexcept {
    std::fill(m_ring.begin(), m_ring.end(), 0.0f);
    m_write = 0;
    m_fading = false;
    m_pending = false;
    m_current = 0;
    m_fadePosition = 0;
    m_fadeFrames = 1;
    // Until the first target: straight ahead at the data set's distance.
    if (m_hrtf) computeSet(m_sets[0], Target{{0.0, 0.0, -1.0}, m_hrtf->distanceMetres(), 1});
    m_snap = true;
}

void BinauralRenderer::computeSet(FilterSet& set, const Target& target) noexcept {
    const HrtfWeights w = m_hrtf->weights(target.direction);
    double gains[2];
    nearFieldGains(target.direction, target.distanceMetres, m_hrtf->distanceMetres(), m_config, gains[0],
                   gains[1]);
    for (int ear = 0; ear < 2; ++ear) {
        int whole = 0;
        set.delay[ear] = m_hrtf->earFilter(w, Ear(ear), gains[ear], m_scratch.data(), whole);
        set.wholeDelay[ear] = std::clamp(whole, 0, m_capacity - kChunkFrames - m_taps - 1);
        std::reverse_copy(m_scratch.begin(), m_scratch.end(), set.reversed[ear].begin());
    }
}

void BinauralRenderer::startTarget(const Target& target) noexcept {
    FilterSet& next = m_sets[1 - m_current];
    computeSet(next, target);
    const FilterSet& current = m_sets[m_current];
    bool same = true;
    for (int ear = 0; ear < 2; ++ear)
        same = same && next.wholeDelay[ear] == current.wholeDelay[ear] &&
               std::memcmp(next.reversed[ear].data(), current.reversed[ear].data(),
                           size_t(m_taps) * sizeof(float)) == 0;
    if (same) return; // a source that did not move costs one convolution per ear
    m_fading = true;
    m_fadePosition = 0;
    m_fadeFrames = std::max<int64_t>(1, target.fadeFrames);
}

void BinauralRenderer::setTarget(const Vec3& direction, double distanceMetres, int64_t fadeFrames) noexcept {
    if (!m_hrtf) return;
    const Target target{direction, distanceMetres, fadeFrames};
    if (m_snap) {
        m_snap = false;
        computeSet(m_sets[m_current], target);
        return;
    }
    if (m_fading) {
        m_pending = true;
        m_pendingTarget = target;
        return;
    }
    startTarget(target);
}

void BinauralRenderer::renderChunk(int frames, float* left, float* right) noexcept {
    const RunKernel run = runKernel();
    // Output frame i's window ends at ring index (m_write + i) & mask in the mirrored half: consecutive
    // frames are consecutive in memory until the index wraps, so a chunk is at most two runs.
    const int mask = m_capacity - 1;
    const int first = std::min(frames, m_capacity - m_write);
    float y[2][2][kChunkFrames]; // [set][ear]
    const int sets = m_fading ? 2 : 1;
    for (int s = 0; s < sets; ++s) {
        const FilterSet& set = m_sets[s == 0 ? m_current : 1 - m_current];
        for (int ear = 0; ear < 2; ++ear) {
            const float* taps = set.reversed[ear].data();
            const int back = m_capacity - (m_taps - 1) - set.wholeDelay[ear];
            run(taps, m_taps, m_ring.data() + m_write + back, y[s][ear], first);
            if (first < frames)
                run(taps, m_taps, m_ring.data() + ((m_write + first) & mask) + back, y[s][ear] + first,
                    frames - first);
        }
    }
    float* out[2] = {left, right};
    for (int ear = 0; ear < 2; ++ear) {
        if (!m_fading) {
            for (int i = 0; i < frames; ++i)
                out[ear][i] += y[0][ear][i];
            continue;
        }
        for (int i = 0; i < frames; ++i) {
            const float g = float(double(m_fadePosition + i + 1) / double(m_fadeFrames));
            const float a = y[0][ear][i], b = y[1][ear][i];
            out[ear][i] += a + g * (b - a);
        }
    }
}

void BinauralRenderer::render(const float* mono, float* left, float* right, int frames) noexcept {
    if (!m_hrtf) return;
    const int mask = m_capacity - 1;
    int done = 0;
    while (done < frames) {
        int n = std::min(kChunkFrames, frames - done);
        if (m_fading) n = int(std::min<int64_t>(n, m_fadeFrames - m_fadePosition));
        for (int i = 0; i < n; ++i) {
            const int k = (m_write + i) & mask;
            m_ring[size_t(k)] = m_ring[size_t(k + m_capacity)] = mono[done + i];
        }
        renderChunk(n, left + done, right + done);
        m_write = (m_write + n) & mask;
        done += n;
        if (m_fading) {
            m_fadePosition += n;
            if (m_fadePosition == m_fadeFrames) {
                m_current = 1 - m_current;
                m_fading = false;
                if (m_pending) {
                    m_pending = false;
                    startTarget(m_pendingTarget);
                }
            }
        }
    }
}

} // namespace segue::spatial
