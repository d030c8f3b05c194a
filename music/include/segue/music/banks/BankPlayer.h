#pragma once
// BankPlayer: plays short-cue banks (Bank.h) through a segue::Engine, on the control thread, above the
// mixer.
//
// Aims:
//   - Frame-exact by construction, like the music engine: triggers are processed in frame order, and
//     every Engine command carries its target frame (play with startFrame, stop with a fade at a frame),
//     so where a sound lands depends only on the triggers, the banks and the seed, never on when
//     dispatch() is called or on the block size.
//   - A trigger goes through two stages. At its request frame it is quantised (the next beat, bar or
//     grid line of the BankClock) and re-queued at that frame. At its start frame the cooldowns (per
//     bank, per emitter), the rate limit (drop, or queue until the window allows it) and the voice
//     limits (per bank, per group; steal the oldest, the quietest or the lowest priority voice, or reject)
//     decide whether it plays; then the bank's Selector picks a variation. Decisions happen at the start
//     frame, so a limit holds on every frame.
//   - Voices are tracked from their known lengths (one-shots end when their sound ends; spins when their
//     stop part ends), so limits need no round trip through engine events and the same code runs in a
//     simulation (NullBankOutput) for reports of hours.
//   - Deterministic: one SeededRandom per player, seeded from the scene (pitch, gain, offset, pan,
//     selection and scatter intervals all draw from it, in a fixed order).
//   - Repetition memory (the Selector's history, bag and sequence position) per bank or per emitter; it
//     is saved to a small versioned JSON state file and restored so it lasts across sessions.
//
// Threads: [control] only. The Engine the output drives does the audio.

#include "segue/core/Engine.h"
#include "segue/core/Error.h"
#include "segue/music/banks/Bank.h"
#include "segue/music/banks/BankClock.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace segue::music {

// Where the player's commands go.
class BankOutput {
public:
    virtual ~BankOutput() = default;
    // [control]
    virtual VoiceHandle play(SoundHandle sound, const PlayParams& params) = 0;
    virtual void stop(VoiceHandle voice, const Fade& fadeOut, int64_t atFrame) = 0;
};

class EngineBankOutput final : public BankOutput {
public:
    explicit EngineBankOutput(Engine& engine) : m_engine(engine) {}
    VoiceHandle play(SoundHandle sound, const PlayParams& params) override {
        return m_engine.play(sound, params);
    }
    void stop(VoiceHandle voice, const Fade& fadeOut, int64_t atFrame) override {
        m_engine.stop(voice, fadeOut, atFrame);
    }

private:
    Engine& m_engine;
};

// Nothing plays (simulations, reports, tests); handles are fresh ids.
class NullBankOutput final : public BankOutput {
public:
    VoiceHandle play(SoundHandle, const PlayParams&) override { return VoiceHandle{m_next++}; }
    void stop(VoiceHandle, const Fade&, int64_t) override { ++stops; }
    int64_t stops = 0;

private:
    uint32_t m_next = 1;
};

// A bank property a game parameter may drive (docs/parameters.md#music-and-bank-targets), as it is named in
// scene files: each replaces what the bank's own description says, from a frame on.
enum class BankProperty : uint8_t {
    PitchRangeSemitones, // "pitch_range_semitones": pitch drawn from centre +- value (centre of
                         // pitch_semitones)
    GainRangeDb,         // "gain_range_db": gain drawn from centre +- value (centre of gain_db)
    BaseGainDb,          // "base_gain_db"
    RateLimitMax,        // "rate_limit_max": triggers per rate-limit window (rounded; the bank needs one)
};
// [any] The name of a property in scene files, and the property of a name (false: no such property).
const char* toString(BankProperty property) noexcept;
bool parseBankProperty(const std::string& name, BankProperty& out) noexcept;
// [any] The values a property takes: low .. high.
void bankPropertyRange(BankProperty property, double& low, double& high) noexcept;

enum class BankPart : int8_t { OneShot = -1, Start = 0, Loop = 1, Stop = 2 };

// One sound the player started.
struct BankPlay {
    int bank = -1;
    uint32_t emitter = 0;
    int variation = -1; // index into BankDesc::variations; -1 for parts
    BankPart part = BankPart::OneShot;
    int64_t requestFrame = 0; // the trigger's frame
    int64_t startFrame = 0;
    int64_t endFrame = 0; // exclusive; INT64_MAX for a loop still running when logged
    double pitchSemitones = 0.0;
    double gainDb = 0.0;
    double pan = 0.0;
    int64_t offsetFrames = 0;
    VoiceHandle voice{};
};

