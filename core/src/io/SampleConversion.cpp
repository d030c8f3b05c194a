// Float-to-integer conversion of the audio writer: the scalar reference and its AVX2 twin (see
// io/SampleConversion.h). Built without -ffast-math and with -ffp-contract=off; the AVX2 code enables no
// FMA, and the only product (by 2^15 or 2^23) is exact anyway.

#include "io/SampleConversion.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SEGUE_HAVE_AVX2_CONVERSION 1
#endif

namespace segue::io {

namespace {

// Rounds to the nearest integer, ties to even (no DC bias), without depending on the thread's rounding
// mode. value - floor(value) is exact for the magnitudes used here (|value| < 2^31).
double roundToLsb(double value) noexcept {
    const double below = std::floor(value);
    const double fraction = value - below;
    if (fraction > 0.5) return below + 1.0;
    if (fraction < 0.5) return below;
    return std::fmod(below, 2.0) == 0.0 ? below : below + 1.0;
}

void toInt16Scalar(const float* in, const double* ditherLsb, int16_t* out, int64_t count) noexcept {
    for (int64_t i = 0; i < count; ++i) {
        const double lsb = roundToLsb(double(in[i]) * 32768.0 + ditherLsb[i]);
        out[i] = int16_t(std::clamp(lsb, -32768.0, 32767.0));
    }
}

void toInt24Scalar(const float* in, int32_t* out, int64_t count) noexcept {
    for (int64_t i = 0; i < count; ++i) {
        const double lsb = roundToLsb(double(in[i]) * 8388608.0);
        out[i] = int32_t(std::clamp(lsb, -8388608.0, 8388607.0)) * 256;
    }
}

#ifdef SEGUE_HAVE_AVX2_CONVERSION

// _MM_FROUND_TO_NEAREST_INT in the instruction itself: ties to even whatever MXCSR says.
constexpr int kRoundEven = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;

__attribute__((target("avx2"))) void toInt16Avx2(const float* in, const double* ditherLsb, int16_t* out,
                                                 int64_t count) noexcept {
    const __m256d scale = _mm256_set1_pd(32768.0);
    const __m256d low = _mm256_set1_pd(-32768.0);
    const __m256d high = _mm256_set1_pd(32767.0);
    int64_t i = 0;
    for (; i + 8 <= count; i += 8) {
        const __m256d a = _mm256_add_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(in + i)), scale),
                                        _mm256_loadu_pd(ditherLsb + i));
        const __m256d b = _mm256_add_pd(_mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(in + i + 4)), scale),
                                        _mm256_loadu_pd(ditherLsb + i + 4));
        const __m256d ra = _mm256_min_pd(_mm256_max_pd(_mm256_round_pd(a, kRoundEven), low), high);
        const __m256d rb = _mm256_min_pd(_mm256_max_pd(_mm256_round_pd(b, kRoundEven), low), high);
        // Integral and in range: the conversion is exact, the pack never saturates.
        const __m128i packed = _mm_packs_epi32(_mm256_cvtpd_epi32(ra), _mm256_cvtpd_epi32(rb));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), packed);
    }
    toInt16Scalar(in + i, ditherLsb + i, out + i, count - i);
}

__attribute__((target("avx2"))) void toInt24Avx2(const float* in, int32_t* out, int64_t count) noexcept {
    const __m256d scale = _mm256_set1_pd(8388608.0);
    const __m256d low = _mm256_set1_pd(-8388608.0);
    const __m256d high = _mm256_set1_pd(8388607.0);
    int64_t i = 0;
    for (; i + 8 <= count; i += 8) {
        const __m256d a = _mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(in + i)), scale);
        const __m256d b = _mm256_mul_pd(_mm256_cvtps_pd(_mm_loadu_ps(in + i + 4)), scale);
        const __m256d ra = _mm256_min_pd(_mm256_max_pd(_mm256_round_pd(a, kRoundEven), low), high);
        const __m256d rb = _mm256_min_pd(_mm256_max_pd(_mm256_round_pd(b, kRoundEven), low), high);
        const __m256i ints = _mm256_set_m128i(_mm256_cvtpd_epi32(rb), _mm256_cvtpd_epi32(ra));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), _mm256_slli_epi32(ints, 8));
    }
    toInt24Scalar(in + i, out + i, count - i);
}

#endif // SEGUE_HAVE_AVX2_CONVERSION

ConversionPath detectPath() noexcept {
#ifdef SEGUE_HAVE_AVX2_CONVERSION
    if (__builtin_cpu_supports("avx2")) return ConversionPath::Avx2;
#endif
    return ConversionPath::Scalar;
}

} // namespace

ConversionPath activeConversionPath() noexcept {
    static const ConversionPath path = detectPath();
    return path;
}

const char* toString(ConversionPath path) noexcept {
    return path == ConversionPath::Avx2 ? "avx2" : "scalar";
}

void convertToInt16(ConversionPath path, const float* in, const double* ditherLsb, int16_t* out,
                    int64_t count) noexcept {
#ifdef SEGUE_HAVE_AVX2_CONVERSION
    if (path == ConversionPath::Avx2) return toInt16Avx2(in, ditherLsb, out, count);
#endif
    (void)path;
    toInt16Scalar(in, ditherLsb, out, count);
}

void convertToInt24(ConversionPath path, const float* in, int32_t* out, int64_t count) noexcept {
#ifdef SEGUE_HAVE_AVX2_CONVERSION
    if (path == ConversionPath::Avx2) return toInt24Avx2(in, out, count);
#endif
    (void)path;
    toInt24Scalar(in, out, count);
}

void convertToInt16(const float* in, const double* ditherLsb, int16_t* out, int64_t count) noexcept {
    convertToInt16(activeConversionPath(), in, ditherLsb, out, count);
}

void convertToInt24(const float* in, int32_t* out, int64_t count) noexcept {
    convertToInt24(activeConversionPath(), in, out, count);
}

int64_t firstNonFinite(const float* in, int64_t count) noexcept {
    // An exponent of all ones is NaN or infinity. Branch-free over chunks so the compiler vectorises the
    // test; the index is searched only in a chunk that has one.
    constexpr int64_t kChunk = 256;
    for (int64_t start = 0; start < count; start += kChunk) {
        const int64_t end = std::min(count, start + kChunk);
        uint32_t any = 0;
        for (int64_t i = start; i < end; ++i) {
            uint32_t bits;
            std::memcpy(&bits, in + i, sizeof bits);
            any |= uint32_t((bits & 0x7f800000u) == 0x7f800000u);
        }
        if (any == 0) continue;
        for (int64_t i = start; i < end; ++i)
            if (!std::isfinite(in[i])) return i;
    }
    return -1;
}

} // namespace segue::io
