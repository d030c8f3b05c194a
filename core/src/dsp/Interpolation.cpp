// Resampling kernels: the mixer's inner loop (see segue/core/Interpolation.h and dsp/SincTable.h).
//
// Positions advance in exact 32.32 integer arithmetic: output frame n reads around
// pos.frame + ((pos.frac + n * step) >> 32) with fraction uint32(pos.frac + n * step).
//
// Determinism: the scalar, SSE2 and AVX paths perform the same IEEE operations in the same order, so the
// output does not depend on the block size, on how a render is split into calls, or on the instruction set
// (AVX is picked at run time for the sinc tier; the [dsp] tests force each path and compare bits). The build
// uses -ffp-contract=off (no fused multiply-add) and no -ffast-math, and the AVX code enables no FMA.
//
// Specialised per channel count (1 or 2); linear and cubic compute 4 output frames per SSE2 step (gathering
// the 4 source windows and transposing), sinc computes one frame at a time with the taps across lanes.
//
// Threads: resample() is [audio]: noexcept, no allocation, no lock.

#include "segue/core/Interpolation.h"

#include "dsp/SimdPath.h"
#include "dsp/SincTable.h"

#include <atomic>
#include <cmath>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SEGUE_HAVE_AVX_SINC 1
#endif

namespace segue {

const char* toString(InterpolationTier tier) noexcept {
    switch (tier) {
    case InterpolationTier::Linear:
        return "linear";
    case InterpolationTier::Cubic:
        return "cubic";
    case InterpolationTier::Sinc:
        return "sinc";
    }
    return "unknown";
}

bool parseInterpolationTier(const char* text, InterpolationTier& out) noexcept {
    if (text == nullptr) return false;
    for (InterpolationTier tier :
         {InterpolationTier::Linear, InterpolationTier::Cubic, InterpolationTier::Sinc}) {
        if (std::strcmp(text, toString(tier)) == 0) {
            out = tier;
            return true;
        }
    }
    return false;
}

uint64_t stepFromRatio(double ratio) noexcept {
    // Round to nearest; NaN and negative ratios give 0, huge ones saturate (callers clamp to kMaxStep).
    if (!(ratio > 0.0)) return 0;
    const double scaled = ratio * double(kFixedOne);
    if (scaled >= 18446744073709549568.0) return ~uint64_t{0};
    return uint64_t(std::nearbyint(scaled));
}

double ratioFromStep(uint64_t step) noexcept {
    return double(step) / double(kFixedOne);
}

KernelExtent kernelExtent(InterpolationTier tier, uint64_t step) noexcept {
    switch (tier) {
    case InterpolationTier::Linear:
        return {0, 1};
    case InterpolationTier::Cubic:
        return {1, 2};
    case InterpolationTier::Sinc: {
        const SincTable::Scale& scale = sincTable().forStep(step);
        return {scale.half - 1, scale.half};
    }
    }
    return {0, 0};
}

namespace {

constexpr float kFracToFloat = 1.0f / 16777216.0f; // 2^-24

// The fraction as a float in [0, 1): its top 24 bits, exactly representable.
inline float fracToFloat(uint32_t frac) noexcept {
    return float(int32_t(frac >> 8)) * kFracToFloat;
}

// ---- per-frame scalar kernels (the SIMD paths compute exactly these operations per lane) ------------------

inline float linearKernel(float s0, float s1, float u) noexcept {
    return s0 + u * (s1 - s0);
}

struct CubicCoefficients {
    float cm1, c0, c1, c2;
};

// 4-point 3rd-order Lagrange through source frames -1, 0, 1, 2 at position u in [0, 1).
inline CubicCoefficients cubicCoefficients(float u) noexcept {
    const float um1 = u - 1.0f;
    const float um2 = u - 2.0f;
    const float up1 = u + 1.0f;
    const float t = u * um1;
    const float q = up1 * um2;
    return {(t * um2) * (-1.0f / 6.0f), (q * um1) * 0.5f, (q * u) * -0.5f, (up1 * t) * (1.0f / 6.0f)};
}

inline float cubicKernel(const CubicCoefficients& c, float sm1, float s0, float s1, float s2) noexcept {
    return ((c.cm1 * sm1 + c.c0 * s0) + c.c1 * s1) + c.c2 * s2;
}

// Walks the 32.32 position: frame n reads at base + (acc >> 32) with fraction uint32(acc).
struct Walker {
    uint64_t acc;
    uint64_t step;
    int64_t index() const noexcept { return int64_t(acc >> 32); }
    uint32_t frac() const noexcept { return uint32_t(acc); }
    void next() noexcept { acc += step; }
};

// ---- linear ---------------------------------------------------------------------------------------------

template <int C>
void resampleLinear(const float* p, Walker& w, float* outL, float* outR, int frames) noexcept {
    int n = 0;
#ifdef __SSE2__
    const __m128 scale = _mm_set1_ps(kFracToFloat);
    const int simdFrames = dsp::activeSimdPath() == dsp::SimdPath::Scalar ? 0 : frames;
    for (; n + 4 <= simdFrames; n += 4) {
        const uint64_t a0 = w.acc, a1 = a0 + w.step, a2 = a1 + w.step, a3 = a2 + w.step;
        w.acc = a3 + w.step;
        const __m128i fr =
            _mm_set_epi32(int(uint32_t(a3)), int(uint32_t(a2)), int(uint32_t(a1)), int(uint32_t(a0)));
        const __m128 u = _mm_mul_ps(_mm_cvtepi32_ps(_mm_srli_epi32(fr, 8)), scale);
        const float* f0 = p + int64_t(a0 >> 32) * C;
        const float* f1 = p + int64_t(a1 >> 32) * C;
        const float* f2 = p + int64_t(a2 >> 32) * C;
        const float* f3 = p + int64_t(a3 >> 32) * C;
        if constexpr (C == 1) {
            const __m128 zero = _mm_setzero_ps();
            const __m128 x0 = _mm_loadl_pi(zero, reinterpret_cast<const __m64*>(f0));
            const __m128 x1 = _mm_loadl_pi(zero, reinterpret_cast<const __m64*>(f1));
            const __m128 x2 = _mm_loadl_pi(zero, reinterpret_cast<const __m64*>(f2));
            const __m128 x3 = _mm_loadl_pi(zero, reinterpret_cast<const __m64*>(f3));
            const __m128 x01 = _mm_unpacklo_ps(x0, x1); // s0(0) s0(1) s1(0) s1(1)
            const __m128 x23 = _mm_unpacklo_ps(x2, x3);
            const __m128 s0 = _mm_movelh_ps(x01, x23);
            const __m128 s1 = _mm_movehl_ps(x23, x01);
            _mm_storeu_ps(outL + n, _mm_add_ps(s0, _mm_mul_ps(u, _mm_sub_ps(s1, s0))));
        } else {
            __m128 l0 = _mm_loadu_ps(f0); // L0 R0 L1 R1
            __m128 r0 = _mm_loadu_ps(f1);
            __m128 l1 = _mm_loadu_ps(f2);
            __m128 r1 = _mm_loadu_ps(f3);
            _MM_TRANSPOSE4_PS(l0, r0, l1, r1);
            _mm_storeu_ps(outL + n, _mm_add_ps(l0, _mm_mul_ps(u, _mm_sub_ps(l1, l0))));
            _mm_storeu_ps(outR + n, _mm_add_ps(r0, _mm_mul_ps(u, _mm_sub_ps(r1, r0))));
        }
    }
#endif
    for (; n < frames; ++n, w.next()) {
        const float* f = p + w.index() * C;
        const float u = fracToFloat(w.frac());
        outL[n] = linearKernel(f[0], f[C], u);
        if constexpr (C == 2) outR[n] = linearKernel(f[1], f[3], u);
    }
}

// ---- cubic ----------------------------------------------------------------------------------------------

template <int C>
void resampleCubic(const float* p, Walker& w, float* outL, float* outR, int frames) noexcept {
    int n = 0;
#ifdef __SSE2__
    const __m128 scale = _mm_set1_ps(kFracToFloat);
    const __m128 one = _mm_set1_ps(1.0f);
    const __m128 two = _mm_set1_ps(2.0f);
    const __m128 kM6 = _mm_set1_ps(-1.0f / 6.0f);
    const __m128 kP6 = _mm_set1_ps(1.0f / 6.0f);
    const __m128 kP2 = _mm_set1_ps(0.5f);
    const __m128 kM2 = _mm_set1_ps(-0.5f);
    const int simdFrames = dsp::activeSimdPath() == dsp::SimdPath::Scalar ? 0 : frames;
    for (; n + 4 <= simdFrames; n += 4) {
        const uint64_t a0 = w.acc, a1 = a0 + w.step, a2 = a1 + w.step, a3 = a2 + w.step;
        w.acc = a3 + w.step;
        const __m128i fr =
            _mm_set_epi32(int(uint32_t(a3)), int(uint32_t(a2)), int(uint32_t(a1)), int(uint32_t(a0)));
        const __m128 u = _mm_mul_ps(_mm_cvtepi32_ps(_mm_srli_epi32(fr, 8)), scale);
        const __m128 um1 = _mm_sub_ps(u, one);
        const __m128 um2 = _mm_sub_ps(u, two);
        const __m128 up1 = _mm_add_ps(u, one);
        const __m128 t = _mm_mul_ps(u, um1);
        const __m128 q = _mm_mul_ps(up1, um2);
        const __m128 cm1 = _mm_mul_ps(_mm_mul_ps(t, um2), kM6);
        const __m128 c0 = _mm_mul_ps(_mm_mul_ps(q, um1), kP2);
        const __m128 c1 = _mm_mul_ps(_mm_mul_ps(q, u), kM2);
        const __m128 c2 = _mm_mul_ps(_mm_mul_ps(up1, t), kP6);
        const float* f0 = p + (int64_t(a0 >> 32) - 1) * C;
        const float* f1 = p + (int64_t(a1 >> 32) - 1) * C;
        const float* f2 = p + (int64_t(a2 >> 32) - 1) * C;
        const float* f3 = p + (int64_t(a3 >> 32) - 1) * C;
        auto dot = [&](__m128 sm1, __m128 s0, __m128 s1, __m128 s2) {
            return _mm_add_ps(
                _mm_add_ps(_mm_add_ps(_mm_mul_ps(cm1, sm1), _mm_mul_ps(c0, s0)), _mm_mul_ps(c1, s1)),
                _mm_mul_ps(c2, s2));
        };
        if constexpr (C == 1) {
            __m128 x0 = _mm_loadu_ps(f0);
            __m128 x1 = _mm_loadu_ps(f1);
            __m128 x2 = _mm_loadu_ps(f2);
            __m128 x3 = _mm_loadu_ps(f3);
            _MM_TRANSPOSE4_PS(x0, x1, x2, x3);
            _mm_storeu_ps(outL + n, dot(x0, x1, x2, x3));
        } else {
            const __m128 a0v = _mm_loadu_ps(f0), b0v = _mm_loadu_ps(f0 + 4);
            const __m128 a1v = _mm_loadu_ps(f1), b1v = _mm_loadu_ps(f1 + 4);
            const __m128 a2v = _mm_loadu_ps(f2), b2v = _mm_loadu_ps(f2 + 4);
            const __m128 a3v = _mm_loadu_ps(f3), b3v = _mm_loadu_ps(f3 + 4);
            __m128 l0 = _mm_shuffle_ps(a0v, b0v, _MM_SHUFFLE(2, 0, 2, 0));
            __m128 l1 = _mm_shuffle_ps(a1v, b1v, _MM_SHUFFLE(2, 0, 2, 0));
            __m128 l2 = _mm_shuffle_ps(a2v, b2v, _MM_SHUFFLE(2, 0, 2, 0));
            __m128 l3 = _mm_shuffle_ps(a3v, b3v, _MM_SHUFFLE(2, 0, 2, 0));
            __m128 r0 = _mm_shuffle_ps(a0v, b0v, _MM_SHUFFLE(3, 1, 3, 1));
            __m128 r1 = _mm_shuffle_ps(a1v, b1v, _MM_SHUFFLE(3, 1, 3, 1));
            __m128 r2 = _mm_shuffle_ps(a2v, b2v, _MM_SHUFFLE(3, 1, 3, 1));
            __m128 r3 = _mm_shuffle_ps(a3v, b3v, _MM_SHUFFLE(3, 1, 3, 1));
            _MM_TRANSPOSE4_PS(l0, l1, l2, l3);
            _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
            _mm_storeu_ps(outL + n, dot(l0, l1, l2, l3));
            _mm_storeu_ps(outR + n, dot(r0, r1, r2, r3));
        }
    }
#endif
    for (; n < frames; ++n, w.next()) {
        const float* f = p + (w.index() - 1) * C;
        const CubicCoefficients c = cubicCoefficients(fracToFloat(w.frac()));
        outL[n] = cubicKernel(c, f[0], f[C], f[2 * C], f[3 * C]);
        if constexpr (C == 2) outR[n] = cubicKernel(c, f[1], f[3], f[5], f[7]);
    }
}

// ---- path selection -------------------------------------------------------------------------------------

std::atomic<uint8_t> g_simdLimit{uint8_t(dsp::SimdPath::Avx)};

dsp::SimdPath widestSimdPath() noexcept {
#ifdef SEGUE_HAVE_AVX_SINC
    static const bool hasAvx = __builtin_cpu_supports("avx");
    if (hasAvx) return dsp::SimdPath::Avx;
#endif
#ifdef __SSE2__
    return dsp::SimdPath::Sse2;
#else
    return dsp::SimdPath::Scalar;
#endif
}

// ---- sinc -----------------------------------------------------------------------------------------------
//
// Per output frame: coefficient row = row[p] + f * (row[p + 1] - row[p]), then a dot product with the
// source window. Taps come in groups of 8 (taps is a multiple of 8). One summation order for every path:
//   mono    lane j (0..7) accumulates taps 8g + j over the groups g; the frame is
//           ((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7)).
//   stereo  four accumulators of L R L R lanes: ae and be take taps 8g + 0..1 and 8g + 2..3, ao and bo take
//           8g + 4..5 and 8g + 6..7; v = (ae + be) + (ao + bo), then L = v0 + v2 and R = v1 + v3.
// The scalar, SSE2 and AVX paths are bit-identical, so AVX is chosen at run time without changing a render.

struct SincFrame {
    const float* r0; // row p
    const float* r1; // row p + 1
    float f;         // position between the rows
    const float* s;  // first source frame read
};

template <int C>
inline SincFrame sincFrame(const float* p, const Walker& w, const SincTable::Scale& scale) noexcept {
    const uint64_t ph = uint64_t(w.frac()) * scale.phases;
    const float* r0 = scale.rows + size_t(ph >> 32) * size_t(scale.taps);
    return {r0, r0 + scale.taps, fracToFloat(uint32_t(ph)), p + (w.index() - (scale.half - 1)) * C};
}

template <int C>
[[maybe_unused]] void resampleSincScalar(const float* p, Walker& w, const SincTable::Scale& scale,
                                         float* outL, float* outR, int frames) noexcept {
    const int taps = scale.taps;
    for (int n = 0; n < frames; ++n, w.next()) {
        const SincFrame k = sincFrame<C>(p, w, scale);
        if constexpr (C == 1) {
            float l[8] = {};
            for (int g = 0; g < taps; g += 8) {
                for (int j = 0; j < 8; ++j) {
                    const float c = k.r0[g + j] + k.f * (k.r1[g + j] - k.r0[g + j]);
                    l[j] = l[j] + c * k.s[g + j];
                }
            }
            float v[4];
            for (int j = 0; j < 4; ++j)
                v[j] = l[j] + l[j + 4];
            outL[n] = (v[0] + v[2]) + (v[1] + v[3]);
        } else {
            float ae[4] = {}, be[4] = {}, ao[4] = {}, bo[4] = {};
            for (int g = 0; g < taps; g += 8) {
                float c[8];
                for (int j = 0; j < 8; ++j)
                    c[j] = k.r0[g + j] + k.f * (k.r1[g + j] - k.r0[g + j]);
                const float* x = k.s + 2 * g;
                for (int j = 0; j < 4; ++j) {
                    ae[j] = ae[j] + c[j / 2] * x[j];
                    be[j] = be[j] + c[2 + j / 2] * x[4 + j];
                    ao[j] = ao[j] + c[4 + j / 2] * x[8 + j];
                    bo[j] = bo[j] + c[6 + j / 2] * x[12 + j];
                }
            }
            float v[4];
            for (int j = 0; j < 4; ++j)
                v[j] = (ae[j] + be[j]) + (ao[j] + bo[j]);
            outL[n] = v[0] + v[2];
            outR[n] = v[1] + v[3];
        }
    }
}

#ifdef __SSE2__
template <int C>
void resampleSincSse(const float* p, Walker& w, const SincTable::Scale& scale, float* outL, float* outR,
                     int frames) noexcept {
    const int taps = scale.taps;
    for (int n = 0; n < frames; ++n, w.next()) {
        const SincFrame k = sincFrame<C>(p, w, scale);
        const __m128 vf = _mm_set1_ps(k.f);
        auto coefficients = [&](int i) {
            const __m128 a = _mm_load_ps(k.r0 + i), b = _mm_load_ps(k.r1 + i);
            return _mm_add_ps(a, _mm_mul_ps(vf, _mm_sub_ps(b, a)));
        };
        if constexpr (C == 1) {
            __m128 acc0 = _mm_setzero_ps();
            __m128 acc1 = _mm_setzero_ps();
            for (int g = 0; g < taps; g += 8) {
                acc0 = _mm_add_ps(acc0, _mm_mul_ps(coefficients(g), _mm_loadu_ps(k.s + g)));
                acc1 = _mm_add_ps(acc1, _mm_mul_ps(coefficients(g + 4), _mm_loadu_ps(k.s + g + 4)));
            }
            __m128 v = _mm_add_ps(acc0, acc1);             // v_j = l_j + l_(j+4)
            v = _mm_add_ps(v, _mm_movehl_ps(v, v));        // v0 + v2, v1 + v3
            v = _mm_add_ss(v, _mm_shuffle_ps(v, v, 0x55)); // (v0 + v2) + (v1 + v3)
            outL[n] = _mm_cvtss_f32(v);
        } else {
            __m128 ae = _mm_setzero_ps(), be = _mm_setzero_ps(), ao = _mm_setzero_ps(), bo = _mm_setzero_ps();
            for (int g = 0; g < taps; g += 8) {
                const float* x = k.s + 2 * g;
                const __m128 c0 = coefficients(g), c1 = coefficients(g + 4);
                ae = _mm_add_ps(ae, _mm_mul_ps(_mm_unpacklo_ps(c0, c0), _mm_loadu_ps(x)));
                be = _mm_add_ps(be, _mm_mul_ps(_mm_unpackhi_ps(c0, c0), _mm_loadu_ps(x + 4)));
                ao = _mm_add_ps(ao, _mm_mul_ps(_mm_unpacklo_ps(c1, c1), _mm_loadu_ps(x + 8)));
                bo = _mm_add_ps(bo, _mm_mul_ps(_mm_unpackhi_ps(c1, c1), _mm_loadu_ps(x + 12)));
            }
            __m128 v = _mm_add_ps(_mm_add_ps(ae, be), _mm_add_ps(ao, bo)); // L R L R
            v = _mm_add_ps(v, _mm_movehl_ps(v, v));                        // L R
            outL[n] = _mm_cvtss_f32(v);
            outR[n] = _mm_cvtss_f32(_mm_shuffle_ps(v, v, 0x55));
        }
    }
}
#endif

#ifdef SEGUE_HAVE_AVX_SINC
// AVX without FMA: the same products and sums as the SSE2 path, 8 lanes at a time.
template <int C>
__attribute__((target("avx"))) void resampleSincAvx(const float* p, Walker& w, const SincTable::Scale& scale,
                                                    float* outL, float* outR, int frames) noexcept {
    const int taps = scale.taps;
    for (int n = 0; n < frames; ++n, w.next()) {
        const SincFrame k = sincFrame<C>(p, w, scale);
        const __m256 vf = _mm256_set1_ps(k.f);
        __m256 acc0 = _mm256_setzero_ps(); // mono: lanes 0..7; stereo: ae | ao
        __m256 acc1 = _mm256_setzero_ps(); // stereo: be | bo
        for (int g = 0; g < taps; g += 8) {
            const __m256 a = _mm256_load_ps(k.r0 + g), b = _mm256_load_ps(k.r1 + g);
            const __m256 c = _mm256_add_ps(a, _mm256_mul_ps(vf, _mm256_sub_ps(b, a)));
            if constexpr (C == 1) {
                acc0 = _mm256_add_ps(acc0, _mm256_mul_ps(c, _mm256_loadu_ps(k.s + g)));
            } else {
                const float* x = k.s + 2 * g;
                const __m256 xa =
                    _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(x)), _mm_loadu_ps(x + 8), 1);
                const __m256 xb = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(x + 4)),
                                                       _mm_loadu_ps(x + 12), 1);
                acc0 = _mm256_add_ps(acc0, _mm256_mul_ps(_mm256_unpacklo_ps(c, c), xa));
                acc1 = _mm256_add_ps(acc1, _mm256_mul_ps(_mm256_unpackhi_ps(c, c), xb));
            }
        }
        if constexpr (C == 1) {
            __m128 v = _mm_add_ps(_mm256_castps256_ps128(acc0), _mm256_extractf128_ps(acc0, 1));
            v = _mm_add_ps(v, _mm_movehl_ps(v, v));
            v = _mm_add_ss(v, _mm_shuffle_ps(v, v, 0x55));
            outL[n] = _mm_cvtss_f32(v);
        } else {
            const __m256 ab = _mm256_add_ps(acc0, acc1); // (ae + be) | (ao + bo)
            __m128 v = _mm_add_ps(_mm256_castps256_ps128(ab), _mm256_extractf128_ps(ab, 1));
            v = _mm_add_ps(v, _mm_movehl_ps(v, v));
            outL[n] = _mm_cvtss_f32(v);
            outR[n] = _mm_cvtss_f32(_mm_shuffle_ps(v, v, 0x55));
        }
    }
}

