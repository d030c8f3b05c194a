#pragma once
// RealtimeLoopStretcher: plays a loop through Rubber Band's real-time mode at a time ratio that may change
// every block (tempo ramps in the tempo map), with its own counters against drift.
//
// Aims:
//   - The caller asks for `frames` output frames at `timeRatio` (output duration / input duration, i.e.
//     sourceBpm / currentBpm). The ideal source position after output frame n is the integral of 1/ratio
//     over the output so far (idealInputFrames, exact in double). Rubber Band only holds the ratio on
//     average, so the stretcher compares the input it has fed with that integral and nudges the ratio it
//     hands Rubber Band (at most kMaxCorrection) so that the error stays bounded and never drifts.
//   - Priming: getPreferredStartPad() frames of real loop audio (the frames before the start position,
//     wrapped) are fed first and getStartDelay() output frames are dropped, so the first transient lands on
//     output frame 0 instead of being eaten by the window.
//   - OptionPitchHighConsistency is always set: without it Rubber Band 3.1.2 reports a wrong start delay.
//   - latencyFrames(): a ratio set now is heard about this many output frames later; callers that follow a
//     tempo map ask for the ratio at (now + latencyFrames).
//
// Threads: create() is [control] (allocates). render() runs on a dedicated stretch worker thread (or the
// loader), never on the audio thread: Rubber Band 3.1.2 allocates inside setTimeRatio()/process() when the
// ratio changes (R2 resizes its phase-vocoder buffers, R3 its guide), so the worker renders ahead into a
// ring the audio thread reads. One thread at a time per object.

#include "segue/core/Error.h"
#include "segue/music/loops/LoopStretch.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace segue::music {

struct RealtimeStretchConfig {
    int channels = 1;
    int sampleRate = 48000;
    StretchQuality quality = StretchQuality::Short;
    double initialTimeRatio = 1.0;
    double pitchScale = 1.0;
    int64_t startFrame = 0;       // source frame (inside the loop) heard at output frame 0
    int maxProcessFrames = 1024;  // largest block ever handed to Rubber Band (setMaxProcessSize)
    bool correctDrift = true;     // the counter feedback (off only to measure what it corrects)
    bool pitchHighConsistency = true; // off only to pin 3.1.2's wrong start delay in tests
};

class RealtimeLoopStretcher {
public:
    // Nudge limit: the ratio handed to Rubber Band stays within ratio x (1 +- kMaxCorrection).
    static constexpr double kMaxCorrection = 0.02;

    // [control] `audio` holds one loop of `loopFrames` x config.channels interleaved frames.
    static Result<std::unique_ptr<RealtimeLoopStretcher>> create(std::shared_ptr<const std::vector<float>> audio,
                                                                 int64_t loopFrames,
                                                                 const RealtimeStretchConfig& config);
    ~RealtimeLoopStretcher();
    RealtimeLoopStretcher(const RealtimeLoopStretcher&) = delete;
    RealtimeLoopStretcher& operator=(const RealtimeLoopStretcher&) = delete;

    // [stretch worker] Writes exactly `frames` interleaved output frames at `timeRatio` (finite, 0.25..4).
    void render(float* interleavedOut, int64_t frames, double timeRatio);

    // ---- counters [stretch worker] (read them on the thread that renders) ----
    int64_t outputFrames() const noexcept { return m_outputFrames; }
    // Loop frames fed to Rubber Band after the priming pad (not wrapped: grows forever).
    int64_t inputFrames() const noexcept { return m_inputFrames; }
    // Integral of 1 / ratio over the output so far: where the source should be.
    double idealInputFrames() const noexcept { return m_idealInputFrames; }
    // inputFrames - idealInputFrames - the lead Rubber Band keeps buffered (measured at the start): the
    // drift the feedback holds near 0.
    double driftFrames() const noexcept;
    // Source position (inside the loop) heard at the next output frame.
    double sourcePositionFrames() const noexcept;

    int64_t startPadFrames() const noexcept { return m_startPadFrames; }
    int64_t startDelayFrames() const noexcept { return m_startDelayFrames; }
    int64_t latencyFrames() const noexcept;

private:
    struct Impl;
    explicit RealtimeLoopStretcher(std::unique_ptr<Impl> impl);
    void feed(int64_t frames);

    std::unique_ptr<Impl> m_impl;

    // ---- stretch worker only ----
    int64_t m_outputFrames = 0;
    int64_t m_inputFrames = 0;
    double m_idealInputFrames = 0.0;
    int64_t m_startPadFrames = 0;
    int64_t m_startDelayFrames = 0;
};

} // namespace segue::music
