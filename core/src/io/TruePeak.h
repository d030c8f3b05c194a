#pragma once
// TruePeakMeter: the true peak of a signal (ITU-R BS.1770-4 Annex 2), with the interpolator libebur128
// 1.2.6 uses (so LoudnessMeter reports the figures it reported when libebur128 measured them), computed in
// SIMD vectors: about 20x faster than libebur128's true-peak mode.
//
// Design: oversample by 4 below 96 kHz, by 2 below 192 kHz, not at all above (the sample peak); a 49-tap
// Hann-windowed sinc interpolator with its cutoff at the input Nyquist, split into `factor` polyphase
// branches. The peak is the largest |x| over the input samples and every interpolated one. Sums are in
// float, in a different order from libebur128's: tests/core/io/TruePeakTests.cpp states the difference
// (below 1e-4 dB).
//
// Threads: [any]; one meter is used by one thread at a time.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace segue::io {

class TruePeakMeter {
public:
    static constexpr int kTaps = 49;

    TruePeakMeter(int channels, int sampleRate);

    // Accumulates `frames` interleaved frames. Samples must be finite.
    void add(const float* interleaved, int64_t frames);
    // The largest true peak of one channel so far, linear (1.0 = full scale).
    double peak(int channel) const { return m_peaks[std::size_t(channel)]; }
    int factor() const { return m_factor; }

private:
    static constexpr int64_t kChunkFrames = 1024;

    int m_channels = 0;
    int m_factor = 1;
    int m_length = 1; // taps per branch: ceil(kTaps / factor)
    // Branch f, tap k (k = 0 the newest sample) at m_coefficients[f * m_length + k]; zero where the
    // prototype has no tap.
    std::vector<float> m_coefficients;
    std::vector<int> m_activeBranches; // branches with more than one non-zero tap (the others copy a sample)
    // Per channel: the last m_length - 1 samples, then the chunk being measured.
    std::vector<std::vector<float>> m_history;
    std::vector<float> m_peaks;
};

} // namespace segue::io
