#pragma once
// What `segue compare --diff-wav/--diff-png` writes when two renders differ, so a sound designer can
// listen and look instead of reading numbers.
//
//   difference  B - A, sample by sample, over the longer of the two (a missing frame or channel counts as
//               silence), at A's rate and channel count, as 32-bit float WAV.
//   picture     a PNG of three bands, top to bottom: A (the golden), B (the output), B - A. Each band is a
//               waveform (per pixel column the min..max of the samples it covers, all channels) over a
//               spectrogram (256-point Hann-windowed FFT of the mono mix per column, 0..Nyquist bottom to
//               top, -120..0 dBFS dark to bright). A and B share one amplitude scale; the difference's
//               waveform is scaled to its own peak (its level is in the compare report).
//
// Threads: [control].

#include "segue/core/AudioFile.h"
#include "segue/core/Error.h"

#include <string>

namespace segue::cli {

constexpr int kDiffPictureWidth = 800;
constexpr int kDiffWaveHeight = 96;
constexpr int kDiffSpectrumHeight = 128; // FFT bins 0..127 of 256
constexpr int kDiffBandGap = 4;
constexpr int kDiffPictureHeight = 3 * (kDiffWaveHeight + kDiffSpectrumHeight) + 2 * kDiffBandGap;

// The frames of the difference: the longer of the two files.
int64_t differenceFrames(const DecodedAudio& a, const DecodedAudio& b);

Result<void> writeDifferenceWav(const std::string& path, const DecodedAudio& a, const DecodedAudio& b);
Result<void> writeDifferencePicture(const std::string& path, const DecodedAudio& a, const DecodedAudio& b);

} // namespace segue::cli
