#pragma once
// MusicEventLog: the events the music reports (cue starts, beats, transitions, stingers...) and its
// counters. Events are kept up to the configured capacity until takeEvents(); more are counted and
// dropped. Every event is stamped with the music's bar and beat count at the moment it is emitted.
//
// Threads: [control] only.
#include "segue/music/MusicEngine.h"

#include <cstdint>
#include <vector>

namespace segue::music::engine {

class MusicEventLog {
public:
    explicit MusicEventLog(size_t capacity) : m_capacity(capacity) {}

    void emit(MusicEvent e);
    std::vector<MusicEvent> take();

    // The music's count: bars begun since the music first started, the beat in the bar.
    // Returns false when `frame` is the frame of the beat counted last (a cue taking over on a beat
    // has the same beat again: the count and its events move once per frame).
    bool countBeat(int64_t frame, bool downbeat, double beatInBar);
    int64_t musicBar() const { return m_musicBar; }
    int musicBeat() const { return m_musicBeat; }

    MusicStats stats; // counters every room adds to

private:
    size_t m_capacity;
    std::vector<MusicEvent> m_events;
    int64_t m_musicBar = 0;
    int m_musicBeat = 0;
    int64_t m_lastBeatFrame = -1; // frame of the last beat counted
};

} // namespace segue::music::engine
