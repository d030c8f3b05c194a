#pragma once
// Counters of the calls made from inside Engine::render() (see Interpose.cpp), and of the locks taken by
// a control thread inside a WatchLocks scope.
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

// Locks (pthread mutexes, condition-variable and semaphore waits) taken inside a WatchLocks scope.
extern std::atomic<long> g_watchedLocks;
extern thread_local bool t_watchLocks;
struct WatchLocks {
    WatchLocks() { t_watchLocks = true; }
    ~WatchLocks() { t_watchLocks = false; }
    WatchLocks(const WatchLocks&) = delete;
    WatchLocks& operator=(const WatchLocks&) = delete;
};
} // namespace segue::test
