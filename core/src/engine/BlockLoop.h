#pragma once
// The block loop's state, audio thread only (EngineRender.cpp): the plan in use, where the next block
// starts, and the commands waiting for their frame.

#include "Command.h"
#include "RenderPlan.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace segue::detail {

// A command waiting on the audio thread for its frame (binary heap ordered by frame, then sequence).
struct PendingHeap {
    std::vector<Command> items;
    size_t size = 0;
    static bool before(const Command& a, const Command& b) noexcept {
        return a.frame != b.frame ? a.frame < b.frame : a.sequence < b.sequence;
    }
    bool full() const noexcept { return size == items.size(); }
    void push(const Command& c) noexcept;
    void pop() noexcept;
    // Removes every item for which `drop` is true (calling it once per item), keeping the heap order.
    template <class F> void removeIf(F&& drop) noexcept;
    const Command& top() const noexcept { return items[0]; }
};

template <class F> void PendingHeap::removeIf(F&& drop) noexcept {
    size_t kept = 0;
    for (size_t i = 0; i < size; ++i)
        if (!drop(items[i])) items[kept++] = items[i];
    const size_t n = kept;
    size = 0;
    for (size_t i = 0; i < n; ++i)
        push(items[i]); // re-heapify in place: items[i] is never overwritten first
}

struct BlockLoop {
    RenderPlan* plan = nullptr;
    int64_t frameCursor = 0; // first frame of the next block
    int currentBlockFrames = 0;
    int64_t segmentCursor = 0; // the frame the block loop is at (commands and wakes apply here)
    PendingHeap pending;
    bool blockEventsFull = false; // no room for a mute's fan-out: the rest of the block's commands wait
    int64_t lateThisBlock = 0;
};

} // namespace segue::detail
