// renderOffline: the offline driver. Runs on the calling thread, which plays the role of the audio thread
// for render() calls and of the control thread between them. The loudness and true peak of the summary
// are measured on a second thread (drivers/BackgroundLoudness.h), fed in batches of 16,384 frames.
#include "segue/core/Drivers.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"

#include "drivers/BackgroundLoudness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sys/resource.h>
#include <vector>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace segue {

namespace {

using Clock = std::chrono::steady_clock;

double secondsBetween(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
}

// The largest |x| of a block, 4 samples per SSE2 step (the same value as a scalar std::max over the block
// for finite samples).
float blockPeak(const float* x, int64_t count) {
    int64_t i = 0;
    float peak = 0.0f;
#ifdef __SSE2__
    const __m128 absMask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    __m128 peak4 = _mm_setzero_ps();
    for (; i + 4 <= count; i += 4)
        peak4 = _mm_max_ps(peak4, _mm_and_ps(_mm_loadu_ps(x + i), absMask));
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, peak4);
    peak = std::max(std::max(lanes[0], lanes[1]), std::max(lanes[2], lanes[3]));
#endif
    for (; i < count; ++i)
        peak = std::max(peak, std::fabs(x[i]));
    return peak;
}

} // namespace

Result<RenderSummary> renderOffline(Engine& engine, SceneTimeline* timeline,
                                    const OfflineRenderOptions& options) {
    const EngineConfig& config = engine.config();
    const int engineChannels = config.outputChannels;
    std::optional<spatial::DownmixMatrix> downmix;
    if (options.downmixTo) {
        auto matrix = spatial::downmixMatrix(outputLayoutOf(config), *options.downmixTo, options.downmix);
        if (!matrix) return std::move(matrix).error();
        downmix = *matrix;
    }
    // What is measured and written: the engine's channels, or the downmix's.
    const int channels = downmix ? downmix->outputChannels : engineChannels;
    const std::optional<spatial::Layout> layout = downmix ? options.downmixTo : config.outputLayout;
    const int block = config.blockFrames;
    const int64_t fixedFrames =
        options.seconds > 0.0 ? int64_t(std::llround(options.seconds * config.sampleRate)) : -1;
    const int64_t maxFrames = int64_t(std::llround(options.maxSeconds * config.sampleRate));
    const int64_t silenceFrames =
        std::max<int64_t>(1, int64_t(std::llround(options.silenceSeconds * config.sampleRate)));
    constexpr float kSilence = 1e-6f; // -120 dBFS

    const auto started = Clock::now();
    std::unique_ptr<AudioFileWriter> writer;
    if (!options.outputPath.empty()) {
        AudioWriterConfig wc = options.writer;
        wc.sampleRate = config.sampleRate;
        wc.channels = channels;
        wc.layout = layout;
        auto created = AudioFileWriter::create(options.outputPath, wc);
        if (!created) return std::move(created).error();
        writer = std::move(*created);
    }

    std::optional<BackgroundLoudness> loudness;
    if (options.loudness == LoudnessMeasurement::Background)
        loudness.emplace(channels, config.sampleRate, downmix ? *options.downmixTo : outputLayoutOf(config));
    std::vector<float> rendered(size_t(block) * size_t(engineChannels));
    std::vector<float> folded(downmix ? size_t(block) * size_t(channels) : 0);
    std::vector<float>& buffer = downmix ? folded : rendered;
    RenderSummary summary;
    summary.sampleRate = config.sampleRate;
    summary.channels = channels;
    summary.loudnessMeasured = loudness.has_value();
    int64_t quietRun = 0;
    int64_t frame = engine.renderedFrames();
    const int64_t first = frame;
    double renderSeconds = 0.0, streamWaitSeconds = 0.0, writeSeconds = 0.0, handOffSeconds = 0.0;

    for (;;) {
        const int64_t done = frame - first;
        int64_t n = block;
        if (fixedFrames >= 0) {
            if (done >= fixedFrames) break;
            n = std::min<int64_t>(n, fixedFrames - done);
        } else {
            if (done >= maxFrames) break;
            const bool finished = (timeline == nullptr || timeline->finished()) && engine.idle();
            if (finished && quietRun >= silenceFrames) break;
        }
        if (timeline) timeline->dispatch(engine, frame + n);
        engine.update();
        const auto waitStarted = Clock::now();
        engine.waitForStreams(int(n));
        const auto renderStarted = Clock::now();
        {
            ScopedAudioThread audio;
            engine.render(rendered.data(), int(n));
        }
        if (downmix) spatial::applyDownmix(*downmix, rendered.data(), n, folded.data());
        const auto renderEnded = Clock::now();
        streamWaitSeconds += secondsBetween(waitStarted, renderStarted);
        renderSeconds += secondsBetween(renderStarted, renderEnded);
        // Trailing silence is measured so "until silence" can stop; the file keeps it.
        const float peak = blockPeak(buffer.data(), n * channels);
        summary.peak = std::max(summary.peak, peak);
        quietRun = peak < kSilence ? quietRun + n : 0;
        if (loudness) {
            loudness->add(buffer.data(), n);
            const auto handedOff = Clock::now();
            handOffSeconds += secondsBetween(renderEnded, handedOff); // the peak scan above included
        }
        if (writer) {
            const auto writeStarted = Clock::now();
            if (auto ok = writer->write(buffer.data(), n); !ok) return std::move(ok).error();
            writeSeconds += secondsBetween(writeStarted, Clock::now());
        }
        frame += n;
        if (options.progress) options.progress(frame - first, fixedFrames);
    }
    if (writer) {
        const auto closeStarted = Clock::now();
        if (auto ok = writer->close(); !ok) return std::move(ok).error();
        writeSeconds += secondsBetween(closeStarted, Clock::now());
    }
    const auto loopEnded = Clock::now();
    if (loudness) {
        loudness->finish();
        summary.integratedLufs = loudness->integratedLufs();
        summary.truePeakDbtp = loudness->truePeakDbtp();
    }
    const auto ended = Clock::now();
    const double wall = secondsBetween(started, ended);
    engine.update();
    const EngineStats stats = engine.stats();
    summary.frames = frame - first;
    summary.durationSeconds = double(summary.frames) / config.sampleRate;
    summary.peakDbfs = summary.peak > 0.0f ? 20.0 * std::log10(double(summary.peak)) : -300.0;
    summary.peakVoices = stats.peakVoices;
    summary.voicesStarted = stats.voicesStarted;
    summary.voicesStolen = stats.voicesStolen;
    summary.streamStarvedFrames = stats.streamStarvedFrames;
    summary.commandsDropped = stats.commandsDropped;
    summary.faultyNodes = stats.faultyNodes;
    summary.wallSeconds = wall;
    summary.realTimeFactor = wall > 0.0 ? summary.durationSeconds / wall : 0.0;
    summary.renderSeconds = renderSeconds;
    summary.streamWaitSeconds = streamWaitSeconds;
    summary.writeSeconds = writeSeconds;
    summary.loudnessHandOffSeconds = handOffSeconds;
    summary.loudnessWaitSeconds = secondsBetween(loopEnded, ended);
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    summary.peakResidentBytes = int64_t(usage.ru_maxrss) * 1024;
    return summary;
}

} // namespace segue
