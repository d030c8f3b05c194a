#include "drivers/BackgroundLoudness.h"

#include <algorithm>
#include <cstring>

namespace segue {

BackgroundLoudness::BackgroundLoudness(int channels, int sampleRate, std::optional<spatial::Layout> layout)
    : m_channels(std::max(channels, 1)), m_batches(kBatches), m_meter(channels, sampleRate, layout) {
    for (Batch& batch : m_batches)
        batch.samples.resize(size_t(kBatchFrames) * size_t(m_channels));
    m_thread = std::thread([this] { measureLoop(); });
}

BackgroundLoudness::~BackgroundLoudness() {
    finish();
}

void BackgroundLoudness::add(const float* interleaved, int64_t frames) {
    while (frames > 0) {
        Batch& batch = m_batches[m_published.load(std::memory_order_relaxed) % kBatches];
        const int64_t count = std::min(frames, kBatchFrames - batch.frames);
        std::memcpy(batch.samples.data() + batch.frames * m_channels, interleaved,
                    size_t(count) * size_t(m_channels) * sizeof(float));
        batch.frames += count;
        interleaved += count * m_channels;
        frames -= count;
        if (batch.frames == kBatchFrames) publish();
    }
}

// Hands the current batch to the meter thread and waits until the next slot is free.
void BackgroundLoudness::publish() {
    const uint32_t published = m_published.load(std::memory_order_relaxed) + 1;
    m_published.store(published, std::memory_order_release);
    m_published.notify_one();
    for (;;) {
        const uint32_t measured = m_measured.load(std::memory_order_acquire);
        if (published - measured < kBatches) break;
        m_measured.wait(measured, std::memory_order_acquire);
    }
    m_batches[published % kBatches].frames = 0;
}

void BackgroundLoudness::measureLoop() {
    // The default floating-point environment (inherited from the [control] thread, outside any
    // ScopedAudioThread), as when the meter ran between the render calls.
    for (uint32_t next = 0;; ++next) {
        for (;;) {
            const uint32_t published = m_published.load(std::memory_order_acquire);
            if (published != next) break;
            m_published.wait(published, std::memory_order_acquire);
        }
        const Batch& batch = m_batches[next % kBatches];
        const bool end = batch.frames < 0;
        if (!end) m_meter.add(batch.samples.data(), batch.frames);
        m_measured.store(next + 1, std::memory_order_release);
        m_measured.notify_one();
        if (end) return;
    }
}

void BackgroundLoudness::finish() {
    if (m_finished) return;
    m_finished = true;
    if (m_batches[m_published.load(std::memory_order_relaxed) % kBatches].frames > 0) publish();
    m_batches[m_published.load(std::memory_order_relaxed) % kBatches].frames = -1;
    publish();
    m_thread.join();
    m_integratedLufs = m_meter.integratedLufs();
    m_truePeakDbtp = m_meter.truePeakDbtp();
}

} // namespace segue
