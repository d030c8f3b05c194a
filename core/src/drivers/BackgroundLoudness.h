#pragma once
// BackgroundLoudness: the offline driver's loudness and true-peak measurement (LoudnessMeter, libebur128)
// on a thread of its own, so the summary costs the render thread a copy per block instead of the meter.
//
// The render thread copies each block into the current batch (kBatchFrames frames); a full batch is
// published to the meter thread through a ring of kBatches slots with acquire/release counters (single
// producer, single consumer). The producer waits (std::atomic::wait) only when every slot is still being
// measured; the meter thread sleeps on the counter while no batch is ready. Batches are measured in order,
// whole, so the figures are those of one LoudnessMeter fed the same samples on the render thread.
//
// Threads: construct, add() and finish() on one [control] thread (the offline driver's); the meter thread
// is private. Offline only: add() may wait.

#include "segue/core/AudioFile.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace segue {

class BackgroundLoudness {
public:
    static constexpr int64_t kBatchFrames = 16384;
    static constexpr uint32_t kBatches =
        16; // 2 MB of stereo float: absorbs the meter thread being descheduled

    BackgroundLoudness(int channels, int sampleRate, std::optional<spatial::Layout> layout = std::nullopt);
    ~BackgroundLoudness(); // finishes if finish() was not called
    BackgroundLoudness(const BackgroundLoudness&) = delete;
    BackgroundLoudness& operator=(const BackgroundLoudness&) = delete;

    // [control] Queues `frames` interleaved frames for measurement (copied).
    void add(const float* interleaved, int64_t frames);
    // [control] Measures what is queued, stops the meter thread; the figures are valid after it.
    void finish();

    double integratedLufs() const { return m_integratedLufs; }
    double truePeakDbtp() const { return m_truePeakDbtp; }

private:
    struct Batch {
        std::vector<float> samples;
        int64_t frames = 0; // -1: the end marker
    };

    void publish();
    void measureLoop();

    // Immutable after construction.
    const int m_channels;
    // Owned by the producer between publications, by the consumer after (the counters order the access).
    std::vector<Batch> m_batches;
    LoudnessMeter m_meter; // the meter thread's until finish() joins it
    // Shared: batches published (producer writes) and measured (consumer writes).
    std::atomic<uint32_t> m_published{0};
    std::atomic<uint32_t> m_measured{0};
    // Producer only.
    bool m_finished = false;
    double m_integratedLufs = -300.0;
    double m_truePeakDbtp = -300.0;
    std::thread m_thread;
};

} // namespace segue
