// The seamless loop render and the render along a tempo map, over stretchOffline (Rubber Band 3.1.2 in
// RubberBandStretch.cpp, or the varispeed resampler of VarispeedStretch.cpp without Rubber Band).
#include "RubberBandOffline.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace segue::music {

namespace {
std::atomic<int64_t> g_stretchCount{0};
constexpr double kPi = 3.14159265358979323846;
} // namespace

int64_t loopStretchCount() noexcept {
    return g_stretchCount.load(std::memory_order_relaxed);
}

namespace detail {

void countStretch() noexcept {
    g_stretchCount.fetch_add(1, std::memory_order_relaxed);
}

std::vector<float> renderSeamlessLoop(const float* interleaved, int64_t loopFrames, int channels,
                                      int sampleRate, int64_t outputFrames, double pitchScale,
                                      StretchQuality quality, SeamMode seam) {
    const double ratio = double(outputFrames) / double(loopFrames);
    OfflineStretchSettings settings{.timeRatio = ratio, .pitchScale = pitchScale, .quality = quality};
    std::vector<float> result(size_t(outputFrames) * size_t(channels), 0.0f);
    if (seam == SeamMode::Naive) {
        const std::vector<float> y = stretchOffline(interleaved, loopFrames, channels, sampleRate, settings);
        std::copy_n(y.begin(), std::min(y.size(), result.size()), result.begin());
        return result;
    }

    // [tail | loop | head], all wrapped loop audio (never the file's audio outside the loop).
    const int64_t context = kSeamContextFrames;
    const int64_t total = context + loopFrames + context;
    std::vector<float> input(size_t(total) * size_t(channels));
    for (int64_t i = 0; i < total; ++i) {
        int64_t source = (i - context) % loopFrames;
        if (source < 0) source += loopFrames;
        for (int c = 0; c < channels; ++c)
            input[size_t(i * channels + c)] = interleaved[size_t(source * channels + c)];
    }
    const std::vector<float> y = stretchOffline(input.data(), total, channels, sampleRate, settings);
    const int64_t produced = int64_t(y.size()) / channels;
    const int64_t start = std::llround(double(context) * ratio);
    const int64_t fade = std::min<int64_t>(kSeamCrossfadeFrames, outputFrames / 4);
    auto at = [&](int64_t frame, int c) -> float {
        return frame >= 0 && frame < produced ? y[size_t(frame * channels + c)] : 0.0f;
    };
    for (int64_t i = 0; i < outputFrames; ++i) {
        for (int c = 0; c < channels; ++c) {
            double v = at(start + i, c);
            if (i < fade) {
                // Raised cosine from the continuation past the loop end into the body's own head.
                const double g = 0.5 - 0.5 * std::cos(kPi * (double(i) + 0.5) / double(fade));
                v = g * v + (1.0 - g) * at(start + outputFrames + i, c);
            }
            result[size_t(i * channels + c)] = float(v);
        }
    }
    return result;
}

// Two segments whose ratios differ by at most this (relative) are one stretch: the rounding of the
// frames of beats, not a tempo change (a 10,000-frame segment then strays at most 1 frame).
constexpr double kSameRatio = 1e-4;

std::vector<float> renderLoopAlongTempo(const float* interleaved, int64_t loopFrames, double loopBeats,
                                        int channels, int sampleRate, double beats,
                                        const std::function<int64_t(double)>& outputFrameOfBeat,
                                        int segmentsPerBeat, double pitchScale, StretchQuality quality) {
    const double framesPerBeat = double(loopFrames) / loopBeats;
    const int64_t outputFrames = outputFrameOfBeat(beats);
    std::vector<float> result(size_t(outputFrames) * size_t(channels), 0.0f);
    const int64_t context = kSeamContextFrames / 2;
    const auto sourceAt = [&](int64_t frame, int c) {
        int64_t f = frame % loopFrames;
        if (f < 0) f += loopFrames;
        return interleaved[size_t(f * channels + c)];
    };
    // Segment boundaries in beats; neighbours at the same ratio (a held tempo) are one stretch.
    const int64_t segments = int64_t(std::ceil(beats * segmentsPerBeat - 1e-9));
    const auto boundary = [&](int64_t k) { return std::min(beats, double(k) / segmentsPerBeat); };
    const auto ratioOf = [&](double t0, double t1) {
        return double(outputFrameOfBeat(t1) - outputFrameOfBeat(t0)) / ((t1 - t0) * framesPerBeat);
    };
    std::vector<double> cuts{0.0};
    for (int64_t k = 1; k <= segments; ++k) {
        const double t = boundary(k);
        if (cuts.size() >= 2) {
            const double held = ratioOf(cuts[cuts.size() - 2], cuts.back());
            if (std::fabs(ratioOf(cuts.back(), t) - held) <= kSameRatio * held) {
                cuts.back() = t; // extends the held segment
                continue;
            }
        }
        cuts.push_back(t);
    }
    for (size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double t0 = cuts[k], t1 = cuts[k + 1];
        const int64_t out0 = outputFrameOfBeat(t0), out1 = outputFrameOfBeat(t1);
        const int64_t length = out1 - out0;
        if (length <= 0) continue;
        const double in0 = t0 * framesPerBeat, in1 = t1 * framesPerBeat;
        const double ratio = double(length) / (in1 - in0);
        // [context | segment | context] of wrapped loop audio; the segment's first source frame is in0.
        const int64_t first = int64_t(std::floor(in0)) - context;
        const int64_t total = int64_t(std::ceil(in1)) + context - first;
        std::vector<float> input(size_t(total) * size_t(channels));
        for (int64_t i = 0; i < total; ++i)
            for (int c = 0; c < channels; ++c)
                input[size_t(i * channels + c)] = sourceAt(first + i, c);
        const OfflineStretchSettings settings{
            .timeRatio = ratio, .pitchScale = pitchScale, .quality = quality};
        const std::vector<float> y = stretchOffline(input.data(), total, channels, sampleRate, settings);
        const int64_t produced = int64_t(y.size()) / channels;
        const int64_t start = std::llround((in0 - double(first)) * ratio);
        // Raised-cosine crossfade from the previous segment's continuation (already in `result`) into
        // this segment's head; this one writes its own continuation past out1 for the next.
        const int64_t fade = k == 0 ? 0 : std::min<int64_t>(kSeamCrossfadeFrames / 2, length / 4);
        const int64_t fadeOut = std::min<int64_t>(kSeamCrossfadeFrames / 2, length / 4);
        for (int64_t i = 0; i < length + fadeOut && out0 + i < outputFrames; ++i) {
            for (int c = 0; c < channels; ++c) {
                const float v = start + i < produced ? y[size_t((start + i) * channels + c)] : 0.0f;
                float& slot = result[size_t((out0 + i) * channels + c)];
                if (i < fade) {
                    const double g = 0.5 - 0.5 * std::cos(kPi * (double(i) + 0.5) / double(fade));
                    slot = float(g * v + (1.0 - g) * slot);
                } else {
                    slot = v;
                }
            }
        }
    }
    return result;
}

} // namespace detail
} // namespace segue::music
