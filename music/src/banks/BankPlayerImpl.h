#pragma once
// BankPlayer's runtime state, shared by the files that implement it (BankPlayer.cpp: triggers and
// voices; BankState.cpp: the state file). Internal to segue_music. Threads: [control].

#include "segue/music/banks/BankPlayer.h"

#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <queue>
#include <string>
#include <unordered_map>
#include <vector>

namespace segue::music {

constexpr int64_t kForeverFrames = std::numeric_limits<int64_t>::max();

// One selection stream (a bank's, or a bank's on one emitter): the Selector and what the player
// measures and saves of it.
//
// The selector's history is the stream's own (passed as the selector's shared history), so a restore can
// set it directly. A reset timeout clears it like the selector clears its own. The shuffle bag is mirrored
// pick by pick (`bag`), saved, and rebuilt on restore by drawing the missing copies from a full bag.
struct SelectionStream {
    explicit SelectionStream(const BankDesc& desc);
    SelectionStream(const SelectionStream&) = delete;
    SelectionStream& operator=(const SelectionStream&) = delete;
    RepetitionHistory history; // before `selector`, which keeps a pointer to it
    Selector selector;
    std::vector<int64_t> lastPickNumber; // per variation, -1 = never
    int64_t picks = 0;
    int previous = -1;
    std::deque<int> recent; // newest last, capped at recentCapacity (what the state file keeps)
    size_t recentCapacity = 0;
    std::vector<int> copies; // Shuffle: copies of each variation in a full bag
    std::vector<int> bag;    // Shuffle: copies left in the selector's bag
    int64_t lastPickFrame = -1;
    bool restorePending = false; // restored from a state file: rebuild the selector before the next pick
};

struct Spin {
    bool active = false;
    int64_t loopStartFrame = 0;
    int64_t periodFrames = 1;
    int64_t stopFrames = 0;
    VoiceHandle start{}, loop{}, stop{};
    PlayParams params{};
    uint64_t voiceOrder = 0; // the ActiveVoice of the spin
};

struct ScatterRun {
    bool active = false;
    int spawned = 0;
    uint64_t generation = 0;
};

struct BankEmitterState {
    int64_t lastAcceptFrame = std::numeric_limits<int64_t>::min();
    std::unique_ptr<SelectionStream> stream; // BankMemory::PerEmitter
    Spin spin;
    ScatterRun scatter;
};

struct BankRuntime {
    const BankDesc* desc = nullptr;          // the set's, or `driven` once a property was set
    std::unique_ptr<BankDesc> driven;        // a copy whose driven properties (BankProperty) change over time
    std::unique_ptr<SelectionStream> stream; // BankMemory::Global
    int64_t lastAcceptFrame = std::numeric_limits<int64_t>::min();
    std::deque<int64_t> acceptFrames; // rate limit window, oldest first
    int queuedNow = 0;                // rate-limited triggers waiting
    BankStats stats;
    std::unordered_map<uint32_t, BankEmitterState> emitters;
};

struct ActiveVoice {
    VoiceHandle voices[3]{};
    int voiceCount = 0;
    int64_t voiceStartFrames[3]{};
    int bank = -1;
    int group = -1;
    uint32_t emitter = 0;
    int64_t startFrame = 0;
    int64_t endFrame = 0; // exclusive; kForeverFrames while a spin loops
    int priority = 0;
    double gainDb = 0.0;
    uint64_t order = 0; // start order, for ties
    bool spin = false;
};

// A BankProperty change waiting for its frame.
struct PropertyChange {
    int64_t frame = 0;
    int bank = 0;
    BankProperty property = BankProperty::BaseGainDb;
    double value = 0.0;
};

enum class PendingKind : uint8_t { Trigger, Release, ScatterSpawn };

struct Pending {
    int64_t frame = 0;
    uint64_t sequence = 0;
    PendingKind kind = PendingKind::Trigger;
    uint8_t stage = 0; // Trigger: 0 = requested (quantise next), 1 = at its start frame
    bool fromQueue = false;
    int bank = -1;
    uint32_t emitter = 0;
    int64_t requestFrame = 0;
    uint64_t generation = 0; // ScatterSpawn
};

struct PendingLater {
    bool operator()(const Pending& a, const Pending& b) const {
        return a.frame != b.frame ? a.frame > b.frame : a.sequence > b.sequence;
    }
};

struct BankPlayer::Impl {
    std::shared_ptr<const BankSet> set;
    BankOutput* output = nullptr;
    BankPlayerConfig config;
    SeededRandom random;
    std::shared_ptr<const BankClock> clock;
    std::vector<BankRuntime> banks;
    std::vector<ActiveVoice> voices;
    std::priority_queue<Pending, std::vector<Pending>, PendingLater> pending;
    uint64_t nextSequence = 0;
    uint64_t nextVoiceOrder = 1;
    int64_t now = 0;
    int activeSpins = 0;
    int activeScatters = 0;
    std::vector<BankPlay> plays;
    int64_t playsNotLogged = 0;
    int64_t unknownTriggers = 0;
    std::unordered_map<std::string, uint32_t> emitterIds;
    std::vector<std::string> emitterNames;
    std::vector<uint8_t> scratchFlags;
    std::vector<PropertyChange> propertyChanges; // by frame, in arrival order within a frame

    SelectionStream& streamFor(int bank, uint32_t emitter);
    void push(Pending p);
    void handle(const Pending& p);
    void handleTrigger(Pending p);
    void handleRelease(const Pending& p);
    void handleSpawn(const Pending& p);
    bool makeRoom(int bank, int64_t frame);
    int chooseVictim(StealPolicy policy, int bank, int group, int priority, int64_t frame, int exclude) const;
    void steal(int index, int64_t frame);
    void prune(int64_t frame);
    bool playOneShot(int bank, uint32_t emitter, int64_t frame, int64_t requestFrame);
    void startSpin(int bank, uint32_t emitter, int64_t frame, int64_t requestFrame);
    int pick(SelectionStream& stream, int64_t frame);
    void notePick(BankRuntime& runtime, SelectionStream& stream, int index, bool counted);
    void rebuildRestored(SelectionStream& stream, int64_t frame);
    void log(const BankPlay& play);
    int64_t engineFrames(const SoundRef& sound, double pitchSemitones) const;
    double draw(const UniformRange& range);
    void applyPropertyChanges(int64_t throughFrame); // BankProperties.cpp
};

} // namespace segue::music
