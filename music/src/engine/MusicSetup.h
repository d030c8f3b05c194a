#pragma once
// MusicSetup: what the music engine knows after create() and never changes: the score, the config, the
// output, and per cue and stem the sound, bus and instrument insert resolved from the scene.
//
// Threads: [control] only (immutable after build()).
#include "segue/music/MusicEngine.h"

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace segue::music::engine {

inline constexpr int64_t kNever = std::numeric_limits<int64_t>::max();

struct MusicSetup {
    std::shared_ptr<const Score> score;
    MusicEngineConfig config;
    MusicOutput* out = nullptr;
    std::vector<std::vector<MusicSound>> stemSounds; // per cue, per stem
    std::vector<std::vector<BusHandle>> stemBuses;
    std::vector<std::vector<int>> stemInserts; // MIDI stems: the instrument's insert index
    std::vector<BusHandle> stingerBuses;
    std::vector<int64_t>
        pickupFrames;            // per cue, at the engine rate: ceil(exact pickup - 1e-6) (the pickup rule)
    int64_t maxPickupFrames = 0; // the longest pickup of a cue that is not a stinger
    int64_t lookaheadFrames = 0;
    int64_t tickFrames = 480; // how often an intensity ramp updates immediate stems

    // [control] Resolves the score's sounds and buses; an unknown sound is an error naming the cue.
    static Result<MusicSetup> build(std::shared_ptr<const Score> score, const MusicEngineConfig& config,
                                    const std::map<std::string, MusicSound>& sounds,
                                    const std::map<std::string, BusHandle>& buses, MusicOutput& output);

    int rate() const { return config.sampleRate; }
    const Cue& cueAt(int index) const { return score->cues[size_t(index)]; }

    // Non-negative length in frames, measured from `at` (beats and bars follow the clock's tempo there).
    int64_t lengthFrames(const MusicClock& clock, int64_t at, const MusicLength& length) const;
    // Signed offset in frames from `at` (negative lengths count backwards).
    int64_t offsetFrames(const MusicClock& clock, int64_t at, const MusicLength& length) const;
};

} // namespace segue::music::engine
