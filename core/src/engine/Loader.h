#pragma once
// Loader: the background I/O thread. It decodes sounds for the control thread and keeps every open
// stream's ring filled ahead of its voice. It is the only thread that touches files after start-up.
// Streams come first: a decode runs in chunks of kDecodeChunkFrames between passes over the streams, so
// a minute-long file decoding never starves a stream that plays.
//
// Threads: the public functions are [control]; run() and everything it calls are [loader]. The hand-off
// is lock-free both ways, so no game-thread call can wait on the loader (a loader descheduled while it
// held a shared lock used to stall a play for milliseconds): jobs go control -> loader on one SPSC queue
// of owned pointers, finished loads come back on another, a closed stream slot is an atomic flag, and
// the loader sleeps on a semaphore that a job wakes. Only the functions named wait* block, on an atomic
// progress counter the loader bumps. The audio thread never touches any of it: it only reads and writes
// StreamSlot atomics.

#include "SoundData.h"
#include "SpscQueue.h"
#include "StreamSlot.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Error.h"
#include "segue/core/Types.h"

#include <atomic>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <semaphore>
#include <thread>
#include <vector>

namespace segue::detail {

struct StreamRequest {
    int slot = -1;
    uint32_t generation = 0;
    std::string path;
    LoopMode loop = LoopMode::Once;
    int64_t offsetFrames = 0;
    int64_t loopStart = 0;
    int64_t loopEnd = 0; // exclusive, already resolved against the file length
};

class Loader {
public:
    Loader(std::vector<StreamSlot>& slots, const AudioLimits& limits, int64_t streamThresholdFrames);
    ~Loader();
    Loader(const Loader&) = delete;
    Loader& operator=(const Loader&) = delete;

    // [control] Queues a decode (or, for streamed sounds, a probe) of `path` under `soundId`.
    void requestSound(uint32_t soundId, const std::string& path, StreamMode mode);
    // [control] Waits for the result of requestSound and takes it.
    Result<std::shared_ptr<SoundData>> waitSound(uint32_t soundId);
    // [control] Takes the result of requestSound if it is ready; never waits for the decode.
    std::optional<Result<std::shared_ptr<SoundData>>> tryTakeSound(uint32_t soundId);
    // [control] Takes every result that has arrived, calling done(soundId, result) for each.
    template <class F> void takeFinished(F&& done);

    // [control] Opens slot `request.slot` for a voice; the slot's generation is published once it is primed.
    void openStream(const StreamRequest& request);
    // [control] Closes a slot once its voice has ended.
    void closeStream(int slot);
    // [control] True when a closed slot has been released by the loader and may be reused.
    bool slotClosed(int slot) const noexcept;
    // [control] Waits until every open stream has its ring full or has reached its end (offline rendering).
    void waitForStreams();
    // [control] Sends the jobs that found the queue full (every other [control] call does it too).
    void flushJobs();
    // [any] Tests: while held, no decode starts (a file that arrives late, on demand).
    void holdDecodesForTesting(bool hold) {
        m_holdDecodes.store(hold, std::memory_order_relaxed);
        wake();
    }

private:
    struct ActiveStream {
        StreamRequest request;
        std::unique_ptr<AudioFileReader> reader;
        int64_t filePosition = 0; // next file frame the reader returns
        int64_t written = 0;      // timeline frames written (mirrors slot.writeFrame)
        bool ended = false;
        bool primed = true; // full or ended since the last prime request
    };
    struct DecodeJob {
        uint32_t soundId;
        std::string path;
        StreamMode mode;
    };
    // One job, control -> loader (allocated by the control thread, deleted by the loader).
    struct Job {
        enum class Kind : uint8_t { Decode, Open, Close, Prime } kind;
        DecodeJob decode{};     // Decode
        StreamRequest stream{}; // Open
        int slot = -1;          // Close
        uint32_t ticket = 0;    // Prime
    };
    // One finished load, loader -> control (allocated by the loader, deleted by the control thread).
    struct Finished {
        uint32_t soundId;
        Result<std::shared_ptr<SoundData>> result;
    };
    // A decode in progress (loader thread only).
    struct Decoding {
        DecodeJob job;
        std::unique_ptr<AudioFileReader> reader;
        std::shared_ptr<SoundData> sound;
        int64_t doneFrames = 0;
        float peak = 0.0f;
    };

    void post(std::unique_ptr<Job> job); // [control]
    void wake() noexcept;                // [any]
    void drainFinished();                // [control] moves arrived results into m_results

    void run();
    // Takes every queued job; true when there was one.
    bool takeJobs();
    // Starts a decode (probe, open, allocate); finishes it at once when it fails or streams.
    void beginDecode(DecodeJob job);
    // Decodes one chunk of the current decode; true when it finished (its result is published).
    bool continueDecode();
    void publish(uint32_t soundId, Result<std::shared_ptr<SoundData>> result);
    void flushFinished(); // [loader] sends the results that found the queue full
    void signalProgress() noexcept;
    void open(const StreamRequest& request);
    // Fills one stream as far as its ring allows; returns true when it wrote anything.
    bool fill(ActiveStream& stream);
    int64_t fileFrameOf(const StreamRequest& request, int64_t timelineFrame) const;

    std::vector<StreamSlot>& m_slots;
    const AudioLimits m_limits;
    const int64_t m_streamThresholdFrames;

    // ---- shared (lock-free) ----
    SpscQueue<Job*> m_jobs;                               // control -> loader
    SpscQueue<Finished*> m_finished;                      // loader -> control
    std::unique_ptr<std::atomic<uint8_t>[]> m_slotClosed; // 1 when the loader released it (loader: release)
    std::atomic<uint32_t> m_primedTicket{0};              // loader: the last prime request it fulfilled
    std::atomic<uint32_t> m_progress{0};    // loader: bumped (and notified) when a result or prime lands
    std::counting_semaphore<64> m_wake{0};  // control -> loader: there is work
    std::atomic<bool> m_wakePending{false}; // a release not yet consumed (keeps the count bounded)
    std::atomic<bool> m_stop{false};
    std::atomic<bool> m_holdDecodes{false};

    // ---- control thread only ----
    std::deque<std::unique_ptr<Job>> m_jobBacklog; // jobs that found m_jobs full, in order
    std::map<uint32_t, std::optional<Result<std::shared_ptr<SoundData>>>> m_results; // requested ids
    uint32_t m_nextTicket = 0;

    // ---- loader thread only ----
    std::deque<Finished*> m_finishedBacklog;
    std::deque<DecodeJob> m_decodeJobs;
    uint32_t m_primeWanted = 0;
    std::map<int, ActiveStream> m_active;
    std::optional<Decoding> m_decoding;
    std::vector<float> m_scratch;

    std::thread m_thread; // last: starts after everything above is built
};

template <class F> void Loader::takeFinished(F&& done) {
    drainFinished();
    for (auto it = m_results.begin(); it != m_results.end();) {
        if (!it->second) {
            ++it;
            continue;
        }
        done(it->first, std::move(*it->second));
        it = m_results.erase(it);
    }
}

} // namespace segue::detail
