#pragma once
// SincTable: the precomputed polyphase tables of the Sinc interpolation tier (private to core).
//
// Design: a Kaiser-windowed sinc prototype with 16 zero crossings each side (32 taps at step <= 1), cutoff
// at the source Nyquist, transition band 0.4 .. 0.6 of the source rate. When the step s is above 1 the
// kernel is stretched by s (cutoff 0.5 / s, 32 * s taps), so pitching up does not alias. Stretches are
// quantised to kScalesPerOctave per octave, always rounded up (the cutoff is never above the output
// Nyquist: at worst the passband edge drops from 0.4 to 0.4 / 2^(1/8) = 0.367 of the output rate).
// Stretch is capped at kMaxStretch (10): steps above 10 (up to kMaxStep = 16) use the stretch-10 kernel,
// whose cutoff is then above the output Nyquist, so they alias (a tone at source frequency f aliases when
// f > 0.6 / 10 of the source rate). This keeps kernelExtent <= kMaxKernelExtent = 160 frames.
//
// Each scale holds (phases + 1) rows of `taps` coefficients: row p is the kernel at fractional position
// p / phases; resample() interpolates linearly between rows p and p + 1. Each row sums to exactly 1 in
// double precision before rounding to float (flat at DC for every phase).
//
// Threads: built once (thread-safe static initialisation) at the first call of sincTable(), which the
// Engine makes on [control] at construction; immutable afterwards and read from [audio].

#include "segue/core/Interpolation.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace segue {

struct SincTable {
    static constexpr int kBaseHalfTaps = 16; // zero crossings each side of the prototype
    static constexpr uint32_t kBasePhases = 256;
    static constexpr int kScalesPerOctave = 8;
    static constexpr double kMaxStretch = 10.0;
    static constexpr double kKaiserBeta = 9.6;

    struct Scale {
        double stretch = 1.0; // kernel stretch factor, >= 1
        uint64_t maxStep = 0; // largest step (32.32) this scale serves
        int half = 0;         // reads source frames floor(pos) - (half - 1) .. floor(pos) + half
        int taps = 0;         // 2 * half, a multiple of 8
        uint32_t phases = 0;  // rows per source frame; the table holds phases + 1 rows
        const float* rows = nullptr;
    };

    std::vector<Scale> scales; // scales[0] is stretch 1 (every step <= 1)

    // [any] The scale that serves `step`: the smallest stretch >= step, the last one beyond the cap.
    const Scale& forStep(uint64_t step) const noexcept {
        // Few scales (about 30) and one lookup per resample() call: a linear scan is fine.
        for (const Scale& scale : scales) {
            if (step <= scale.maxStep) return scale;
        }
        return scales.back();
    }

    SincTable();

private:
    std::unique_ptr<float[]> m_storage;
};

} // namespace segue
