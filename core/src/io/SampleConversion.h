#pragma once
// Float-to-integer conversion of the audio writer (private to core): 16-bit with a given dither, 24-bit
// without, both rounded to the nearest integer with ties to even and clipped, independent of the thread's
// rounding mode.
//
// Two paths compute the same IEEE double operations on every sample (a product by a power of two, which
// is exact, a sum with the dither, a rounding to nearest-even, a clamp): the scalar reference and an AVX2
// path chosen at run time when the CPU has AVX2. Their output is bit-identical; tests/core/io compares
// them on random input.
//
// Threads: [any]; pure functions.

#include <cstdint>

namespace segue::io {

enum class ConversionPath : uint8_t { Scalar, Avx2 };

// [any] The path the dispatching functions use on this CPU.
ConversionPath activeConversionPath() noexcept;
// [any] "scalar" | "avx2".
const char* toString(ConversionPath path) noexcept;

// [any] out[i] = clamp(roundEven(in[i] * 32768 + ditherLsb[i]), -32768, 32767).
void convertToInt16(const float* in, const double* ditherLsb, int16_t* out, int64_t count) noexcept;
// [any] out[i] = clamp(roundEven(in[i] * 8388608), -8388608, 8388607) * 256 (libsndfile writes the top 24
// bits of an int).
void convertToInt24(const float* in, int32_t* out, int64_t count) noexcept;
// [any] The first index whose sample is NaN or infinite, or -1.
int64_t firstNonFinite(const float* in, int64_t count) noexcept;

// [any] The paths themselves (the tests call each one). The AVX2 ones require activeConversionPath() ==
// ConversionPath::Avx2.
void convertToInt16(ConversionPath path, const float* in, const double* ditherLsb, int16_t* out,
                    int64_t count) noexcept;
void convertToInt24(ConversionPath path, const float* in, int32_t* out, int64_t count) noexcept;

} // namespace segue::io
