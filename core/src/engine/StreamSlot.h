#pragma once
// StreamSlot: the ring buffer between the loader thread (producer) and one streamed voice (consumer).
//
// Frames are numbered on the stream's own timeline: frame 0 is the first frame the voice plays (its
// offset into the file); looped streams are unrolled by the loader (after the loop end it continues at
// the loop start), so the timeline only grows. The ring holds timeline frames
// [readFrame - history, writeFrame); the audio thread moves readFrame forward as it plays, the loader
// fills up to readFrame + capacity - history.
//
// A voice only reads a slot whose generation matches the one its start command carried; a slot being
// reopened for another voice therefore reads as "not ready" (silence, counted as starvation).

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>

namespace segue::detail {

struct StreamSlot {
    // ---- immutable after Engine creation ----
    int64_t capacityFrames = 0;
    int channels = 0; // set by the loader before publishing a generation
    std::unique_ptr<float[]> ring; // capacityFrames * 2 floats

    // ---- shared atomics ----
    std::atomic<uint32_t> generation{0};       // loader: published after a (re)open, release
    std::atomic<int64_t> writeFrame{0};        // loader: frames [0, writeFrame) have been written
    std::atomic<int64_t> readFrame{0};         // audio: frames below readFrame may be overwritten
    std::atomic<int64_t> endFrame{std::numeric_limits<int64_t>::max()}; // loader: timeline end (Once mode)
    std::atomic<bool> failed{false};           // loader: the file could not be read; the voice plays silence

    float* frameAt(int64_t timelineFrame) noexcept {
        return ring.get() + (timelineFrame % capacityFrames) * 2;
    }
};

// Frames of history kept behind the read position for the interpolators.
constexpr int64_t kStreamHistoryFrames = 256;

} // namespace segue::detail
