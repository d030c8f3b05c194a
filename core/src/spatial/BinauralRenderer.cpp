// BinauralRenderer: direct convolution with crossfaded, onset-aligned HRIRs (BinauralRenderer.h).
//
// Inner loop: per output frame and ear, one dot product of filterFrames taps with the history window
// that ends `wholeDelay` frames back (two per ear during a crossfade). Taps are stored reversed so both
// operands run forward. One summation order for every instruction set: lane j (0..7) accumulates the
// products of taps 8g + j, and the frame is ((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7)), so the
// scalar, SSE2 and AVX paths are bit-identical (as the resampler's, dsp/Interpolation.cpp).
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

[[maybe_unused]] inline float dotScalar(const float* a, const float* b, int taps) noexcept {
    float l[8] = {};
    for (int g = 0; g < taps; g += 8)
        for (int j = 0; j < 8; ++j)
            l[j] = l[j] + a[g + j] * b[g + j];
    return ((l[0] + l[4]) + (l[2] + l[6])) + ((l[1] + l[5]) + (l[3] + l[7]));
}

#ifdef __SSE2__
inline float dotSse(const float* a, const float* b, int taps) noexcept {
    __m128 acc0 = _mm_setzero_ps(), acc1 = _mm_setzero_ps();
    for (int g = 0; g < taps; g += 8) {
        acc0 = _mm_add_ps(acc0, _mm_mul_ps(_mm_loadu_ps(a + g), _mm_loadu_ps(b + g)));
        acc1 = _mm_add_ps(acc1, _mm_mul_ps(_mm_loadu_ps(a + g + 4), _mm_loadu_ps(b + g + 4)));
    }
    __m128 v = _mm_add_ps(acc0, acc1);             // l_j + l_(j+4)
    v = _mm_add_ps(v, _mm_movehl_ps(v, v));        // (l0 + l4) + (l2 + l6), (l1 + l5) + (l3 + l7)
    v = _mm_add_ss(v, _mm_shuffle_ps(v, v, 0x55)); // their sum
    return _mm_cvtss_f32(v);
}
#endif

#ifdef SEGUE_HAVE_AVX_HRIR
__attribute__((target("avx"))) inline float dotAvx(const float* a, const float* b, int taps) noexcept {
    __m256 acc = _mm256_setzero_ps();
    for (int g = 0; g < taps; g += 8)
        acc = _mm256_add_ps(acc, _mm256_mul_ps(_mm256_loadu_ps(a + g), _mm256_loadu_ps(b + g)));
    __m128 v = _mm_add_ps(_mm256_castps256_ps128(acc), _mm256_extractf128_ps(acc, 1));
    v = _mm_add_ps(v, _mm_movehl_ps(v, v));
    v = _mm_add_ss(v, _mm_shuffle_ps(v, v, 0x55));
    return _mm_cvtss_f32(v);
}
#endif

struct ChunkArgs {
    const float* ring;  // mirrored history; frame i of the chunk is at ring index first + i (mod capacity)
    int first, mask, capacity, taps;
    const float* filters[2][2]; // [set: current, next][ear], reversed taps
    int delays[2][2];
    bool fading;
    int64_t fadePosition, fadeFrames;
};

enum class Dot { Scalar, Sse, Avx };

template <Dot D> inline float dotOf(const float* a, const float* b, int taps) noexcept {
#ifdef SEGUE_HAVE_AVX_HRIR
    if constexpr (D == Dot::Avx) return dotAvx(a, b, taps);
#endif
#ifdef __SSE2__
    if constexpr (D == Dot::Sse) return dotSse(a, b, taps);
#endif
    return dotScalar(a, b, taps);
}

template <Dot D> void chunk(const ChunkArgs& c, float* left, float* right, int frames) noexcept {
    float* out[2] = {left, right};
    for (int i = 0; i < frames; ++i) {
        // The window of taps frames that ends at this frame, in the mirrored half of the ring.
        const float* end = c.ring + ((c.first + i) & c.mask) + c.capacity - (c.taps - 1);
        if (!c.fading) {
            for (int ear = 0; ear < 2; ++ear)
                out[ear][i] += dotOf<D>(c.filters[0][ear], end - c.delays[0][ear], c.taps);
        } else {
            const float g = float(double(c.fadePosition + i + 1) / double(c.fadeFrames));
            for (int ear = 0; ear < 2; ++ear) {
                const float a = dotOf<D>(c.filters[0][ear], end - c.delays[0][ear], c.taps);
                const float b = dotOf<D>(c.filters[1][ear], end - c.delays[1][ear], c.taps);
                out[ear][i] += a + g * (b - a);
            }
        }
    }
}

#ifdef SEGUE_HAVE_AVX_HRIR
template <>
__attribute__((target("avx"))) void chunk<Dot::Avx>(const ChunkArgs& c, float* left, float* right,
                                                   int frames) noexcept {
    float* out[2] = {left, right};
    for (int i = 0; i < frames; ++i) {
        const float* end = c.ring + ((c.first + i) & c.mask) + c.capacity - (c.taps - 1);
        if (!c.fading) {
            for (int ear = 0; ear < 2; ++ear)
                out[ear][i] += dotAvx(c.filters[0][ear], end - c.delays[0][ear], c.taps);
        } else {
            const float g = float(double(c.fadePosition + i + 1) / double(c.fadeFrames));
            for (int ear = 0; ear < 2; ++ear) {
                const float a = dotAvx(c.filters[0][ear], end - c.delays[0][ear], c.taps);
                const float b = dotAvx(c.filters[1][ear], end - c.delays[1][ear], c.taps);
                out[ear][i] += a + g * (b - a);
            }
        }
    }
}
#endif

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
    ChunkArgs c{};
    c.ring = m_ring.data();
    c.first = m_write;
    c.mask = m_capacity - 1;
    c.capacity = m_capacity;
    c.taps = m_taps;
    const FilterSet* sets[2] = {&m_sets[m_current], &m_sets[1 - m_current]};
    for (int s = 0; s < 2; ++s)
        for (int ear = 0; ear < 2; ++ear) {
            c.filters[s][ear] = sets[s]->reversed[ear].data();
            c.delays[s][ear] = sets[s]->wholeDelay[ear];
        }
    c.fading = m_fading;
    c.fadePosition = m_fadePosition;
    c.fadeFrames = m_fadeFrames;
    switch (dsp::activeSimdPath()) {
#ifdef SEGUE_HAVE_AVX_HRIR
    case dsp::SimdPath::Avx:
        chunk<Dot::Avx>(c, left, right, frames);
        break;
#endif
#ifdef __SSE2__
    case dsp::SimdPath::Sse2:
        chunk<Dot::Sse>(c, left, right, frames);
        break;
#endif
    default:
        chunk<Dot::Scalar>(c, left, right, frames);
        break;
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
