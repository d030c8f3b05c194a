#pragma once
// Pre-rendered loops: a loop stretched to a target tempo and transposed to a target key, offline, with an
// exact length and a click-free seam, cached so that an unchanged loop is never stretched twice.
//
// Aims:
//   - Length: one repetition of a loop of Q quarter notes at T bpm lasts L = Q x 60 x rate / T frames
//     (exactLoopFrames). The rendered buffer holds round(L) frames; repetition k starts at round(k x L), so
//     N repetitions in a row never drift (repetitionStartFrame / repetitionFrames).
//   - Seam: the stretcher sees [tail of loop | loop | head of loop] (wrapped loop audio only), the loop is
//     cut at round(P x ratio) and the rendered continuation past the loop end is crossfaded into the head
//     over kSeamCrossfadeFrames, so playing the buffer in a loop has no click at the wrap.
//   - A loop at its native tempo and key is not processed at all: its frames are copied bit-exact.
//   - Time and pitch are independent (Rubber Band 3.1.2: R2 "fast", R3 "finer", R3 short window "short").
//
// Threads: prepareLoop and LoopCache are [control] or [loader] (they allocate, stretch and may touch the
// disk); one thread at a time per LoopCache. PreparedLoop is immutable once made and may be read from any
// thread. Nothing here runs on the audio thread: register the result with Engine::loadSoundFromMemory.

#include "segue/core/Engine.h"
#include "segue/core/Error.h"
#include "segue/music/MusicClock.h"
#include "segue/music/loops/LoopMetadata.h"

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <vector>

namespace segue::music {

enum class StretchQuality : uint8_t {
    Fast,  // Rubber Band R2 (OptionEngineFaster)
    Finer, // Rubber Band R3 (OptionEngineFiner)
    Short, // R3 with OptionWindowShort: much faster, a little less fine
};

// [any] "fast" | "finer" | "short".
const char* toString(StretchQuality quality) noexcept;
Result<StretchQuality> parseStretchQuality(const std::string& text);

constexpr int64_t kSeamCrossfadeFrames = 512;
constexpr int64_t kSeamContextFrames = 8192; // wrapped loop audio on each side of the loop

// A decoded loop and its metadata. Immutable once loaded.
struct LoopSource {
    LoopMetadata metadata;
    std::shared_ptr<const std::vector<float>> audio; // the loop region only (loopFrames x channels)
    uint64_t contentHash = 0; // FNV-1a 64 of the file's bytes (or the samples), the loop region and the meter
    int channels() const { return metadata.channels; }
    int sampleRate() const { return metadata.sampleRate; }
    int64_t frames() const { return metadata.loopFrames(); }
};

// [control][loader] Decodes `path`, reads its metadata (readLoopMetadata) and keeps the loop region.
Result<LoopSource> loadLoopSource(const std::string& path, const LoopOverrides& overrides = {});
// [any] A source from frames in memory (tests, generated material); the hash covers the samples.
LoopSource makeLoopSource(std::vector<float> interleaved, LoopMetadata metadata);

// How to transpose.
struct Transpose {
    enum class Mode : uint8_t { None, ToKey, Semitones };
    Mode mode = Mode::None;
    int targetNote = 0;     // ToKey: MIDI note of the target key (pitch class used)
    double semitones = 0.0; // Semitones: explicit
    static Transpose none() { return {}; }
    static Transpose toKey(int note) { return {Mode::ToKey, note, 0.0}; }
    static Transpose bySemitones(double s) { return {Mode::Semitones, 0, s}; }
};

// [any] The shift a loop gets for `transpose`: 0 for one-shots and loops without a root note.
double transposeSemitones(const LoopMetadata& metadata, const Transpose& transpose) noexcept;

// [any] Exact frames of one repetition of `quarterNotes` at `bpm` and `sampleRate` (not rounded).
double exactLoopFrames(double quarterNotes, double bpm, int sampleRate) noexcept;
// [any] round(k x exactFrames): where repetition k starts, relative to the first.
int64_t repetitionStartFrame(double exactFrames, int64_t k) noexcept;
// [any] Length of repetition k: round((k+1) L) - round(k L). Their sum over k < N is round(N L).
int64_t repetitionFrames(double exactFrames, int64_t k) noexcept;

struct PreparedLoop {
    std::string name; // source path + settings, for messages and Engine sound names
    int channels = 0;
    int sampleRate = 0;
    // frames x channels, interleaved; plays seamlessly in a loop. Shared with the cache (and with the
    // source for a passthrough), never modified.
    std::shared_ptr<const std::vector<float>> audio;
    int64_t frames = 0;       // round(exactFrames) for loops; the file's frames for one-shots
    double exactFrames = 0.0; // L (see above); == frames for one-shots
    LoopKind kind = LoopKind::Loop;
    int beats = 0;
    int meterNumerator = 4, meterDenominator = 4;
    double sourceBpm = 0.0;
    double targetBpm = 0.0;
    double timeRatio = 1.0;      // output frames / input frames (frames / source loop frames)
    double semitones = 0.0;      // applied pitch shift
    std::optional<int> rootNote; // after transposition
    StretchQuality quality = StretchQuality::Fast;
    bool passthrough = false;  // the source's own frames: native tempo and key, or a one-shot
    bool fromCache = false;    // this request found its audio in the cache
    bool followsTempo = false; // prepareLoopAlongTempo: one sound along a tempo map, not a loop

