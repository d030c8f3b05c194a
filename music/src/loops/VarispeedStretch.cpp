// varispeedOffline: the loop stretcher of builds without Rubber Band (see RubberBandOffline.h), and
// stretchOffline itself in those builds.
#include "RubberBandOffline.h"

#include "segue/core/Interpolation.h"

#include <algorithm>
#include <cmath>

namespace segue::music::detail {

std::vector<float> varispeedOffline(const float* interleaved, int64_t frames, int channels,
                                    const OfflineStretchSettings& settings) {
    countStretch();
    const int64_t outputFrames = std::llround(double(frames) * settings.timeRatio);
    std::vector<float> out(size_t(std::max<int64_t>(outputFrames, 0)) * size_t(channels), 0.0f);
    if (frames <= 0 || outputFrames <= 0) return out;
    // Source frames per output frame; the sinc kernel's cutoff follows it above 1 (no aliasing).
    const uint64_t step = std::min(stepFromRatio(double(frames) / double(outputFrames)), kMaxStep);
    const KernelExtent extent = kernelExtent(InterpolationTier::Sinc, step);
    const int64_t guardBefore = extent.before + 1, guardAfter = extent.after + 2;
    // One channel at a time, with silent guard frames around the audio.
    std::vector<float> mono(size_t(guardBefore + frames + guardAfter), 0.0f);
    std::vector<float> channelOut(static_cast<size_t>(outputFrames));
    for (int c = 0; c < channels; ++c) {
        for (int64_t i = 0; i < frames; ++i)
            mono[size_t(guardBefore + i)] = interleaved[size_t(i * channels + c)];
        SourcePosition position{.frame = guardBefore, .frac = 0};
        // In chunks: resample() takes an int count.
        for (int64_t done = 0; done < outputFrames;) {
            const int count = int(std::min<int64_t>(outputFrames - done, 1 << 20));
            resample(InterpolationTier::Sinc, mono.data(), 1, position, step, channelOut.data() + done,
                     nullptr, count);
            done += count;
        }
        for (int64_t i = 0; i < outputFrames; ++i)
            out[size_t(i * channels + c)] = channelOut[size_t(i)];
    }
    return out;
}

#if !SEGUE_HAVE_RUBBERBAND
std::vector<float> stretchOffline(const float* interleaved, int64_t frames, int channels, int /*sampleRate*/,
                                  const OfflineStretchSettings& settings) {
    return varispeedOffline(interleaved, frames, channels, settings);
}
#endif

} // namespace segue::music::detail
