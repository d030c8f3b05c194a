#pragma once
// Stingers (policy): placed on the current cue's grid/beat/bar/marker, with their pickup before the sync
// point. If the current cue stops being current (its exit, or a scheduled transition) before that sync
// point, the stinger is moved to the boundary frame where the next cue enters. Several plays of one
// stinger may be pending. A trigger is rejected (a StingerRejected event whose `name` is the reason) when
// its sync point is that of a pending play of the same stinger ("pending": it would double it), or
// closer than `cooldown_s` to the sync point of the previous accepted play of the stinger ("cooldown").
//
// Threads: [control] only.
#include "engine/CueTimeline.h"

namespace segue::music::engine {

class Stingers {
public:
    Stingers(const MusicSetup& setup, CueTimeline& cues, MusicEventLog& log);

    // Schedules stinger `index` (of the score; -1 is ignored), triggered at `at`.
    void play(int index, int64_t at);
    // The next frame a scheduled stinger sounds (its StingerPlayed event), and that event.
    int64_t nextFrame() const;
    void played(int64_t frame);

private:
    struct Pending {
        int64_t frame;
        int stinger;
    };
    int64_t syncFrame(const Stinger& s, int64_t at) const;

    const MusicSetup& m_setup;
    CueTimeline& m_cues;
    MusicEventLog& m_log;
    std::vector<int64_t> m_lastSync; // per stinger, -1 = never
    std::vector<Pending> m_pending;
};

} // namespace segue::music::engine
