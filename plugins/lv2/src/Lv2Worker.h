#pragma once
// The LV2 worker extension for one instance: schedule_work() (called by the plug-in inside run(), on the
// audio thread) writes a request into a lock-free single-producer/single-consumer ring and posts a
// semaphore; the worker thread runs work(), whose respond() writes into a second ring; the audio thread
// delivers the responses after run() (work_response, then end_run). Nothing on the audio thread waits: a
// full ring makes schedule_work return LV2_WORKER_ERR_NO_SPACE (counted).
//
// Threads: start()/stop() [control]; schedule() [audio] (or [control] before start: kept until start);
// deliver() [audio]; the worker thread is private.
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

    // [control] The plug-in's interface and handle; starts the thread.
    void start(const LV2_Worker_Interface* iface, LV2_Handle handle);
    void stop();
    // [audio] For LV2_Worker_Schedule.
    LV2_Worker_Status schedule(uint32_t size, const void* data) noexcept;
    // [audio] After run(): responses, then end_run.
    void deliver() noexcept;
    // [control] Runs pending requests on the calling thread (state restore, or no thread started).
    void runPendingHere();
    int64_t dropped() const noexcept { return m_dropped.load(std::memory_order_relaxed); }
    LV2_Worker_Schedule* feature() noexcept { return &m_schedule; }

private:
    void loop();
    static LV2_Worker_Status respond(LV2_Worker_Respond_Handle handle, uint32_t size, const void* data);

    const LV2_Worker_Interface* m_iface = nullptr;
    LV2_Handle m_handle = nullptr;
    LV2_Worker_Schedule m_schedule{};
    ByteRing m_requests, m_responses;
    std::vector<uint8_t> m_workBuffer;    // worker thread
    std::vector<uint8_t> m_deliverBuffer; // audio thread
    sem_t m_semaphore;
    std::thread m_thread;
    std::atomic<bool> m_stop{false};
    std::atomic<int64_t> m_dropped{0};
};

} // namespace segue::plugins::lv2