    int64_t repetitionStartFrame(int64_t k) const { return music::repetitionStartFrame(exactFrames, k); }
    int64_t repetitionFrames(int64_t k) const { return music::repetitionFrames(exactFrames, k); }
};

// Cache of prepared loops, in memory and optionally on disk. Keyed by the source's content hash, the
// integer frame counts that fix the ratio (source loop frames -> output frames), the semitones and the
// quality, so equal requests hit whatever the floating-point tempo they were made from.
class LoopCache {
public:
    struct Stats {
        int64_t memoryHits = 0;
        int64_t diskHits = 0;
        int64_t misses = 0;
        int64_t diskWrites = 0;
        int64_t diskErrors = 0; // unreadable or unwritable cache files (the loop is stretched instead)
    };

    // In memory only; or also in `directory` (created when missing).
    LoopCache() = default;
    explicit LoopCache(std::string directory);

    struct Key {
        uint64_t contentHash = 0;
        int64_t inputFrames = 0;  // source loop frames
        int64_t outputFrames = 0; // rendered loop frames (with inputFrames: the exact ratio)
        double semitones = 0.0;
        StretchQuality quality = StretchQuality::Fast;
        int channels = 0;
        uint64_t tempoHash = 0; // prepareLoopAlongTempo: the tempo map and beat range; 0 = a constant tempo
        auto tie() const {
            return std::tuple(contentHash, inputFrames, outputFrames, semitones, int(quality), channels,
                              tempoHash);
        }
        bool operator<(const Key& other) const { return tie() < other.tie(); }
    };

    // [control][loader] Looks rendered audio up (memory, then disk); null when absent.
    std::shared_ptr<const std::vector<float>> find(const Key& key);
    // [control][loader] Stores rendered audio (memory, and disk when configured).
    void store(const Key& key, std::shared_ptr<const std::vector<float>> audio);
    void clearMemory();
    Stats stats() const;
    const std::string& directory() const { return m_directory; }

private:
    std::string diskPath(const Key& key) const;

    // ---- owned by the calling thread; the mutex makes concurrent use from two loaders safe ----
    mutable std::mutex m_mutex;
    std::string m_directory;
    std::map<Key, std::shared_ptr<const std::vector<float>>> m_entries;
    Stats m_stats;
};

// [control][loader] The loop at `targetBpm`, shifted by `transpose`: passthrough (bit-exact copy) for
// one-shots and for loops at their native tempo and key, else a cache hit, else a stretch (stored in the
// cache). Errors: a target tempo out of kMinLoopBpm..kMaxLoopBpm or not finite, |semitones| > 24.
Result<std::shared_ptr<const PreparedLoop>> prepareLoop(const LoopSource& source, double targetBpm,
                                                        const Transpose& transpose, StretchQuality quality,
                                                        LoopCache& cache);

// Segments per beat of prepareLoopAlongTempo: each is stretched at its own constant ratio, so the map is
// exact at every segment boundary and linear in between (a ramp of 40 bpm over 6 beats then strays at
// most about 60 frames at 44.1 kHz mid-segment); segments of a held tempo are one stretch.
constexpr int kTempoSegmentsPerBeat = 2;

// [control][loader] The loop laid along a tempo map that changes (ramps, steps): repeated from its first
// frame, which sounds at `fromBeat`, to `toBeat`, and stretched so that each of its beats (the loop's
// quarter notes) sounds where `tempo` puts it: output frame of beat b = the frame of b on a MusicClock of
// `tempo` at the loop's rate anchored with frame 0 at `fromBeat` (the rounding rule of MusicClock.h),
// exact at every 1/kTempoSegmentsPerBeat beat. Pitch as for prepareLoop. The
// result is one sound, not a loop: PreparedLoop::frames == the frame of `toBeat`. Cached like prepareLoop
// (the key holds a hash of the tempo map and the beat range). Errors: a tempo outside
// kMinLoopBpm..kMaxLoopBpm anywhere in the range, toBeat <= fromBeat, more than 3600 s of output.
Result<std::shared_ptr<const PreparedLoop>> prepareLoopAlongTempo(const LoopSource& source,
                                                                  const TempoMap& tempo, double fromBeat,
                                                                  double toBeat, const Transpose& transpose,
                                                                  StretchQuality quality, LoopCache& cache);

// [control] Registers a prepared loop with an Engine (Engine::loadSoundFromMemory: a copy of its frames).
// Play it with PlayParams{.loop = LoopMode::Loop}.
Result<SoundHandle> registerPreparedLoop(Engine& engine, const PreparedLoop& loop);

// [any] How many times a Rubber Band stretch has run in this process (offline renders; tests use it to show
// that cache hits and passthrough do no stretching).
int64_t loopStretchCount() noexcept;

} // namespace segue::music
