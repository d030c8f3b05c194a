#pragma once
// Stingers (policy): placed on the current cue's grid/beat/bar/marker, with their pickup before the sync
// point. If the current cue stops being current (its exit, or a scheduled transition) before that sync
// point, the stinger is moved to the boundary frame where the next cue enters. A trigger within
// `cooldown_s` of the previous sync point of the same stinger is rejected (StingerRejected event).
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
