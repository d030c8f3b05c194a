// stretchOffline and the option flags through Rubber Band 3.1.2 (built with SEGUE_WITH_RUBBERBAND=ON).
#include "RubberBandOffline.h"

#include <rubberband/RubberBandStretcher.h>

#include <algorithm>
#include <cmath>

namespace segue::music::detail {

using RubberBand::RubberBandStretcher;

int rubberBandOptions(StretchQuality quality, int channels, bool realTime) noexcept {
    int options = RubberBandStretcher::OptionThreadingNever;
    options |= realTime ? RubberBandStretcher::OptionProcessRealTime |
                              RubberBandStretcher::OptionPitchHighConsistency
                        : RubberBandStretcher::OptionProcessOffline;
    if (channels == 2) options |= RubberBandStretcher::OptionChannelsTogether;
    switch (quality) {
    case StretchQuality::Fast:
        options |= RubberBandStretcher::OptionEngineFaster;
        break;
    case StretchQuality::Finer:
        options |= RubberBandStretcher::OptionEngineFiner;
        break;
    case StretchQuality::Short:
        options |= RubberBandStretcher::OptionEngineFiner | RubberBandStretcher::OptionWindowShort;
        break;
    }
    return options;
}

std::vector<float> stretchOffline(const float* interleaved, int64_t frames, int channels, int sampleRate,
                                  const OfflineStretchSettings& settings) {
    countStretch();
    RubberBandStretcher stretcher(size_t(sampleRate), size_t(channels),
                                  rubberBandOptions(settings.quality, channels, false), settings.timeRatio,
                                  settings.pitchScale);
    const int maxProcess = std::max(1, settings.maxProcessFrames);
    const int block = settings.blockPolicy == BlockPolicy::Clamp
                          ? std::clamp(settings.blockFrames, 1, maxProcess)
                          : std::max(1, settings.blockFrames);
    stretcher.setExpectedInputDuration(size_t(frames));
    stretcher.setMaxProcessSize(size_t(maxProcess));

    std::vector<std::vector<float>> planar(static_cast<size_t>(channels),
                                           std::vector<float>(static_cast<size_t>(block)));
    std::vector<float*> inPointers(static_cast<size_t>(channels));
    for (int c = 0; c < channels; ++c)
        inPointers[size_t(c)] = planar[size_t(c)].data();
    auto load = [&](int64_t start, int64_t count) {
        for (int64_t i = 0; i < count; ++i)
            for (int c = 0; c < channels; ++c)
                planar[size_t(c)][size_t(i)] = interleaved[size_t((start + i) * channels + c)];
    };

    for (int64_t start = 0; start < frames; start += block) {
        const int64_t count = std::min<int64_t>(block, frames - start);
        load(start, count);
        stretcher.study(inPointers.data(), size_t(count), start + count >= frames);
    }

    std::vector<float> out;
    out.reserve(size_t(std::llround(double(frames) * settings.timeRatio) + 16) * size_t(channels));
    std::vector<std::vector<float>> retrieved(static_cast<size_t>(channels), std::vector<float>(4096));
    std::vector<float*> outPointers(static_cast<size_t>(channels));
    for (int c = 0; c < channels; ++c)
        outPointers[size_t(c)] = retrieved[size_t(c)].data();
    auto drain = [&] {
        for (int available = stretcher.available(); available > 0; available = stretcher.available()) {
            const size_t got =
                stretcher.retrieve(outPointers.data(), std::min<size_t>(size_t(available), 4096));
            for (size_t i = 0; i < got; ++i)
                for (int c = 0; c < channels; ++c)
                    out.push_back(retrieved[size_t(c)][i]);
            if (got == 0) break;
        }
    };
    for (int64_t start = 0; start < frames; start += block) {
        const int64_t count = std::min<int64_t>(block, frames - start);
        load(start, count);
        const bool last = start + count >= frames;
        stretcher.process(inPointers.data(), size_t(count),
                          last && settings.finalBlock == FinalBlock::WithLastBlock);
        drain();
    }
    if (settings.finalBlock == FinalBlock::EmptyCall) {
        // Zero frames through valid channel pointers: R2 dereferences the array even for 0 frames.
        stretcher.process(inPointers.data(), 0, true);
        drain();
    }
    return out;
}

} // namespace segue::music::detail
