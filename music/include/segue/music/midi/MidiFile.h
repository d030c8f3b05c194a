#pragma once
// MidiFile: a Standard MIDI File (SMF) reader, written from the MIDI 1.0 file specification.
//
// Aims:
//   - Formats 0 and 1 (format 2, independent sequences, is refused), metrical (PPQ) division; an SMPTE
//     division (negative high byte) is refused with a message saying so.
//   - Running status, meta events (set tempo, time signature and end of track are kept, the others
//     skipped), sysex (F0 and F7 escapes) skipped. Chunks of unknown type are skipped, as the spec asks.
//   - Hostile input is rejected, never trusted: every length is checked against the bytes that remain,
//     variable-length quantities longer than 4 bytes, data bytes with the top bit set, running status
//     with no status, system messages that do not belong in a file, too many events. The message names
//     the file and the byte offset: "<name>: byte 122: ...".
//   - Channel events of every track are merged in tick order (stable: same tick keeps track, then file
//     order). A note-on with velocity 0 becomes a note-off (0x80, velocity 64 is not invented: 0).
//
// Threads: [any] (pure functions over bytes; loadMidiFile does file I/O, so [control] or [loader]).

#include "segue/core/Error.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::music::midi {

struct MidiFileEvent {
    int64_t tick = 0;
    uint8_t bytes[3] = {0, 0, 0}; // status (0x80..0xEF), data1, data2 (0 for one-byte messages)
    int size = 3;                 // 2 or 3
    int track = 0;
};

struct MidiTempo {
    int64_t tick = 0;
    uint32_t microsPerQuarter = 500000;
};

struct MidiTimeSignature {
    int64_t tick = 0;
    int numerator = 4;
    int denominator = 4; // a power of two (the file stores its log2)
};

struct MidiFile {
    int format = 0;
    int trackCount = 0;
    int ticksPerQuarter = 480;
    std::vector<MidiFileEvent> events; // channel events of all tracks, merged by tick (stable)
    std::vector<MidiTempo> tempi;      // sorted by tick (stable)
    std::vector<MidiTimeSignature> timeSignatures;
    int64_t endTick = 0; // the latest end of track (or last event) of all tracks
};

constexpr size_t kMaxMidiFileBytes = size_t(64) << 20;
constexpr size_t kMaxMidiEvents = 2000000;

// [any] `name` is used in messages only.
Result<MidiFile> parseMidiFile(const uint8_t* data, size_t size, const std::string& name);
// [control] Reads and parses a file (at most kMaxMidiFileBytes).
Result<MidiFile> loadMidiFile(const std::string& path);

} // namespace segue::music::midi
