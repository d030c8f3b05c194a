#pragma once
// The binaural micro-benchmark, callable from any `segue bench` command (`segue bench binaural`, and
// `segue bench spatial`, which reports it as its binaural rows): cost per voice-frame of BinauralRenderer
// at 1, 64 and 1024 moving voices next to OpenAL Soft's HRTF mode doing the same work, and the accuracy of
// each (BenchBinaural.cpp says exactly what is measured and against what).
//
// Threads: [control], the CLI's thread.

#include "BenchCheck.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace segue::cli {

struct BinauralBenchOptions {
    bool quick = false; // fewer frames, one run, fewer directions: the ctest form
    bool openal = true; // run OpenAL Soft's HRTF mode beside it (when built with OpenAL)
    std::vector<int> voices{1, 64, 1024};
    int filterFrames = 128;
    std::string sofa = "/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa";
};

// [control] Runs the benchmark: prints its tables, records its checks in `checks`, returns every number
// as JSON (null when the SOFA file cannot be loaded: a failed check says why).
nlohmann::json runBinauralBench(const BinauralBenchOptions& options, BenchChecks& checks);

} // namespace segue::cli
