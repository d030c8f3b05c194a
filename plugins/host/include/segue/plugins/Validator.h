#pragma once
// The plug-in validator behind `segue plugin validate`: a battery of tests, each run in a child process
// (fork) with a timeout, so a crash or a hang fails that test and not the tool. Seeded and reproducible:
// every test draws from its own generator seeded by (seed, test, plug-in id).
//
// Tests, in order (library-wide first, then per plug-in):
//   load          dlopen(RTLD_NOW) in a clean process (segue-plugin-probe, a program that links nothing
//                 but libc), entry, ABI version, init, factory
//   scan-time     load + list descriptors + unload, in time (limit 250 ms, 100 ms at strictness >= 8)
//   unknown-ids   unknown factory id, unknown plug-in id, descriptor index past the end and unknown
//                 extension ids all give NULL
//   descriptor    fields present, id reverse-domain and unique, kind known, features valid, channel counts
//                 consistent with the kind, plugin->desc is the descriptor
//   params        finite metadata, min < max, default in range, unique ids and names, stepped bounds whole,
//                 enum names unique, value -> text -> value round trip, get_value = default
//   process       silence, noise, impulses and denormal input at 22.05 .. 192 kHz, block sizes 1 .. 8192
//                 drawn per call: no NaN, Inf, subnormal or runaway (> +40 dBFS) output
//   reset         reset() and deactivate/activate give the output of a fresh instance, bit for bit
//                 (at strictness >= 8; within 1e-6 below)
//   determinism   fresh instances, each opened, made, activated and run in a process of its own on memory
//                 filled with another byte (0x00 twice, 0x40, and 0xC0 at strictness >= 5): the heap
//                 (glibc only: M_PERTURB, and the per-thread cache filled by hand) and the stack below
//                 activate() and process(); rendered offline (SEGUE_PROCESS_OFFLINE) with the same input
//                 and MIDI, for the defaults, all parameters at minimum, all at maximum, each alone at its
//                 minimum and at its maximum, and seeded random sets: the renders are bit-identical, else
//                 the plug-in reads memory it never wrote (or, when the two 0x00 runs differ, depends on
//                 time, threads or a random source)
//   midi          random and inconsistent MIDI (note-off without note-on, repeated note-ons, running garbage,
//                 out-of-range data, sustain, all notes off / all sound off): output finite, and silent
//                 after all sound off (instruments)
//   param-fuzz    every automatable parameter changed at audio rate (on every frame), values in and beyond
//                 range: output finite and bounded
//   state         save, load, save gives the same bytes (defaults and random values); garbage, empty and
//                 truncated states are rejected without a crash and leave the instance working
//   realtime      no allocation and no lock inside process() (counted by the interposer of the program
//                 running the validator: `segue` interposes malloc and pthread locks)
//   latency       the declared latency equals the measured delay of an impulse (effects)
//   tail          output below -100 dBFS after the declared tail, and SEGUE_PROCESS_SLEEP soon after
//   blocks        fresh instances render the same seeded material at blocks of 512, 37, random sizes
//                 1..512 and single frames around an onset (48 kHz, max block 512, offline): bursts of noise
//                 (notes for an instrument) with parameter changes at exact frames, each after a silence of
//                 the declared tail + 1 s (2 .. 6 s at most), with no process() call while the plug-in
//                 sleeps and the input stays silent without events (as the engine runs an insert); the
//                 renders are bit-identical (at strictness >= 8; within 1e-5 below), else the output
//                 depends on the split (a sleep or reset before rest, or a block-rate control update)
//
// Threads: [control]; forks, so call it before starting threads.

#include "segue/core/Error.h"

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace segue::plugins {

// Counters of the calls made while t_watching is set on the calling thread. A program that interposes
// malloc / pthread_mutex_lock (tools/segue/commands/PluginInterpose.cpp) increments them and sets
// g_interposed; the validator sets t_watching around process().
namespace rt {
inline thread_local bool t_watching = false;
inline std::atomic<long> g_allocations{0};
inline std::atomic<long> g_locks{0};
inline std::atomic<bool> g_interposed{false};
} // namespace rt

struct ValidateOptions {
    std::string path; // the plug-in library, or "lv2:<URI>": an LV2 plug-in through the bridge
                      // segue-lv2.so (segue/plugins/Lv2Host.h)
    std::string id;   // only this plug-in (empty = every plug-in of the library)
    uint64_t seed = 1;
    int strictness = 5;            // 1 (quick) .. 10 (every rate, longest runs, exact comparisons)
    double timeoutSeconds = 60.0;  // per test
    std::vector<std::string> only; // run only these tests (empty = all)
    std::string probeExecutable;   // segue-plugin-probe; empty = found next to this program
};

struct TestResult {
    std::string plugin; // plug-in id, or the library's file name for library-wide tests
    std::string test;
    bool passed = false;
    std::string reason; // why it failed, or a note when it passed
    double seconds = 0.0;
};

struct ValidateReport {
    std::vector<TestResult> results;
    bool allPassed() const noexcept {
        for (const TestResult& r : results)
            if (!r.passed) return false;
        return !results.empty();
    }
};

// [control] The test names, in order.
const std::vector<std::string>& validatorTests();
// [control] Runs the battery. Fails (Error) only when the options are invalid; a library that does not
// load is a failed `load` test.
Result<ValidateReport> validatePlugins(const ValidateOptions& options);

} // namespace segue::plugins
