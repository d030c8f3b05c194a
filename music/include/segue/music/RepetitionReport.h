#pragma once
// RepetitionReport: simulates a score for hours without audio and measures, per container, how
// repetitive its choices are (`segue music report`). It is how a composer sees repetition before a
// player hears it.
//
// The simulation is the real MusicEngine over a RecordingMusicOutput that keeps nothing, driven by the
// scene's script (or another one), repeated every `periodSeconds` (the script's duration_s, else its last
// action plus 30 s). Only the sound files' headers are read.
//
// Threads: [control].

#include "segue/core/Scene.h"
#include "segue/music/Score.h"

#include <string>
#include <vector>

namespace segue::music {

struct ReportOptions {
    double hours = 10.0;
    uint64_t seed = 0;
    bool seedGiven = false; // else the scene's seed
    std::string eventsPath; // empty: the scene's own script
};

struct ItemReport {
    std::string id; // cue or container id
    double weight = 1.0;
    int64_t plays = 0;
    double share = 0.0;       // plays / all picks of the container
    double targetShare = 0.0; // weight / sum of weights
    int64_t minGapPlays = -1; // -1: played at most once
    double meanGapPlays = 0.0;
    double minGapSeconds = -1.0;
    double meanGapSeconds = 0.0;
    // Plays begun in each simulated hour (index = hour; the last hour may be partial).
    std::vector<int64_t> playsPerHour;
};

struct ContainerReport {
    std::string id;
    std::string mode;
    int avoidLastN = 0;
    int64_t picks = 0;
    std::vector<ItemReport> items;
    double immediateRepeatRate = 0.0;
    double independentRepeatRate = 0.0; // expected with independent draws at the observed shares
    int64_t longestRun = 0;
    int64_t repeated2Grams = 0, repeated3Grams = 0;          // n-grams - distinct n-grams
    double independent2Grams = 0.0, independent3Grams = 0.0; // expected under independent draws
    double entropyBits = 0.0, maxEntropyBits = 0.0;
    double klBits = 0.0;                // KL(observed || target weights)
    double secondsUntilAllHeard = -1.0; // -1: some item never played
    // Repeat gaps of every item, in picks between two plays of it: [g - 1] counts gaps of g for
    // g = 1 .. kGapBins - 1 (1 = an immediate repeat), [kGapBins - 1] every gap >= kGapBins.
    static constexpr int kGapBins = 16;
    std::vector<int64_t> gapHistogram = std::vector<int64_t>(kGapBins, 0);
};

struct RepetitionReport {
    std::string scene;
    double simulatedSeconds = 0.0;
    double wallSeconds = 0.0;
    uint64_t seed = 0;
    int64_t cuesStarted = 0;
    int64_t transitions = 0;
    std::vector<ContainerReport> containers;
};

Result<RepetitionReport> simulateRepetition(const SceneDesc& scene, const ReportOptions& options);

} // namespace segue::music
