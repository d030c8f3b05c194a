// Golden-audio comparison: where two renders differ, and by how much.
//
// Over the common length (the shorter of the two, and the channels both have): the largest absolute
// difference and its frame, the first differing frame and channel, the SNR of A against the difference
// (10 log10(sum a^2 / sum (a - b)^2)), and the RMS of the difference in dBFS. Lengths and formats are
// reported so that the caller can fail a mismatch; they do not stop the measurement.
//
// Threads: [control].

#include "segue/core/AudioFile.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segue {

CompareResult compareAudio(const DecodedAudio& a, const DecodedAudio& b) {
    CompareResult result;
    result.framesA = a.info.frames;
    result.framesB = b.info.frames;
    result.channelsA = a.info.channels;
    result.channelsB = b.info.channels;
    result.sampleRateA = a.info.sampleRate;
    result.sampleRateB = b.info.sampleRate;

    // Trust the sample buffers over the info when they disagree: never read past a buffer.
    const int channelsA = std::max(a.info.channels, 1);
    const int channelsB = std::max(b.info.channels, 1);
    const int64_t framesA = std::min<int64_t>(a.info.frames, int64_t(a.samples.size()) / channelsA);
    const int64_t framesB = std::min<int64_t>(b.info.frames, int64_t(b.samples.size()) / channelsB);
    const int64_t commonFrames = std::max<int64_t>(std::min(framesA, framesB), 0);
    const int commonChannels = std::max(std::min(a.info.channels, b.info.channels), 0);

    double sumSignal = 0.0;
    double sumDiff = 0.0;
    for (int64_t frame = 0; frame < commonFrames; ++frame) {
        const float* rowA = a.samples.data() + frame * channelsA;
        const float* rowB = b.samples.data() + frame * channelsB;
        for (int channel = 0; channel < commonChannels; ++channel) {
            const double sampleA = rowA[channel];
            const double sampleB = rowB[channel];
            const double diff = sampleA - sampleB;
            const double absDiff = std::fabs(diff);
            if (rowA[channel] != rowB[channel] && result.firstDiffFrame < 0) {
                result.firstDiffFrame = frame;
                result.firstDiffChannel = channel;
            }
            if (absDiff > result.maxAbsDiff || (std::isnan(absDiff) && !std::isnan(result.maxAbsDiff))) {
                result.maxAbsDiff = absDiff;
                result.maxAbsFrame = frame;
            }
            sumSignal += sampleA * sampleA;
            sumDiff += diff * diff;
        }
    }

    const double sampleCount = double(commonFrames) * double(commonChannels);
    if (sumDiff == 0.0) {
        result.snrDb = std::numeric_limits<double>::infinity();
        result.diffRmsDbfs = -300.0;
    } else {
        result.snrDb = sumSignal > 0.0 ? 10.0 * std::log10(sumSignal / sumDiff)
                                       : -std::numeric_limits<double>::infinity();
        result.diffRmsDbfs = 20.0 * std::log10(std::sqrt(sumDiff / sampleCount));
    }
    return result;
}

} // namespace segue