struct BankStats {
    int64_t triggers = 0;        // trigger() calls
    int64_t plays = 0;           // one-shots and spins started
    int64_t droppedCooldown = 0; // within a bank or emitter cooldown
    int64_t droppedRate = 0;     // over the rate limit (Drop, or the queue was full)
    int64_t queued = 0;          // delayed by the rate limit (Queue)
    int64_t rejected = 0;        // no voice could be stolen
    int64_t stolen = 0;          // voices of this bank taken for others
    int64_t ignored = 0;         // a spin or scatterer already running, a release with nothing to release
    int peakVoices = 0;          // most voices of the bank at once (by the player's count)
    // Repetition, per selection stream (one per bank, or per emitter):
    int64_t picks = 0;
    int64_t immediateRepeats = 0; // a pick equal to the previous pick of its stream
    int64_t minGap = -1;          // least picks between two picks of one variation in a stream; -1 = none
    std::vector<int64_t> playsPerVariation;
};

struct BankPlayerConfig {
    bool recordPlays = true;          // keep BankPlay records (off for long simulations)
    size_t playLogCapacity = 1 << 20; // records kept; more are counted in playsNotLogged
};

class BankPlayer {
public:
    // [control] `set` holds resolved sounds and buses (parseBanks does it for scenes).
    static Result<std::unique_ptr<BankPlayer>> create(std::shared_ptr<const BankSet> set, BankOutput& output,
                                                      const BankPlayerConfig& config = {});
    ~BankPlayer();
    BankPlayer(const BankPlayer&) = delete;
    BankPlayer& operator=(const BankPlayer&) = delete;

    // ---- game API [control]. atFrame -1 (or any frame before now()) = now(). -----------------------
    // One-shot: plays a variation. Multi-part: starts the spin on the emitter. Scatter: starts it.
    // Unknown bank ids are ignored (counted in unknownTriggers()).
    void trigger(const std::string& bank, const std::string& emitter, int64_t atFrame = -1);
    void trigger(int bank, uint32_t emitter, int64_t atFrame = -1);
    // Multi-part: the stop part at the loop's next wrap. Scatter: no more spawns. One-shot: nothing.
    void release(const std::string& bank, const std::string& emitter, int64_t atFrame = -1);
    void release(int bank, uint32_t emitter, int64_t atFrame = -1);
    // The id of an emitter name (made on first use).
    uint32_t emitter(const std::string& name);
    int findBank(const std::string& id) const;

    // [control] From `atFrame` on (clamped to now()), bank `bank`'s `property` is `value` (clamped to its
    // range): a trigger decided at a frame uses the values set for that frame or before. Changes must
    // arrive before the dispatch() that reaches their frame (a game parameter's targets do).
    void setBankProperty(int bank, BankProperty property, double value, int64_t atFrame);
    // The value in effect now (after the changes dispatch() has reached).
    double bankProperty(int bank, BankProperty property) const;

    // [control] Processes everything due before `untilFrame` (exclusive), issuing commands with frames.
    void dispatch(int64_t untilFrame);
    // The frame dispatch() last reached.
    int64_t now() const noexcept;
    // Nothing waits, no spin loops and no scatterer runs.
    bool idle() const noexcept;

    // [control] Musical time and key; default: a FixedBankClock of the set's clock description.
    void setClock(std::shared_ptr<const BankClock> clock);
    const BankClock& clock() const noexcept;

    // ---- repetition memory across sessions [control] -----------------------------------------------
    // JSON ({"segue_bank_state": 1, ...}): each selection stream's recent picks by bank and emitter.
    std::string saveStateText() const;
    // Replaces the memory of the banks the text names (banks whose variations changed are skipped).
    // Errors name `name` and the place; nothing changes on error.
    Result<void> restoreStateText(const std::string& text, const std::string& name);
    Result<void> saveState(const std::string& path) const;
    Result<void> loadState(const std::string& path);

    // ---- observation [control] ---------------------------------------------------------------------
    const std::vector<BankPlay>& plays() const noexcept;
    void clearPlays();
    // Starts (or stops) keeping BankPlay records, whatever BankPlayerConfig::recordPlays said: the scene's
    // player keeps none until asked (`segue render --log` asks, and clears them block by block).
    void setRecordPlays(bool enabled);
    int64_t playsNotLogged() const noexcept;
    const BankStats& stats(int bank) const;
    int64_t unknownTriggers() const noexcept;
    // Voices of a bank / a group that count against its limit at `frame` (>= now()).
    int activeVoices(int bank, int64_t frame) const;
    int activeGroupVoices(int group, int64_t frame) const;
    const BankSet& set() const noexcept;

    struct Impl;

private:
    explicit BankPlayer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> m_impl;
};

} // namespace segue::music
