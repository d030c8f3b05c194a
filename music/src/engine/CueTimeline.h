#pragma once
// CueTimeline: the cue playing now and the ones queued after it, the voices they issued, and their sync
// points. makeInstance() turns a cue into frame-stamped play commands (pickups before the sync frame,
// fade-ins, tails cut at exit + tail); governing() is the instance a decision taken at a frame acts on.
//
// Threads: [control] only.
#include "engine/EventLog.h"
#include "engine/MidiPlayer.h"

#include <deque>

namespace segue::music::engine {

class CueTimeline {
public:
    CueTimeline(const MusicSetup& setup, const StemIntensity& intensity, MidiPlayer& midi,
                MusicEventLog& log);

    // Schedules `how.cue` so that its beat `startBeat` sounds at `syncFrame`. With `pickup` (and
    // startBeat 0) the audio before the entry marker plays before syncFrame: the files start
    // MusicSetup::pickupFrames before it, from their first sample (the pickup rule). No voice starts before
    // `earliest`; what would have is skipped. `fadeStart`/`fade` shape the start (fade.frames 0 = none).
    CueInstance makeInstance(const CueStart& how);
    static CueInstance silence(int64_t frame);
    // Stops what `inst` issued, at `at`.
    void cancel(CueInstance& inst, int64_t at);
    // Cancels the queued instances that have not started to sound by `at` (with cancelUncommitted);
    // returns the one that will govern the music at `at` (the last kept), or null when nothing plays.
    CueInstance* governing(int64_t at, bool cancelUncommitted);
    // The first sync point of `inst` at or after `from`, clamped to its exit marker (always a sync point).
    int64_t syncFrame(const CueInstance& inst, ExitSync sync, int everyBars, const std::string& marker,
                      int64_t from, int64_t request) const;

    // The first queued instance takes over at `at` (CueEnd, CueStart, TransitionPerformed, Stopped).
    void becomeCurrent(int64_t at);
    // Fades every live voice out from `fadeStart` (a stop).
    void fadeOutLive(int64_t fadeStart, const Fade& fade);
    // Forgets voices that ended before `now`.
    void forgetEnded(int64_t now);

    bool hasCurrent() const { return m_hasCurrent; }
    CueInstance& current() { return m_current; }
    const CueInstance& current() const { return m_current; }
    std::deque<CueInstance>& upcoming() { return m_upcoming; }
    const std::deque<CueInstance>& upcoming() const { return m_upcoming; }
    bool playing() const { return m_hasCurrent || !m_upcoming.empty(); }

private:
    // Where an audio stem's file starts: from its first sample (a whole pickup plays), or at the offset
    // the cue's clock gives `voiceStart` (an entry past beat 0, a start cut by a fade-in or the request).
    enum class StemStart { FirstSample, AtClock };
    bool startAudioStem(CueInstance& inst, const CueStart& how, size_t s, int64_t voiceStart, StemStart from,
                        double intensity);

    const MusicSetup& m_setup;
    const StemIntensity& m_intensity;
    MidiPlayer& m_midi;
    MusicEventLog& m_log;
    bool m_hasCurrent = false;
    CueInstance m_current;
    std::deque<CueInstance> m_upcoming;
    std::vector<LiveVoice> m_live;
};

} // namespace segue::music::engine
