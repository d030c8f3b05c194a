#pragma once
// Transitions: leaving the governing cue for another one by the best-matching rule (source cue >
// category > any, then the destination likewise): the exit sync point, the fade-out of what is left,
// the entry (entry marker with its pickup, same beat, a named marker, the last exit position) and its
// fade-in, and a bridge cue played between the two. A stop is a transition to silence.
//
// Threads: [control] only.
#include "engine/CueTimeline.h"

namespace segue::music::engine {

class Transitions {
public:
    Transitions(const MusicSetup& setup, CueTimeline& cues, MidiPlayer& midi, MusicEventLog& log);

    // Moves the music to cue `destination`, decided at `at`.
    void transition(int64_t at, int destination);
    // Stops the music (`sync` on the governing cue, then `fade`); returns the frame the fades end.
    int64_t stop(const MusicFade& fade, ExitSync sync, int64_t at);

private:
    const TransitionRule* findRule(int fromCue, int toCue) const;
    void startFresh(int cue, int64_t at);
    // The beat of `destination` the rule enters at (SameBeat is resolved at the sync point later).
    double entryBeat(const TransitionRule& rule, int destination) const;
    // Fades or cuts `from` at `sync` and remembers where it was left.
    void leave(CueInstance& from, const TransitionRule& rule, int64_t sync, int64_t at);
    void enqueue(CueInstance next, const TransitionRule& rule, int entering, int destination, int64_t at);

    const MusicSetup& m_setup;
    CueTimeline& m_cues;
    MidiPlayer& m_midi;
    MusicEventLog& m_log;
    std::vector<double> m_lastExitBeat; // per cue, -1 = none
};

} // namespace segue::music::engine
