// Resampling kernels: the mixer's inner loop (see segue/core/Interpolation.h and dsp/SincTable.h).
//
// Positions advance in exact 32.32 integer arithmetic: output frame n reads around
// pos.frame + ((pos.frac + n * step) >> 32) with fraction uint32(pos.frac + n * step).
//
// Determinism: the SSE2 paths and the scalar paths perform the same IEEE operations in the same order, so
// the output does not depend on the block size, on how a render is split into calls, or on whether SSE2 is
// available. The build uses -ffp-contract=off (no fused multiply-add) and no -ffast-math.
//
// Threads: resample() is [audio]: noexcept, no allocation, no lock.

#include "segue/core/Interpolation.h"

#include "dsp/SincTable.h"

#include <cmath>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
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
    for (; n + 4 <= frames; n += 4) {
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
    for (; n + 4 <= frames; n += 4) {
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

// ---- sinc -----------------------------------------------------------------------------------------------
//
// Per output frame: coefficient row = row[p] + f * (row[p + 1] - row[p]), then a dot product with the
// source window. Mono accumulates taps in 8 lanes (tap i in lane i mod 8), reduced as
// ((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7)). Stereo accumulates 4 lanes per channel.

template <int C>
void resampleSinc(const float* p, Walker& w, const SincTable::Scale& scale, float* outL, float* outR,
                  int frames) noexcept {
    const int taps = scale.taps;
    const int64_t before = scale.half - 1;
    const uint64_t phases = scale.phases;
    for (int n = 0; n < frames; ++n, w.next()) {
        const uint64_t ph = uint64_t(w.frac()) * phases;
        const float* r0 = scale.rows + size_t(ph >> 32) * size_t(taps);
        const float* r1 = r0 + taps;
        const float f = fracToFloat(uint32_t(ph));
        const float* s = p + (w.index() - before) * C;
#ifdef __SSE2__
        const __m128 vf = _mm_set1_ps(f);
        if constexpr (C == 1) {
            __m128 acc0 = _mm_setzero_ps();
            __m128 acc1 = _mm_setzero_ps();
            for (int k = 0; k < taps; k += 8) {
                const __m128 a0 = _mm_load_ps(r0 + k), b0 = _mm_load_ps(r1 + k);
                const __m128 a1 = _mm_load_ps(r0 + k + 4), b1 = _mm_load_ps(r1 + k + 4);
                const __m128 c0 = _mm_add_ps(a0, _mm_mul_ps(vf, _mm_sub_ps(b0, a0)));
                const __m128 c1 = _mm_add_ps(a1, _mm_mul_ps(vf, _mm_sub_ps(b1, a1)));
                acc0 = _mm_add_ps(acc0, _mm_mul_ps(c0, _mm_loadu_ps(s + k)));
                acc1 = _mm_add_ps(acc1, _mm_mul_ps(c1, _mm_loadu_ps(s + k + 4)));
            }
            __m128 v = _mm_add_ps(acc0, acc1);             // v_j = l_j + l_(j+4)
            v = _mm_add_ps(v, _mm_movehl_ps(v, v));        // v0 + v2, v1 + v3
            v = _mm_add_ss(v, _mm_shuffle_ps(v, v, 0x55)); // (v0 + v2) + (v1 + v3)
            outL[n] = _mm_cvtss_f32(v);
        } else {
            __m128 accA = _mm_setzero_ps(); // L(tap 4g) R(tap 4g) L(4g+1) R(4g+1)
            __m128 accB = _mm_setzero_ps(); // L(4g+2) R(4g+2) L(4g+3) R(4g+3)
            for (int k = 0; k < taps; k += 4) {
                const __m128 a = _mm_load_ps(r0 + k), b = _mm_load_ps(r1 + k);
                const __m128 c = _mm_add_ps(a, _mm_mul_ps(vf, _mm_sub_ps(b, a)));
                accA = _mm_add_ps(accA, _mm_mul_ps(_mm_unpacklo_ps(c, c), _mm_loadu_ps(s + 2 * k)));
                accB = _mm_add_ps(accB, _mm_mul_ps(_mm_unpackhi_ps(c, c), _mm_loadu_ps(s + 2 * k + 4)));
            }
            __m128 v = _mm_add_ps(accA, accB);      // L_even R_even L_odd R_odd
            v = _mm_add_ps(v, _mm_movehl_ps(v, v)); // L R
            outL[n] = _mm_cvtss_f32(v);
            outR[n] = _mm_cvtss_f32(_mm_shuffle_ps(v, v, 0x55));
        }
#else
        if constexpr (C == 1) {
            float l[8] = {};
            for (int k = 0; k < taps; k += 8) {
                for (int j = 0; j < 8; ++j) {
                    const float c = r0[k + j] + f * (r1[k + j] - r0[k + j]);
                    l[j] = l[j] + c * s[k + j];
                }
            }
            float v[4];
            for (int j = 0; j < 4; ++j)
                v[j] = l[j] + l[j + 4];
            outL[n] = (v[0] + v[2]) + (v[1] + v[3]);
        } else {
            float a[4] = {}, b[4] = {};
            for (int k = 0; k < taps; k += 4) {
                float c[4];
                for (int j = 0; j < 4; ++j)
                    c[j] = r0[k + j] + f * (r1[k + j] - r0[k + j]);
                const float* x = s + 2 * k;
                a[0] = a[0] + c[0] * x[0];
                a[1] = a[1] + c[0] * x[1];
                a[2] = a[2] + c[1] * x[2];
                a[3] = a[3] + c[1] * x[3];
                b[0] = b[0] + c[2] * x[4];
                b[1] = b[1] + c[2] * x[5];
                b[2] = b[2] + c[3] * x[6];
                b[3] = b[3] + c[3] * x[7];
            }
            float v[4];
            for (int j = 0; j < 4; ++j)
                v[j] = a[j] + b[j];
            outL[n] = v[0] + v[2];
            outR[n] = v[1] + v[3];
        }
#endif
    }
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
