#pragma once
// StemIntensity: the game's intensity (a value in 0..1 ramped over frames) and what it does to the
// stems of the cues playing: each stem's gain curve is read at the points its `change_at` allows
// (immediately on a tick, on a beat, on a bar line) and sent as a gain ramp to its voice.
//
// Threads: [control] only.
#include "engine/CueInstance.h"
#include "engine/MusicSetup.h"

namespace segue::music::engine {

class StemIntensity {
public:
    StemIntensity(const MusicSetup& setup, MusicStats& stats);

    // The intensity at `frame` (the ramp set last, linear in frames).
    double intensityAt(int64_t frame) const;
    // A new target reached `rampFrames` after `frame`; immediate stems follow on ticks until then.
    void set(double intensity, int64_t rampFrames, int64_t frame);

    // The gain (dB) of `stem` at `intensity`: its curve plus its own gain; -300 for silence.
    static double curveDb(const Stem& stem, double intensity);
    // Sends the new gain of every stem of `inst` that changes on `kind` (at `at`; immediate stems
    // ramp towards the value at `nextAt`).
    void updateStems(CueInstance& inst, StemChange kind, int64_t at, int64_t nextAt);

    // The next tick frame (kNever when no ramp is running) and the one after `frame`.
    int64_t nextTick() const { return m_nextTick; }
    int64_t tickAfter(int64_t frame) const;
    void ticked(int64_t frame);

private:
    void setStemGain(StemVoice& sv, double targetDb, int64_t at, int64_t ramp);

    const MusicSetup& m_setup;
    MusicStats& m_stats;
    double m_from = 0.0, m_to = 0.0;
    int64_t m_start = 0, m_length = 0;
    int64_t m_nextTick = kNever, m_ticksUntil = -1;
};

} // namespace segue::music::engine
