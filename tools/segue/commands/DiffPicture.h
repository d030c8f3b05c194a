#pragma once
// What `segue compare --diff-wav/--diff-png` writes when two renders differ, so a sound designer can
// listen and look instead of reading numbers.
//
//   difference  B - A, sample by sample, over the longer of the two (a missing frame or channel counts as
//               silence), at A's rate and channel count, as 32-bit float WAV.
//   picture     a labelled PNG (written through libpng), top to bottom:
//               - a header: the two file names (A, the golden, in blue; B in green), the worst difference
//                 and where it is, the tolerance;
//               - A and B: their waveforms overlaid (per pixel column the min..max of all channels);
//               - one band per channel: |B - A| per pixel column (its largest value) on an absolute dBFS
//                 scale, 0 dBFS at the top to -120 dBFS at the bottom, one pixel per dB, with grid lines
//                 every 20 dB, the tolerance (--max-abs) as an orange line, and the worst frame (the
//                 first frame of the largest |B - A| over every channel) as a yellow marker in every band;
//               - spectrograms of A, B and B - A (256-point Hann-windowed real FFT through kissfft of the
//                 mono mix per column, 0..Nyquist bottom to top, -120..0 dBFS dark to bright, the colour
//                 scale on the right);
//               - the time axis in seconds.
//               Colours and positions are in DiffPictureLayout, which the tests read the picture with.
//
// Threads: [control].

#include "segue/core/AudioFile.h"
#include "segue/core/Error.h"

#include <string>

namespace segue::cli {

struct Rgb;

// Geometry of the picture for `channels` channels (every band spans the plot's columns).
struct DiffPictureLayout {
    static constexpr int kWidth = 1000;
    static constexpr int kPlotLeft = 76;   // first column of every plot
    static constexpr int kPlotWidth = 852; // columns of every plot
    static constexpr int kHeaderHeight = 46;
    static constexpr int kLabelHeight = 18; // the title row above each band
    static constexpr int kWaveHeight = 80;
    static constexpr double kLevelFloorDb = -120.0; // the bottom row of a level band
    static constexpr int kLevelHeight = 121;        // one row per dB: 0 .. -120 dBFS
    static constexpr int kSpectrumHeight = 128;     // FFT bins 0..127 of 256
    static constexpr int kAxisHeight = 28;

    int channels = 1;
    int waveTop() const { return kHeaderHeight + kLabelHeight; }
    int levelTop(int channel) const {
        return waveTop() + kWaveHeight + kLabelHeight + channel * (kLevelHeight + kLabelHeight);
    }
    int spectrumTop(int band) const { // 0 A, 1 B, 2 B - A
        return levelTop(channels) + band * (kSpectrumHeight + kLabelHeight);
    }
    int height() const { return spectrumTop(3) - kLabelHeight + kAxisHeight; }
    // The row of `db` (clamped to 0 .. -120) in the level band of `channel`.
    int levelRow(int channel, double db) const;
    // The column of `frame` of `frames`.
    static int column(int64_t frame, int64_t frames);
};

struct DiffPictureColours {
    static const Rgb kBackground, kLevel, kTolerance, kMarker, kGrid;
};

// What the picture says besides the samples.
struct DiffPictureInfo {
    std::string nameA, nameB;
    double maxAbsTolerance = 0.0; // linear; 0: bit-identical required (no line); infinite: none given
};

// The frames of the difference: the longer of the two files.
int64_t differenceFrames(const DecodedAudio& a, const DecodedAudio& b);

Result<void> writeDifferenceWav(const std::string& path, const DecodedAudio& a, const DecodedAudio& b);
Result<void> writeDifferencePicture(const std::string& path, const DecodedAudio& a, const DecodedAudio& b,
                                    const DiffPictureInfo& info);

} // namespace segue::cli
