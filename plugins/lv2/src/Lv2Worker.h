#pragma once
// The LV2 worker extension for one instance, in two modes chosen per activation:
//   - Thread (real-time renders): schedule_work() (called by the plug-in inside run(), on the audio
//     thread) writes a request into a lock-free single-producer/single-consumer ring and posts a
//     semaphore; the worker thread runs work(), whose respond() writes into a second ring; the audio
//     thread delivers the responses after run() (work_response, then end_run). Nothing on the audio thread
//     waits: a full ring makes schedule_work return LV2_WORKER_ERR_NO_SPACE (counted).
//   - Inline (offline renders, SEGUE_PROCESS_OFFLINE): schedule_work() calls work() at once on the calling
//     thread, as the worker spec allows a host that is not real-time; its responses still go through the
//     response ring and are delivered after that same run(), so where the work takes effect depends on the
//     block, never on thread timing. work() may allocate and wait there (it is the plug-in's own job).
//
// Threads: attach()/start()/stop()/runPendingHere() [control]; schedule() [audio] (or [control] while
// inactive, from a state restore: queued until runPendingHere() or the thread); deliver() and runInline()
// [audio]; the worker thread is private. In Inline mode the worker thread is not running, so work() is
// never called from two threads at once.
#include <lv2/worker/worker.h>

#include <semaphore.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace segue::plugins::lv2 {

// Records of [uint32 size][bytes], indices only grow; acquire/release on the indices.
class ByteRing {
public:
    void init(size_t capacity) {
        m_buffer.assign(capacity, 0);
        m_read.store(0);
        m_write.store(0);
    }
    bool write(const void* data, uint32_t size) noexcept;
    // Copies the next record into `out` (capacity bytes); false when empty (or the record does not fit).
    bool read(uint8_t* out, uint32_t capacity, uint32_t& size) noexcept;
    size_t capacity() const noexcept { return m_buffer.size(); }

private:
    void copyIn(size_t at, const void* data, size_t size) noexcept;
    void copyOut(size_t at, void* data, size_t size) const noexcept;
    std::vector<uint8_t> m_buffer;
    std::atomic<size_t> m_read{0}, m_write{0};
};

class Worker {
public:
    static constexpr size_t kRingBytes = 1 << 16;
    Worker();
    ~Worker();
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    // [control] The plug-in's interface (nullptr: it has none) and handle, right after instantiation.
    void attach(const LV2_Worker_Interface* iface, LV2_Handle handle);
    // [control] At activation: Thread mode, the worker thread started (the render mode is known only at
    // the first process() call). stop() at deactivation joins it; requests it had not taken stay queued.
    void start();
    void stop();
    // [audio] Inline mode until the next start(): joins the worker thread (it finishes the request it is
    // running), then runs the requests it had not taken, here. Waits: offline renders only.
    void runInline();
    // [audio] For LV2_Worker_Schedule.
    LV2_Worker_Status schedule(uint32_t size, const void* data) noexcept;
    // [audio] After run(): responses (including those of work scheduled by work_response itself, in
    // Inline mode), then end_run.
    void deliver() noexcept;
    // [control] Runs pending requests on the calling thread (at activation, after a state restore while
    // inactive); also [audio] inside runInline().
    void runPendingHere();
    int64_t dropped() const noexcept { return m_dropped.load(std::memory_order_relaxed); }
    LV2_Worker_Schedule* feature() noexcept { return &m_schedule; }

private:
    void loop();
    void joinThread() noexcept;
    static LV2_Worker_Status respond(LV2_Worker_Respond_Handle handle, uint32_t size, const void* data);

    const LV2_Worker_Interface* m_iface = nullptr;
    LV2_Handle m_handle = nullptr;
    LV2_Worker_Schedule m_schedule{};
    ByteRing m_requests, m_responses;
    std::vector<uint8_t> m_workBuffer;    // worker thread
    std::vector<uint8_t> m_deliverBuffer; // audio thread
    sem_t m_semaphore;
    std::thread m_thread;
    bool m_inline = false; // written by stop() and runInline(), read by schedule(): one thread at a time
    std::atomic<bool> m_stop{false};
    std::atomic<int64_t> m_dropped{0};
};

} // namespace segue::plugins::lv2