#endif

template <int C>
void resampleSinc(const float* p, Walker& w, const SincTable::Scale& scale, float* outL, float* outR,
                  int frames) noexcept {
    [[maybe_unused]] const dsp::SimdPath path = dsp::activeSimdPath();
#ifdef SEGUE_HAVE_AVX_SINC
    if (path == dsp::SimdPath::Avx) return resampleSincAvx<C>(p, w, scale, outL, outR, frames);
#endif
#ifdef __SSE2__
    if (path != dsp::SimdPath::Scalar) return resampleSincSse<C>(p, w, scale, outL, outR, frames);
#endif
    resampleSincScalar<C>(p, w, scale, outL, outR, frames);
}

template <int C> void passThrough(const float* p, float* outL, float* outR, int frames) noexcept {
    if constexpr (C == 1) {
        std::memcpy(outL, p, size_t(frames) * sizeof(float));
    } else {
        for (int n = 0; n < frames; ++n) {
            outL[n] = p[2 * n];
            outR[n] = p[2 * n + 1];
        }
    }
}

template <int C>
void resampleChannels(InterpolationTier tier, const float* src, SourcePosition& pos, uint64_t step,
                      float* outL, float* outR, int frames) noexcept {
    const float* p = src + pos.frame * C;
    if (step == kFixedOne && pos.frac == 0) {
        passThrough<C>(p, outL, outR, frames);
        pos.frame += frames;
        return;
    }
    Walker w{pos.frac, step};
    switch (tier) {
    case InterpolationTier::Linear:
        resampleLinear<C>(p, w, outL, outR, frames);
        break;
    case InterpolationTier::Cubic:
        resampleCubic<C>(p, w, outL, outR, frames);
        break;
    case InterpolationTier::Sinc:
        resampleSinc<C>(p, w, sincTable().forStep(step), outL, outR, frames);
        break;
    }
    pos.frame += int64_t(w.acc >> 32);
    pos.frac = uint32_t(w.acc);
}

} // namespace

namespace dsp {

void setSimdPathLimit(SimdPath limit) noexcept {
    g_simdLimit.store(uint8_t(limit), std::memory_order_relaxed);
}

SimdPath activeSimdPath() noexcept {
    const uint8_t limit = g_simdLimit.load(std::memory_order_relaxed);
    const uint8_t widest = uint8_t(widestSimdPath());
    return SimdPath(limit < widest ? limit : widest);
}

const char* toString(SimdPath path) noexcept {
    switch (path) {
    case SimdPath::Scalar:
        return "scalar";
    case SimdPath::Sse2:
        return "sse2";
    case SimdPath::Avx:
        return "avx";
    }
    return "unknown";
}

} // namespace dsp

// [audio] Any channel count other than 2 is read as mono.
void resample(InterpolationTier tier, const float* src, int channels, SourcePosition& pos, uint64_t step,
              float* outLeft, float* outRight, int frames) noexcept {
    if (frames <= 0) return;
    if (channels == 2) {
        resampleChannels<2>(tier, src, pos, step, outLeft, outRight, frames);
    } else {
        resampleChannels<1>(tier, src, pos, step, outLeft, outRight, frames);
    }
}

} // namespace segue
