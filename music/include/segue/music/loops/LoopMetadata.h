#pragma once
// Loop metadata of acid-style loops: what a file says about its tempo, meter and key, and what Segue
// derives from it.
//
// Aims:
//   - Read the WAV `acid` chunk (through libsndfile's SFC_GET_LOOP_INFO, plus the raw chunk for the flags
//     libsndfile drops: stretch, disk-based, high octave), the AIFF `basc` chunk and `smpl` loop points
//     (SFC_GET_INSTRUMENT). Overrides (from a scene or the music layer) win over the file.
//   - For a loop, the tempo is derived from beats and length, as ACID does, not taken from the stored
//     tempo: bpm = beats x (4 / meterDenominator) x 60 x sampleRate / loopFrames.
//   - One-shots are never stretched; loops without a root note are never transposed.
//   - A malformed chunk (zero beats, NaN or absurd tempo, beats that do not fit the length, a short chunk)
//     is an Error naming the file and the field.
//
// Threads: everything here is [control] or [loader] (file I/O); nothing runs on the audio thread.

#include "segue/core/Error.h"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace segue::music {

// Tempo limits for loops (quarter notes per minute). Outside them a chunk is called malformed.
constexpr double kMinLoopBpm = 20.0;
constexpr double kMaxLoopBpm = 400.0;
// A stored tempo above this (or NaN, infinite, negative) is absurd whatever the length says.
constexpr double kMaxStoredBpm = 1000.0;

enum class LoopKind : uint8_t {
    Loop,    // stretched to the tempo, transposed when it has a root note
    OneShot, // played as recorded: never stretched, never transposed
};

enum class LoopChunk : uint8_t { None, Acid, Basc };

// The raw acid flags (offset 0 of the 24-byte chunk).
struct AcidFlags {
    bool oneShot = false;     // 0x01
    bool rootNoteSet = false; // 0x02
    bool stretch = false;     // 0x04
    bool diskBased = false;   // 0x08
    bool highOctave = false;  // 0x10
    uint32_t raw = 0;
};

// One loop of a `smpl` chunk, as libsndfile reports it (end exclusive).
struct SampleLoop {
    int64_t startFrame = 0;
    int64_t endFrame = 0;
    int mode = 0; // 0 forward, 1 ping-pong (alternating), 2 backward, as in SF_LOOP_* order
    uint32_t playCount = 0;
};

// What the scene or the music layer may impose on a loop file.
struct LoopOverrides {
    std::optional<LoopKind> kind;
    std::optional<int> beats;
    std::optional<int> meterNumerator;
    std::optional<int> meterDenominator;
    std::optional<int> rootNote;  // MIDI note; only the pitch class matters for key matching
    bool clearRootNote = false;   // treat the loop as unpitched (drums)
    std::optional<int64_t> loopStartFrame;
    std::optional<int64_t> loopEndFrame; // exclusive
};

struct LoopMetadata {
    std::string path;
    int sampleRate = 0;
    int channels = 0;
    int64_t fileFrames = 0;

    LoopChunk chunk = LoopChunk::None;
    AcidFlags flags;                     // acid only
    LoopKind kind = LoopKind::OneShot;   // files without loop metadata are one-shots
    int beats = 0;                       // in meter-denominator units, as ACID counts them
    int meterNumerator = 4;
    int meterDenominator = 4;
    double storedBpm = 0.0;              // the chunk's tempo (acid only; 0 when absent)
    std::optional<int> rootNote;         // MIDI note, high-octave flag applied
    std::vector<SampleLoop> sampleLoops; // `smpl`
    std::optional<int> sampleBaseNote;   // `smpl` MIDI unity note

    // The region that loops: the first forward `smpl` loop, else the whole file (or overridden).
    int64_t loopStartFrame = 0;
    int64_t loopEndFrame = 0;
    int64_t loopFrames() const { return loopEndFrame - loopStartFrame; }

    // Derived from beats and the loop length (0 for one-shots without beats).
    double bpm = 0.0;
    // Quarter notes in the loop: beats x 4 / meterDenominator.
    double quarterNotes() const { return meterDenominator > 0 ? beats * 4.0 / meterDenominator : 0.0; }
    bool hasLoopMetadata() const { return chunk != LoopChunk::None; }
};

// [any] bpm = beats x (4 / denominator) x 60 x sampleRate / frames. 0 when frames or beats are 0.
double deriveLoopBpm(int beats, int meterDenominator, int sampleRate, int64_t frames) noexcept;

// [control][loader] Reads the loop metadata of a WAV or AIFF file (any libsndfile format: files without a
// chunk come back as one-shots with chunk == None), applies `overrides` and validates the result.
Result<LoopMetadata> readLoopMetadata(const std::string& path, const LoopOverrides& overrides = {});

// [any] Checks a loop's fields; the message names `metadata.path` and the field. Called by readLoopMetadata.
Result<void> validateLoopMetadata(const LoopMetadata& metadata);

// ---- keys -----------------------------------------------------------------------------------------

// [any] "C", "c#", "Db", "F#3", "A-1" ... -> MIDI note. Without an octave the note is placed in ACID's
// root octave (MIDI 48..59, "C3".."B3"). Error names the text.
Result<int> parseNoteName(const std::string& text);
// [any] MIDI 57 -> "A3".
std::string noteName(int midiNote);
// [any] The smallest transposition (semitones, -6..+5) that moves pitch class of `fromNote` onto that of
// `toNote`.
int smallestInterval(int fromNote, int toNote) noexcept;

// ---- writing --------------------------------------------------------------------------------------

// What `segue loop tag` writes.
struct AcidTag {
    int beats = 0;
    int meterNumerator = 4;
    int meterDenominator = 4;
    std::optional<int> rootNote; // MIDI; stored as 0x30..0x3B (+ high-octave flag above 59)
    std::optional<double> bpm;   // stored tempo; default: derived from beats and length
    LoopKind kind = LoopKind::Loop;
    bool stretch = true;         // flag 0x04, as ACID sets it for loops
};

// [any] The 24 little-endian bytes of an acid chunk for `tag`, with `bpm` as the stored tempo.
std::vector<uint8_t> encodeAcidChunk(const AcidTag& tag, double bpm);

// [control] Copies `inputPath` to `outputPath` (WAV, same sample format: the audio is copied bit-exact,
// `smpl` instrument data is kept) with an acid chunk for `tag`. Rejects beats that do not fit the length.
Result<LoopMetadata> tagLoopFile(const std::string& inputPath, const std::string& outputPath, const AcidTag& tag);

// [control] Writes interleaved float frames as a WAV (16-bit PCM without dither, 24-bit or float) with an
// acid chunk. Used by `segue stretch` for its output.
enum class LoopSampleFormat : uint8_t { Int16, Int24, Float32 };
Result<void> writeLoopWav(const std::string& outputPath, const float* interleaved, int64_t frames, int channels,
                          int sampleRate, LoopSampleFormat format, const AcidTag& tag);

} // namespace segue::music
