#pragma once
// The clock of the benchmarks that report CPU time: the calling thread's CPU seconds, so figures hold on
// a machine shared with other work (wall time is reported beside it where it matters).
#include <time.h>

namespace segue::cli {

// [any] CPU time of the calling thread, in seconds.
inline double threadCpuSeconds() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

} // namespace segue::cli
