#pragma once
// Counters of the calls made from inside Engine::render() (see Interpose.cpp).
#include <atomic>

namespace segue::test {
extern std::atomic<long> g_renderAllocations;
extern std::atomic<long> g_renderFrees;
extern std::atomic<long> g_renderLocks;
extern std::atomic<long> g_renderIo;

struct RenderCallCounts {
    long allocations, frees, locks, io;
    static RenderCallCounts now() {
        return {g_renderAllocations.load(), g_renderFrees.load(), g_renderLocks.load(), g_renderIo.load()};
    }
};
} // namespace segue::test
