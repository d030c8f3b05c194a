#pragma once
// Resampling kernels for voices: the inner loop of the mixer.
//
// A voice's read position is 32.32 fixed point (SourcePosition) and its step is a 32.32 fixed-point
// number of source frames per output frame. One step unit is 2^-32 of a frame, so the played pitch is
// exact to about 4e-7 cent over any length of play: nothing is rounded per block.
//
// Tiers:
//   Linear  2-point.
//   Cubic   4-point, 3rd-order Lagrange.
//   Sinc    band-limited windowed sinc (Kaiser) from a polyphase table; when the step is above 1 (pitching
//           up, or downsampling) the cutoff follows the step, so pitching up does not alias.
// Every tier passes samples through bit-exact when step == 1.0 and the fraction is 0.
//
// Threads: resample() is [audio] and noexcept: it neither allocates nor locks. The sinc table is built
// once, at first use of sincTable() from [control] (Engine construction calls it).

#include <cstdint>

namespace segue {

enum class InterpolationTier : uint8_t { Linear, Cubic, Sinc };

// [any] "linear" | "cubic" | "sinc".
const char* toString(InterpolationTier tier) noexcept;
bool parseInterpolationTier(const char* text, InterpolationTier& out) noexcept;

constexpr int kFixedShift = 32;
constexpr uint64_t kFixedOne = uint64_t{1} << kFixedShift;

// 32.32 fixed-point position in source frames.
struct SourcePosition {
    int64_t frame = 0;  // integer part
    uint32_t frac = 0;  // fractional part, units of 2^-32 frame
};

// [any] step in 32.32 from a ratio of source frames per output frame (pitch ratio * sourceRate / outputRate).
uint64_t stepFromRatio(double ratio) noexcept;
double ratioFromStep(uint64_t step) noexcept;

// Largest step any tier accepts (16 source frames per output frame); callers clamp to it.
constexpr uint64_t kMaxStep = uint64_t{16} << kFixedShift;

// [any] Frames of context each tier reads around the position: for output frame n the kernel reads source
// frames [floor(pos_n) - before, floor(pos_n) + after]. For Sinc this grows with the step above 1.
struct KernelExtent {
    int before;
    int after;
};
KernelExtent kernelExtent(InterpolationTier tier, uint64_t step) noexcept;
// Upper bound of kernelExtent over every step up to kMaxStep.
constexpr int kMaxKernelExtent = 160;

// [audio] Resamples `frames` output frames.
//   src       interleaved source, `channels` (1 or 2) per frame; frame index i is at src[i * channels].
//             Every frame the kernel reads (see kernelExtent) must be readable: callers pass a window
//             with guard frames (zeros, loop wrap or stream data) around the played range.
//   pos       position relative to src; advanced by frames * step on return.
//   outLeft   receives channel 0; outRight receives channel 1 for stereo sources (ignored for mono).
void resample(InterpolationTier tier, const float* src, int channels, SourcePosition& pos, uint64_t step,
              float* outLeft, float* outRight, int frames) noexcept;

// [any] The Sinc tier's polyphase tables (defined in core/src/dsp/SincTable.h). The first call builds them
// (thread-safe, allocates about 1 MB); call it on [control] before rendering, as Engine construction does,
// so that the audio thread never builds them.
struct SincTable;
const SincTable& sincTable() noexcept;

} // namespace segue
