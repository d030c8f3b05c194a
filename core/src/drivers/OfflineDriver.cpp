// renderOffline: the offline driver. Runs on the calling thread, which plays the role of the audio thread
// for render() calls and of the control thread between them.
#include "segue/core/Drivers.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sys/resource.h>
#include <vector>

namespace segue {

Result<RenderSummary> renderOffline(Engine& engine, SceneTimeline* timeline, const OfflineRenderOptions& options) {
    const EngineConfig& config = engine.config();
    const int channels = config.outputChannels;
    const int block = config.blockFrames;
    const int64_t fixedFrames = options.seconds > 0.0 ? int64_t(std::llround(options.seconds * config.sampleRate)) : -1;
    const int64_t maxFrames = int64_t(std::llround(options.maxSeconds * config.sampleRate));
    const int64_t silenceFrames = std::max<int64_t>(1, int64_t(std::llround(options.silenceSeconds * config.sampleRate)));
    constexpr float kSilence = 1e-6f; // -120 dBFS

    std::unique_ptr<AudioFileWriter> writer;
    if (!options.outputPath.empty()) {
        AudioWriterConfig wc = options.writer;
        wc.sampleRate = config.sampleRate;
        wc.channels = channels;
        auto created = AudioFileWriter::create(options.outputPath, wc);
        if (!created) return std::move(created).error();
        writer = std::move(*created);
    }

    LoudnessMeter loudness(channels, config.sampleRate);
    std::vector<float> buffer(size_t(block) * size_t(channels));
    RenderSummary summary;
    summary.sampleRate = config.sampleRate;
    summary.channels = channels;
    int64_t quietRun = 0;
    const auto started = std::chrono::steady_clock::now();
    int64_t frame = engine.renderedFrames();
    const int64_t first = frame;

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
        engine.waitForStreams(int(n));
        {
            ScopedAudioThread audio;
            engine.render(buffer.data(), int(n));
        }
        // Trailing silence is measured so "until silence" can stop; the file keeps it.
        bool quiet = true;
        for (int64_t i = 0; i < n * channels; ++i) {
            const float x = std::fabs(buffer[size_t(i)]);
            summary.peak = std::max(summary.peak, x);
            quiet = quiet && x < kSilence;
        }
        quietRun = quiet ? quietRun + n : 0;
        loudness.add(buffer.data(), n);
        if (writer) {
            if (auto ok = writer->write(buffer.data(), n); !ok) return std::move(ok).error();
        }
        frame += n;
        if (options.progress) options.progress(frame - first, fixedFrames);
    }
    if (writer) {
        if (auto ok = writer->close(); !ok) return std::move(ok).error();
    }
    const auto wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    engine.update();
    const EngineStats stats = engine.stats();
    summary.frames = frame - first;
    summary.durationSeconds = double(summary.frames) / config.sampleRate;
    summary.peakDbfs = summary.peak > 0.0f ? 20.0 * std::log10(double(summary.peak)) : -300.0;
    summary.integratedLufs = loudness.integratedLufs();
    summary.truePeakDbtp = loudness.truePeakDbtp();
    summary.peakVoices = stats.peakVoices;
    summary.voicesStarted = stats.voicesStarted;
    summary.voicesStolen = stats.voicesStolen;
    summary.streamStarvedFrames = stats.streamStarvedFrames;
    summary.commandsDropped = stats.commandsDropped;
    summary.faultyNodes = stats.faultyNodes;
    summary.wallSeconds = wall;
    summary.realTimeFactor = wall > 0.0 ? summary.durationSeconds / wall : 0.0;
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    summary.peakResidentBytes = int64_t(usage.ru_maxrss) * 1024;
    return summary;
}

} // namespace segue
