#pragma once
// Bank: the immutable description of a short-cue bank (a scene's "banks" section, docs/banks.md).
//
// Aims:
//   - A bank is a named set of short sounds (variations) for one game event: `reel_stop`, `coin`,
//     `win_small`. Shared and immutable once built; what plays lives in BankPlayer (Bank / BankPlayback
//     split, like Sound / Voice).
//   - Three kinds: one-shot banks (a variation per trigger), multi-part banks (start, loop while active,
//     stop: a slot reel's spin) and scatterers (variations at random intervals, for ambiences).
//   - Every length is in frames at the engine's rate once built (the parser converts seconds), except
//     what is in the sounds' own frames (`SoundRef::frames`).
//
// Threads: [any] once built (read-only).

#include "segue/core/Types.h"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

// Selector.h (the music engine's) names size_t without including <cstddef>.
#include <cstddef>

#include "segue/music/Selector.h"

namespace segue::music {

// A sound of the scene as banks need it: its handle and its length, to know when a voice ends.
struct SoundRef {
    std::string id;
    SoundHandle handle{};
    int64_t frames = 0;     // source frames
    int sampleRate = 48000; // source rate
};

// A uniform range [minValue, maxValue]; equal ends give a constant.
struct UniformRange {
    double minValue = 0.0;
    double maxValue = 0.0;
};

struct BankVariation {
    SoundRef sound;
    double weight = 1.0; // Random: relative weight; Shuffle: copies in the bag
    double gainDb = 0.0; // added to the bank's gain
    int rootNote = -1;   // MIDI note of the sound's pitch; -1 = unpitched (never transposed)
};

enum class BankKind : uint8_t { OneShot, MultiPart, Scatter };
enum class BankMemory : uint8_t { Global, PerEmitter }; // who shares the repetition memory
enum class BankQuantize : uint8_t { None, Beat, Bar, Grid };
enum class BankTranspose : uint8_t { None, ToKey };
enum class RateOverflow : uint8_t { Drop, Queue };

// At most `maxTriggers` accepted triggers in any window of `windowFrames`.
struct RateLimit {
    int maxTriggers = 0; // 0 = no limit
    int64_t windowFrames = 0;
    RateOverflow overflow = RateOverflow::Drop;
    int queueCapacity = 16; // Queue: triggers waiting at once; more are dropped
};

// A multi-part bank's sounds. The loop part repeats until the bank is released on that emitter; the
// stop part then starts at the loop's next wrap (seamless: the loop is stopped on the frame its cycle
// ends). Joins are exact when the source rate times the play ratio divides the engine rate evenly.
struct BankParts {
    SoundRef start; // optional (handle empty = none)
    SoundRef loop;  // required
    SoundRef stop;  // optional
};

// A scatterer: once triggered on an emitter, spawns variations at intervals drawn from
// [minIntervalFrames, maxIntervalFrames]; each interval spawns with probability `density`; it ends after
// `count` spawns (0 = until released).
struct ScatterDesc {
    int64_t minIntervalFrames = 0;
    int64_t maxIntervalFrames = 0;
    double density = 1.0;
    int count = 0;
};

struct BankDesc {
    std::string id;
    BankKind kind = BankKind::OneShot;
    std::vector<BankVariation> variations; // OneShot and Scatter
    BankParts parts;                       // MultiPart
    ScatterDesc scatter;                   // Scatter

    // Selection (the music engine's Selector).
    SelectionMode selection = SelectionMode::Random;
    int avoidLastN = 1;
    int64_t resetTimeoutFrames = -1; // Sequence (and the bag): -1 = never
    BankMemory memory = BankMemory::Global;

    // Per-play variation, all drawn from the player's seeded generator.
    UniformRange pitchSemitones{};
    UniformRange gainDb{};
    UniformRange offsetSeconds{}; // start offset into the sound
    UniformRange pan{};
    double baseGainDb = 0.0;

    // Routing and voices.
    BusHandle bus{};   // empty = master
    std::string busId; // for messages and reports
    int group = -1;    // index into BankSet::groups, or -1
    int maxVoices = 0; // 0 = no limit (multi-part banks: concurrent spins)
    StealPolicy steal = StealPolicy::Oldest;
    int priority = 0;                  // larger survives stealing longer
    int64_t stealFadeFrames = 0;       // fade of a stolen voice
    int64_t cooldownFrames = 0;        // between two accepted triggers of the bank
    int64_t emitterCooldownFrames = 0; // between two accepted triggers of the bank on one emitter
    RateLimit rateLimit{};

    // Musical timing.
    BankQuantize quantize = BankQuantize::None;
    BankTranspose transpose = BankTranspose::None;
};

struct BankGroup {
    std::string id;
    int maxVoices = 0; // 0 = no limit
    StealPolicy steal = StealPolicy::Oldest;
};

// The clock and key banks use when no music engine provides them.
struct BankClockDesc {
    double tempoBpm = 120.0;
    int beatsPerBar = 4;
    int beatUnit = 4;
    double gridBeats = 1.0;
    int64_t anchorFrame = 0; // engine frame of beat 0
    std::string key;         // e.g. "A minor"; empty = no transposition
};

// A trigger or release from the scene's own list ("banks"/"events").
struct BankScriptEvent {
    int64_t frame = 0;
    bool release = false; // false: trigger
    int bank = -1;
    std::string emitter;
    std::string pointer; // for messages
};

struct BankSet {
    int sampleRate = 48000;
    uint64_t seed = 0;
    BankClockDesc clock;
    std::vector<BankGroup> groups;
    std::vector<BankDesc> banks;
    std::vector<BankScriptEvent> events; // sorted by frame, stable
    double scriptDurationSeconds = 0.0;  // length of the event list (for reports that repeat it)

    int findBank(const std::string& id) const;
};

// [any] The pitch class (0 = C .. 11 = B) of a key's tonic, e.g. "A minor" -> 9, "F# major" -> 6,
// "Bb" -> 10, "c min" -> 0: a letter A..G (any case), an optional # or b, then optionally a space and
// one of major, minor, maj, min, m (any case). -1 for anything else ("Cx major", "H", "C majr").
int keyTonicPitchClass(const std::string& key) noexcept;
// [any] Semitones in -6..+5 that move a sound of MIDI `rootNote` to the nearest tonic of `key` (the
// tritone goes down, as for acid loops: smallestInterval); 0 when either is unknown.
int transposeToKeySemitones(int rootNote, const std::string& key) noexcept;

} // namespace segue::music
