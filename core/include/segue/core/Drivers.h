#pragma once
// Drivers run Engine::render() on some clock:
//   renderOffline   as fast as the CPU allows, into a file (WAV, FLAC, AIFF), waiting for streams
//                   before each block so the result is deterministic; the summary's loudness and true
//                   peak are measured on a second thread it starts and joins.
//   PortAudioOutput real-time output to a named or the default device; the PortAudio callback is the
//                   audio thread.
//   NullOutput      a real-time thread paced by the system clock that discards what it renders.
//
// Threads: every function is [control]; the drivers' callbacks and threads are [audio].

#include "segue/core/AudioFile.h"
#include "segue/core/Engine.h"
#include "segue/core/Error.h"
#include "segue/core/spatial/Downmix.h"

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace segue {

class SceneTimeline;

// What renderOffline measures besides the peak: integrated loudness and true peak (libebur128) on a second
// thread fed in batches, or nothing (both stay at -300).
enum class LoudnessMeasurement { Background, Off };

struct OfflineRenderOptions {
    std::string outputPath; // empty: render and measure only
    // Format, sample format and dither seed; its rate, channels and layout are the render's: the engine's
    // (its EngineConfig::outputLayout when set, so a WAV carries the channel mask), or downmixTo's.
    AudioWriterConfig writer{};
    // Fold the engine's layout into mono or stereo before measuring and writing (spatial/Downmix.h:
    // ITU-R BS.775, the LFE dropped unless downmix.lfeGainLinear > 0). Empty: the engine's channels as
    // rendered.
    std::optional<spatial::Layout> downmixTo;
    spatial::DownmixOptions downmix{};
    double seconds = 0.0;         // > 0: exactly round(seconds * rate) frames; 0: until silence
    double maxSeconds = 3600.0;   // cap for "until silence"
    double silenceSeconds = 0.25; // "until silence" ends after this much output below -120 dBFS...
    // ...once the timeline has finished and no voice plays.
    LoudnessMeasurement loudness = LoudnessMeasurement::Background;
    std::function<void(int64_t framesDone, int64_t framesTotal)> progress; // total is -1 until silence
};

struct RenderSummary {
    int64_t frames = 0;
    int sampleRate = 0;
    int channels = 0; // of the file (and the figures): the engine's, or the downmix's
    double durationSeconds = 0.0;
    float peak = 0.0f;
    double peakDbfs = -300.0;
    double integratedLufs = -300.0;
    double truePeakDbtp = -300.0;
    int peakVoices = 0;
    int64_t voicesStarted = 0;
    int64_t voicesStolen = 0;
    int64_t streamStarvedFrames = 0;
    int64_t commandsDropped = 0;
    int64_t faultyNodes = 0;        // plug-in inserts found faulty and bypassed (EngineStats::faultyNodes)
    bool loudnessMeasured = false;  // false: integratedLufs and truePeakDbtp were not measured (-300)
    double wallSeconds = 0.0;       // end to end: opening the file to the last figure
    double realTimeFactor = 0.0;    // durationSeconds / wallSeconds
    double renderSeconds = 0.0;     // of which inside Engine::render(): the engine's own time
    double streamWaitSeconds = 0.0; // of which in Engine::waitForStreams() (the loader's hand-off)
    double writeSeconds = 0.0;      // of which converting and writing the file
    double loudnessHandOffSeconds = 0.0; // of which the peak scan and the hand-off to the loudness thread
    double loudnessWaitSeconds = 0.0;    // of which waiting for the loudness thread after the last block
    int64_t peakResidentBytes = 0;
};

// [control] Renders `engine` (driven by `timeline` when given) on the calling thread.
Result<RenderSummary> renderOffline(Engine& engine, SceneTimeline* timeline,
                                    const OfflineRenderOptions& options);

struct OutputDevice {
    int index = -1;
    std::string name;
    std::string hostApi;
    int maxOutputChannels = 0;
    double defaultSampleRate = 0.0;
    double defaultLowLatencySeconds = 0.0;
    bool isDefault = false;
};

// [control] Lists the output devices PortAudio sees (an empty list on a machine without sound hardware).
Result<std::vector<OutputDevice>> listOutputDevices();

struct PortAudioOptions {
    std::string deviceName;      // empty: the default output device; else a device whose name contains it
    double latencySeconds = 0.0; // 0: the device's default low latency
    int framesPerBuffer = 0;     // 0: let PortAudio choose (paFramesPerBufferUnspecified)
};

class PortAudioOutput {
public:
    // [control] Opens and starts a stream that calls engine.render() from PortAudio's callback.
    static Result<std::unique_ptr<PortAudioOutput>> start(Engine& engine, const PortAudioOptions& options);
    ~PortAudioOutput(); // stops and closes
    PortAudioOutput(const PortAudioOutput&) = delete;
    PortAudioOutput& operator=(const PortAudioOutput&) = delete;
    const std::string& deviceName() const;
    int64_t underruns() const; // callbacks PortAudio flagged as output underflow
    int64_t callbacks() const;
    double outputLatencySeconds() const;

    struct Impl;

private:
    explicit PortAudioOutput(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

class NullOutput {
public:
    // [control] Starts a thread that renders blockFrames at a time, paced by the system clock.
    static Result<std::unique_ptr<NullOutput>> start(Engine& engine);
    ~NullOutput();
    NullOutput(const NullOutput&) = delete;
    NullOutput& operator=(const NullOutput&) = delete;

    struct Impl;

private:
    explicit NullOutput(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace segue
