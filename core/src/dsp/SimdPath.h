#pragma once
// Which instruction set the sinc kernel uses (private to core). Every path computes the same operations in
// the same order, so renders are bit-identical whichever runs; tests force each one to prove it.
//
// Threads: the limit is read by resample() [audio] with a relaxed atomic load; set it only in tests, on
// [control], while nothing renders.

#include <cstdint>

namespace segue::dsp {

enum class SimdPath : uint8_t { Scalar, Sse2, Avx };

// [control] Caps the path (default: Avx, that is the widest the CPU and build support).
void setSimdPathLimit(SimdPath limit) noexcept;
// [any] The path resample() uses now: min(limit, widest supported).
SimdPath activeSimdPath() noexcept;
// [any] "scalar" | "sse2" | "avx".
const char* toString(SimdPath path) noexcept;

} // namespace segue::dsp
