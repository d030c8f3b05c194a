// The LV2 worker: see Lv2Worker.h.
#include "Lv2Worker.h"

#include <algorithm>
#include <cstring>

namespace segue::plugins::lv2 {

void ByteRing::copyIn(size_t at, const void* data, size_t size) noexcept {
    const size_t n = m_buffer.size();
    const auto* bytes = static_cast<const uint8_t*>(data);
    for (size_t done = 0; done < size;) {
        const size_t offset = (at + done) % n;
        const size_t chunk = std::min(size - done, n - offset);
        std::memcpy(m_buffer.data() + offset, bytes + done, chunk);
        done += chunk;
    }
}

void ByteRing::copyOut(size_t at, void* data, size_t size) const noexcept {
    const size_t n = m_buffer.size();
    auto* bytes = static_cast<uint8_t*>(data);
    for (size_t done = 0; done < size;) {
        const size_t offset = (at + done) % n;
        const size_t chunk = std::min(size - done, n - offset);
        std::memcpy(bytes + done, m_buffer.data() + offset, chunk);
        done += chunk;
    }
}

bool ByteRing::write(const void* data, uint32_t size) noexcept {
    if (m_buffer.empty()) return false;
    const size_t w = m_write.load(std::memory_order_relaxed);
    const size_t r = m_read.load(std::memory_order_acquire);
    const size_t needed = sizeof(uint32_t) + size;
    if (m_buffer.size() - (w - r) < needed) return false;
    copyIn(w, &size, sizeof size);
    copyIn(w + sizeof size, data, size);
    m_write.store(w + needed, std::memory_order_release);
    return true;
}

bool ByteRing::read(uint8_t* out, uint32_t capacity, uint32_t& size) noexcept {
    const size_t r = m_read.load(std::memory_order_relaxed);
    const size_t w = m_write.load(std::memory_order_acquire);
    if (w == r) return false;
    copyOut(r, &size, sizeof size);
    if (size <= capacity) copyOut(r + sizeof size, out, size);
    m_read.store(r + sizeof size + size, std::memory_order_release);
    return size <= capacity;
}

Worker::Worker() {
    sem_init(&m_semaphore, 0, 0);
    m_requests.init(kRingBytes);
    m_responses.init(kRingBytes);
    m_workBuffer.assign(kRingBytes, 0);
    m_deliverBuffer.assign(kRingBytes, 0);
    m_schedule.handle = this;
    m_schedule.schedule_work = [](LV2_Worker_Schedule_Handle h, uint32_t size, const void* data) {
        return static_cast<Worker*>(h)->schedule(size, data);
    };
}

Worker::~Worker() {
    stop();
    sem_destroy(&m_semaphore);
}

void Worker::attach(const LV2_Worker_Interface* iface, LV2_Handle handle) {
    stop();
    m_iface = iface;
    m_handle = handle;
}

void Worker::start() {
    stop();
    if (!m_iface || !m_iface->work) return;
    m_stop.store(false, std::memory_order_release);
    m_thread = std::thread([this] { loop(); });
}

void Worker::joinThread() noexcept {
    if (!m_thread.joinable()) return;
    m_stop.store(true, std::memory_order_release);
    sem_post(&m_semaphore);
    m_thread.join();
}

void Worker::stop() {
    joinThread();
    m_inline = false; // requests made while inactive wait for the next activation (runPendingHere)
}

void Worker::runInline() {
    joinThread();
    m_inline = true;
    runPendingHere();
}

LV2_Worker_Status Worker::schedule(uint32_t size, const void* data) noexcept {
    if (m_inline) {
        // Offline: the work happens now, inside the plug-in's run() (or work_response()); what it responds
        // is delivered after this run().
        if (!m_iface || !m_iface->work) return LV2_WORKER_ERR_UNKNOWN;
        return m_iface->work(m_handle, &Worker::respond, this, size, data);
    }
    if (!m_requests.write(data, size)) {
        m_dropped.fetch_add(1, std::memory_order_relaxed);
        return LV2_WORKER_ERR_NO_SPACE;
    }
    sem_post(&m_semaphore);
    return LV2_WORKER_SUCCESS;
}

LV2_Worker_Status Worker::respond(LV2_Worker_Respond_Handle handle, uint32_t size, const void* data) {
    auto* self = static_cast<Worker*>(handle);
    if (!self->m_responses.write(data, size)) {
        self->m_dropped.fetch_add(1, std::memory_order_relaxed);
        return LV2_WORKER_ERR_NO_SPACE;
    }
    return LV2_WORKER_SUCCESS;
}

void Worker::loop() {
    for (;;) {
        while (sem_wait(&m_semaphore) != 0) {
        }
        if (m_stop.load(std::memory_order_acquire)) return;
        uint32_t size = 0;
        while (m_requests.read(m_workBuffer.data(), uint32_t(m_workBuffer.size()), size))
            m_iface->work(m_handle, &Worker::respond, this, size, m_workBuffer.data());
    }
}

void Worker::runPendingHere() {
    if (!m_iface || !m_iface->work) return;
    uint32_t size = 0;
    while (m_requests.read(m_workBuffer.data(), uint32_t(m_workBuffer.size()), size))
        m_iface->work(m_handle, &Worker::respond, this, size, m_workBuffer.data());
}

void Worker::deliver() noexcept {
    if (!m_iface) return;
    uint32_t size = 0;
    // In Inline mode a work_response() that schedules work (eg-sampler frees the old sample that way) gets
    // that work's responses into the ring at once: they are delivered in this loop too. The bound stops a
    // plug-in whose responses keep asking for more from holding the thread forever (the rest wait for the
    // next run()); no ring can hold more records than this at once.
    size_t budget = kRingBytes / sizeof(uint32_t);
    if (m_iface->work_response)
        while (budget-- > 0 &&
               m_responses.read(m_deliverBuffer.data(), uint32_t(m_deliverBuffer.size()), size))
            m_iface->work_response(m_handle, size, m_deliverBuffer.data());
    if (m_iface->end_run) m_iface->end_run(m_handle);
}

} // namespace segue::plugins::lv2
