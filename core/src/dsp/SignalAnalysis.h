#pragma once
// SignalAnalysis: accuracy measurements of the resampling kernels, shared by the [dsp] tests and by
// `segue bench mixer` (private to core; the bench includes it by path).
//
// Everything is measured against a double-precision ideal: a sine at the exact resampled frequency whose
// amplitude and phase are fitted by least squares; SINAD is the fitted sine's power over the residual's.
//
// Threads: [control] (allocates); none of this runs on the audio thread.

#include "segue/core/Interpolation.h"

#include <cstdint>
#include <vector>

namespace segue::dsp {

struct SineFit {
    double amplitude = 0.0;     // peak, linear
    double phaseRadians = 0.0;  // x[n] ~ amplitude * cos(2 pi f n + phase)
    double signalPower = 0.0;   // amplitude^2 / 2
    double residualPower = 0.0; // mean square of x - fit
    double sinadDb = 0.0;       // 10 log10(signalPower / residualPower), 300 when the residual is 0
};

// [any] Least-squares fit of a sine of `cyclesPerFrame` to x[0], x[stride], ... (`frames` values).
SineFit fitSine(const float* x, int64_t frames, double cyclesPerFrame, int stride = 1) noexcept;

// [any] Frequency (cycles per frame) of the dominant sine near `approxCyclesPerFrame`: fits the phase in
// segments of `segmentFrames` and regresses it on time (two refinement passes). Precise to about 1e-9
// relative on a clean 1 s tone.
double estimateFrequency(const float* x, int64_t frames, double approxCyclesPerFrame,
                         int64_t segmentFrames = 4096, int stride = 1) noexcept;

// A test tone played through resample(): a sine at toneHz, sampled at sourceRate, played at `pitch` into
// outputRate (step = pitch * sourceRate / outputRate), rendered in blocks of blockFrames.
struct ToneSetup {
    InterpolationTier tier = InterpolationTier::Cubic;
    double sourceRate = 44100.0;
    double outputRate = 48000.0;
    double toneHz = 1000.0;
    double pitch = 1.0;
    double amplitude = 0.5;
    int channels = 1; // stereo sources carry the same tone in both channels
    int64_t outputFrames = 48000;
    int blockFrames = 512;
    uint32_t startFrac = 0x2468ACE1u; // fractional start position (not 0: no pass-through)
};

// [control] The rendered output (planar: left, then right for stereo) and the exact cycles per output frame.
struct ToneRender {
    std::vector<float> left, right;
    uint64_t step = 0;
    double outputCyclesPerFrame = 0.0; // toneHz / sourceRate * ratioFromStep(step), not folded
};
ToneRender renderTone(const ToneSetup& setup);

// [control] Quality of the rendered tone (left channel) against the ideal resampled sine.
struct ToneQuality {
    double sinadDb = 0.0;       // amplitude and phase fitted by least squares (gain error not counted)
    double strictSinadDb = 0.0; // against the exact ideal: source amplitude and phase at each exact position
                                // (counts passband droop too; the definition of REFERENCE.md's table)
    double gainDb = 0.0;        // fitted amplitude over the source amplitude
};
ToneQuality measureToneQuality(const ToneSetup& setup);
// [control] ToneQuality::sinadDb.
double measureSinadDb(const ToneSetup& setup);

// [control] Alias rejection: how far (dB) the alias of a tone above the output Nyquist lies below the
// tone's own level (the source amplitude). imageDb fits the sine at the folded frequency; totalDb counts the
// whole output power.
struct AliasRejection {
    double foldedCyclesPerFrame = 0.0;
    double imageDb = 0.0;
    double totalDb = 0.0;
};
AliasRejection measureAliasRejection(const ToneSetup& setup);

// [control] Pitch error (cents) of the rendered tone: measured frequency against toneHz * pitch / outputRate.
double measurePitchErrorCents(const ToneSetup& setup);

} // namespace segue::dsp
