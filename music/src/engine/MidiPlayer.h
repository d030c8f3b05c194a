#pragma once
// MidiPlayer: the MIDI stems' playbacks. Each playback keeps a cursor into its clip and sends every message
// when the simulation reaches its frame (the clip's beat through the playing cue's clock, closed form), so
// a transition decided later can still silence what comes after it. A playback ends at its natural end
// (the clip's end, or exit + tail), at the sync point of a transition without a fade (the end of the fade
// with one), or at a stop's fade end: there every note it holds gets its note-off at that exact frame, a
// held sustain pedal is lifted and a bent channel re-centred. No note-on is sent at or after it.
//
// Threads: [control] only.
#include "engine/Stems.h"

#include <array>
#include <cstdint>
#include <vector>

namespace segue::music::engine {

// One pass of a MIDI stem's clip.
struct MidiPlayback {
    uint32_t id = 0;
    int cue = -1;
    int stem = -1;
    const midi::MidiClip* clip = nullptr; // owned by the score
    MusicClock clock;
    BusHandle bus{};
    int insert = 0;
    bool isStinger = false;
    double extraGainDb = 0.0;
    size_t cursor = 0;                    // the next clip event
    int64_t startFrame = 0;               // events before it are skipped
    int64_t stopFrame = 0;                // no note-on at or after it; held notes are released here
    int64_t nextFrame = 0;                // the next event's frame or stopFrame, whichever is first
    std::array<uint8_t, 16 * 128> held{}; // notes on, per channel and key
    uint16_t sustained = 0;               // channels with the sustain pedal down
    uint16_t bent = 0;                    // channels with the pitch bend off centre
};

class MidiPlayer {
public:
    MidiPlayer(const MusicSetup& setup, const StemIntensity& intensity, MusicStats& stats);

    // Starts stem `stem` of cue instance `inst` at `startFrame`; returns the playback's id and its stop
    // frame.
    uint32_t start(const CueInstance& inst, const CueStart& how, int stem, int64_t startFrame,
                   int64_t* stopFrame);
    // Ends playback `id` at `frame` (never later than it would end anyway, never before `now`).
    void stop(uint32_t id, int64_t frame, int64_t now);
    // Ends every playback at `frame`.
    void stopAll(int64_t frame, int64_t now);

    // The frame something is next due (kNever when nothing plays), and everything due at `frame`,
    // playbacks in creation order; finished playbacks are dropped.
    int64_t nextFrame() const;
    void step(int64_t frame);
    bool empty() const { return m_plays.empty(); }

private:
    int64_t eventFrame(const MidiPlayback& pb, size_t i) const;
    void schedule(MidiPlayback& pb) const;
    double gainDb(const MidiPlayback& pb, int64_t frame) const;
    void send(const MidiPlayback& pb, uint8_t status, uint8_t data1, uint8_t data2, int64_t frame);
    void event(MidiPlayback& pb, const midi::MidiClipEvent& e, int64_t frame);
    void release(MidiPlayback& pb);

    const MusicSetup& m_setup;
    const StemIntensity& m_intensity;
    MusicStats& m_stats;
    std::vector<MidiPlayback> m_plays; // in creation order (the order messages at one frame are sent)
    uint32_t m_nextId = 1;
};

} // namespace segue::music::engine
