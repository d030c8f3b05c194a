#pragma once
// Loader: the background I/O thread. It decodes sounds for the control thread and keeps every open
// stream's ring filled ahead of its voice. It is the only thread that touches files after start-up.
// Streams come first: a decode runs in chunks of kDecodeChunkFrames between passes over the streams, so
// a minute-long file decoding never starves a stream that plays.
//
// Threads: the public functions are [control]; run() and everything it calls are [loader].
// The control thread and the loader share a mutex and condition variable; the audio thread never
// touches either: it only reads and writes StreamSlot atomics.

#include "SoundData.h"
#include "StreamSlot.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Error.h"
#include "segue/core/Types.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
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

    // [control] Opens slot `request.slot` for a voice; the slot's generation is published once it is primed.
    void openStream(const StreamRequest& request);
    // [control] Closes a slot once its voice has ended.
    void closeStream(int slot);
    // [control] True when a closed slot has been released by the loader and may be reused.
    bool slotClosed(int slot);
    // [control] Waits until every open stream has its ring full or has reached its end (offline rendering).
    void waitForStreams();
    // [any] Tests: while held, no decode starts (a file that arrives late, on demand).
    void holdDecodesForTesting(bool hold) {
        m_holdDecodes.store(hold, std::memory_order_relaxed);
        m_wake.notify_all();
    }

private:
    struct ActiveStream {
        StreamRequest request;
        std::unique_ptr<AudioFileReader> reader;
        int64_t filePosition = 0; // next file frame the reader returns
        int64_t written = 0;      // timeline frames written (mirrors slot.writeFrame)
        bool ended = false;
    };
    struct DecodeJob {
        uint32_t soundId;
        std::string path;
        StreamMode mode;
    };
    // A decode in progress (loader thread only).
    struct Decoding {
        DecodeJob job;
        std::unique_ptr<AudioFileReader> reader;
        std::shared_ptr<SoundData> sound;
        int64_t doneFrames = 0;
        float peak = 0.0f;
    };

    void run();
    // Starts a decode (probe, open, allocate); finishes it at once when it fails or streams.
    void beginDecode(DecodeJob job);
    // Decodes one chunk of the current decode; true when it finished (its result is published).
    bool continueDecode();
    void publish(uint32_t soundId, Result<std::shared_ptr<SoundData>> result);
    void open(const StreamRequest& request);
    // Fills one stream as far as its ring allows; returns true when it wrote anything.
    bool fill(ActiveStream& stream);
    int64_t fileFrameOf(const StreamRequest& request, int64_t timelineFrame) const;
    bool allPrimedLocked();

    std::vector<StreamSlot>& m_slots;
    const AudioLimits m_limits;
    const int64_t m_streamThresholdFrames;

    // ---- guarded by m_mutex (control and loader) ----
    std::mutex m_mutex;
    std::condition_variable m_wake;     // loader waits for work
    std::condition_variable m_progress; // control waits for results
    std::deque<DecodeJob> m_decodeJobs;
    std::deque<StreamRequest> m_openJobs;
    std::deque<int> m_closeJobs;
    std::map<uint32_t, std::optional<Result<std::shared_ptr<SoundData>>>> m_results;
    std::vector<uint8_t> m_slotClosed; // 1 when the loader released it
    std::vector<uint8_t> m_slotPrimed; // 1 when full or ended
    bool m_stop = false;
    std::atomic<bool> m_holdDecodes{false};

    // ---- loader thread only ----
    std::map<int, ActiveStream> m_active;
    std::optional<Decoding> m_decoding;
    std::vector<float> m_scratch;

    std::thread m_thread; // last: starts after everything above is built
};

} // namespace segue::detail
