#pragma once
// Seeded triangular (TPDF) dither for 16-bit output.
//
// One value is the difference of two independent uniform variables on [0, 1): a triangular distribution on
// (-1, 1) LSB, peak 1 LSB, variance 1/6 LSB^2. Added before rounding, it makes the total error
// (dither + rounding) independent of the signal in mean and variance: variance 1/6 + 1/12 = 1/4 LSB^2,
// i.e. an error RMS of 0.5 LSB, and a peak error below 1.5 LSB.
//
// The generator is xorshift64* (Marsaglia's xorshift with a multiplicative output step), seeded through
// a SplitMix64 step so that neighbouring seeds give unrelated streams and seed 0 is valid. The same seed
// gives the same sequence on every platform: renders stay bit-identical.
//
// Threads: owned by one writer, used by the thread that writes ([control]).

#include <cstdint>

namespace segue::io {

class TpdfDither {
public:
    explicit TpdfDither(uint64_t seed) noexcept : m_state(splitMix64(seed)) {
        if (m_state == 0) m_state = 0x9E3779B97F4A7C15ull; // xorshift must not start at zero
    }

    // Next dither value, in LSB, on (-1, 1).
    double nextLsb() noexcept {
        const double first = nextUniform();
        return first - nextUniform();
    }

    // The next `count` values, in order: out[i] is what the i-th nextLsb() call would return. The
    // generator is one serial chain (each state depends on the last); the writer converts the values in
    // vectors afterwards (io/SampleConversion.h).
    void fill(double* out, int64_t count) noexcept {
        uint64_t state = m_state;
        for (int64_t i = 0; i < count; ++i) {
            const double first = uniform(step(state));
            out[i] = first - uniform(step(state));
        }
        m_state = state;
    }

private:
    static uint64_t splitMix64(uint64_t value) noexcept {
        value += 0x9E3779B97F4A7C15ull;
        value = (value ^ (value >> 30)) * 0xBF58476D1CE4E5B9ull;
        value = (value ^ (value >> 27)) * 0x94D049BB133111EBull;
        return value ^ (value >> 31);
    }

    static uint64_t step(uint64_t& state) noexcept {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        return state * 0x2545F4914F6CDD1Dull;
    }

    // Uniform on [0, 1) with 53 random bits.
    static double uniform(uint64_t bits) noexcept { return double(bits >> 11) * 0x1.0p-53; }
    double nextUniform() noexcept { return uniform(step(m_state)); }

    uint64_t m_state;
};

} // namespace segue::io
