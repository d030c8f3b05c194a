#pragma once
// MidiClip: the MIDI part of a cue stem, in the cue's beats (beat 0 = the entry marker, negative in the
// pickup), ready for the music engine to place on its clock.
//
// Aims:
//   - Positions are beats, never frames: the engine converts each one through the playing cue's clock
//     (closed form over the tempo map), so nothing accumulates.
//   - Built from a Standard MIDI File (tick 0 = the start of the file = beat -pickup, like an audio file)
//     or from notes written in the scene. Notes become a note-on and a note-off; events at the same beat
//     keep their order, note-offs of the clip first (so a repeated note re-strikes instead of hanging).
//
// Threads: [any] once built (read-only, shared by every playback).

#include "segue/music/MusicClock.h"
#include "segue/music/midi/MidiFile.h"

#include <cstdint>
#include <vector>

namespace segue::music::midi {

struct MidiClipEvent {
    double beat = 0.0;
    uint8_t bytes[3] = {0, 0, 0}; // a MIDI 1.0 channel message
};

struct MidiClip {
    std::vector<MidiClipEvent> events; // sorted by beat (stable)
    double endBeat = 0.0;              // where the clip ends (its last event, or the file's end of track)

    // [any] Sorts the events by beat (note-offs before other events at the same beat) and sets endBeat
    // to at least the last event.
    void finish();
};

// [any] The channel events of `file`, in beats of the meter's beat unit (`beatUnit` 4 = quarter notes,
// 8 = eighths ...), shifted by `shiftBeats` (-pickup).
MidiClip clipFromFile(const MidiFile& file, int beatUnit, double shiftBeats);

// [any] The file's tempo changes as a tempo map in the cue's beats (shifted by `shiftBeats`); the tempo in
// effect at beat 0 starts it. Returns false when the file has no tempo event.
bool tempoFromFile(const MidiFile& file, int beatUnit, double shiftBeats, TempoMap& out);

} // namespace segue::music::midi
