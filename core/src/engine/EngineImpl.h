#pragma once
// The Engine's private state, grouped by the thread that owns it. The rooms (docs/architecture.md):
//   control side   Engine.cpp (creation, housekeeping, backpressure), EngineSounds.cpp (loading and
//                  plays waiting for a sound), EngineBuses.cpp (bus slots and their edits),
//                  EngineVoices.cpp (voice ids, groups and their commands), PlanBuilder.cpp (the
//                  render plan: topology and latency compensation)
//   audio side     EngineRender.cpp (the block loop and the commands), VoiceLifecycle.cpp (the one
//                  lifecycle of a voice: start, steal, stop, end), VirtualVoices.cpp, VoiceRender.cpp
//                  (one voice's inner loop), BusMixer.cpp (automation, inserts, sends, meters)

#include "Command.h"
#include "Loader.h"
#include "Ramp.h"
#include "RenderPlan.h"
#include "SoundData.h"
#include "SpscQueue.h"
#include "StreamSlot.h"
#include "VoiceTable.h"

#include "segue/core/Engine.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace segue::detail {

enum class VoiceState : uint8_t { Free, Playing, Stopping };

// One voice slot, audio thread only.
struct VoiceSlot {
    uint32_t id = 0;
    uint32_t group = 0;
    VoiceState state = VoiceState::Free;
    const SoundData* sound = nullptr;
    int32_t streamSlot = -1;
    uint32_t streamGeneration = 0;
    uint32_t busIndex = 0; // slot
    uint32_t busId = 1;    // the BusHandle id it was started on: a slot that holds another bus ends it
    InterpolationTier tier = InterpolationTier::Cubic;
    LoopMode loop = LoopMode::Once;
    int64_t loopStart = 0, loopEnd = 0; // in-memory: source frames; streams: unrolled by the loader
    SourcePosition position{};
    bool wrapped = false; // has passed the loop end at least once
    uint64_t step = kFixedOne;
    bool stepStale = false; // a pitch ramp moves: recompute the step on the pitch grid
    double baseRatio = 1.0; // pitchRatio * sourceRate / outputRate
    Ramp gainLinear = Ramp::settled(1.0);
    Ramp pan = Ramp::settled(0.0);
    Ramp pitchSemitones = Ramp::settled(0.0);
    int64_t fadeInFrames = 0, fadeInPosition = 0;
    FadeCurve fadeInCurve = FadeCurve::Linear;
    int64_t fadeOutFrames = 0, fadeOutPosition = 0;
    FadeCurve fadeOutCurve = FadeCurve::Linear;
    VoiceEndReason stopReason = VoiceEndReason::Stopped; // what ends it when its fade-out does
    int32_t priority = 0;
    int64_t startedFrame = 0;
    float audibility = 1.0f; // last envelope gain, for StealPolicy::Quietest
    // virtual voices
    bool isVirtual = false;
    bool goingVirtual = false;    // fading out to turn virtual (budget)
    bool virtualByBudget = false; // virtual because of the budget (returns with a fade), not inaudible
    Ramp virtualGain = Ramp::settled(1.0);
    VirtualMode whenVirtual = VirtualMode::KeepTime;
    int64_t startOffsetFrames = 0;
    uint8_t wantReal = 1;    // scratch of updateVirtualVoices
    uint64_t startOrder = 0; // order of starting: the order voices are mixed in
    // A frozen voice is virtual and not visited at all: its state is that of frozenFrame, advanced in
    // closed form when it wakes (at the first grid point after frozenDeadline, or when a command or a
    // re-decision needs it). frozenEndFrame is the exact frame it ends at, or -1.
    bool frozen = false;
    int64_t frozenFrame = 0;
    int64_t frozenDeadline = 0;
    int64_t frozenEndFrame = -1;
};

// Virtual-voice decisions are taken every kVirtualGridFrames absolute frames; a voice pushed out by the
// real-voice budget fades over kVirtualFadeFrames first (and back in when it returns).
constexpr int64_t kVirtualGridFrames = 128;
constexpr int64_t kVirtualFadeFrames = 64;

__extension__ using Wide = unsigned __int128;

// Pitch ramps update the step on this grid of absolute engine frames, so the result does not depend
// on how frames are split into blocks.
constexpr int64_t kPitchGridFrames = 16;
// Output frames, starting at `pos`, whose position is below `end` (at least 0).
inline int64_t framesBefore(SourcePosition pos, uint64_t step, int64_t end) noexcept {
    if (pos.frame >= end) return 0;
    const Wide distance = (static_cast<Wide>(uint64_t(end - pos.frame)) << kFixedShift) - pos.frac;
    const Wide n = (distance + step - 1) / step;
    return n > (Wide)INT32_MAX ? INT32_MAX : int64_t(n);
}

inline SourcePosition advanced(SourcePosition pos, uint64_t step, int64_t frames) noexcept {
    const Wide total = static_cast<Wide>(step) * uint64_t(frames) + pos.frac;
    pos.frame += int64_t(total >> kFixedShift);
    pos.frac = uint32_t(total & 0xFFFFFFFFu);
    return pos;
}

// Streamed voices are limited to this step: their rings hold four blocks at this step (EngineConfig check).
constexpr uint64_t kMaxStreamStep = uint64_t{4} << kFixedShift;

// [audio] The voice's step from its base ratio and its current pitch.
inline uint64_t voiceStep(const VoiceSlot& v) noexcept {
    const double ratio = v.baseRatio * std::exp2(v.pitchSemitones.value() / 12.0);
    const uint64_t maxStep = v.streamSlot >= 0 ? kMaxStreamStep : kMaxStep;
    return std::clamp<uint64_t>(stepFromRatio(ratio), 1, maxStep);
}

// BusHandle ids: (generation << 16) | (slot + 1).
constexpr uint32_t busHandleId(uint32_t slot, uint32_t generation) noexcept {
    return (generation << 16) | (slot + 1);
}
constexpr uint32_t busSlotOf(uint32_t handleId) noexcept {
    return (handleId & 0xFFFFu) - 1;
}

// One bus slot's runtime state, audio thread only (buffers allocated at creation).
struct BusRuntime {
    uint32_t busId = 0;        // the bus this state belongs to; a plan with another id resets it
    bool justReset = false;    // reset by the plan swap in progress (a solo elsewhere silences it)
    std::vector<float> buffer; // channels * blockFrames, planar
    bool touched = false;      // written this block (else its buffer is stale and reads as silence)
    Ramp gainLinear = Ramp::settled(1.0);
    Ramp muteGain = Ramp::settled(1.0); // 0 when muted or silenced by another bus's solo
    bool muted = false;
    bool soloed = false;
    double muteTarget = 1.0; // where muteGain is heading once this block's events are applied
    // Audibility bookkeeping, updated when commands apply (exact frames, so virtual decisions are
    // independent of block size): while a ramp runs, the louder of its old and new target counts.
    double gainTarget = 1.0, gainPreviousTarget = 1.0;
    int64_t gainRampEndFrame = 0;
    double mutePreviousTarget = 1.0;
    int64_t muteRampEndFrame = 0;
    std::vector<uint8_t> insertAwake; // per insert: 0 after it returned Sleep with silent input
    // metering window
    double meterSumSquares = 0.0;
    float meterPeak = 0.0f;
    int64_t meterFrames = 0;
};

// One bus as the control thread describes it.
struct BusRecord {
    std::string name;
    uint32_t parent = kNoBus;
    double gainDb = 0.0;
    bool muted = false;
    struct Send {
        uint32_t target;
        double gainDb;
        SendTap tap;
    };
    std::vector<Send> sends;
    std::vector<std::shared_ptr<Node>> inserts;
    bool live = false;       // false: a free slot
    uint32_t generation = 0; // bumped when the slot is freed
    uint32_t handleId(uint32_t slot) const noexcept { return busHandleId(slot, generation); }
};

struct BusMeterAtomics {
    std::atomic<float> peak{0.0f};
    std::atomic<float> rms{0.0f};
};

struct SoundRecord {
    std::shared_ptr<SoundData> data; // empty while loading
    bool loading = false;
    bool unloadRequested = false;
    int activeVoices = 0;
    std::optional<Error> loadError;
};

// A voice as the control thread knows it, from play() until its end record arrives.
struct VoiceRecord {
    uint32_t soundId = 0;
    int32_t streamSlot = -1;
    uint32_t group = 0;
    bool waiting = false; // its sound is still loading: the play waits in deferredPlays
};

// A play of a sound that is still loading, sent when the sound arrives.
struct DeferredPlay {
    uint32_t voiceId = 0;
    uint32_t soundId = 0;
    uint32_t group = 0;
    PlayParams params;
};

// The end of a voice, audio -> control, on a queue with room for every voice id that is alive: a voice
// ends (or is rejected) once, and the control thread never tracks more ids than the queue holds.
struct VoiceEndRecord {
    uint32_t voiceId;
    EngineEventType type; // VoiceEnded or VoiceRejected
    VoiceEndReason reason;
    int64_t frame;
};

// A command waiting on the audio thread for its frame (binary heap ordered by frame, then sequence).
struct PendingHeap {
    std::vector<Command> items;
    size_t size = 0;
    static bool before(const Command& a, const Command& b) noexcept {
        return a.frame != b.frame ? a.frame < b.frame : a.sequence < b.sequence;
    }
    bool full() const noexcept { return size == items.size(); }
    void push(const Command& c) noexcept;
    void pop() noexcept;
    // Removes every item for which `drop` is true (calling it once per item), keeping the heap order.
    template <class F> void removeIf(F&& drop) noexcept;
    const Command& top() const noexcept { return items[0]; }
};

template <class F> void PendingHeap::removeIf(F&& drop) noexcept {
    size_t kept = 0;
    for (size_t i = 0; i < size; ++i)
        if (!drop(items[i])) items[kept++] = items[i];
    const size_t n = kept;
    size = 0;
    for (size_t i = 0; i < n; ++i)
        push(items[i]); // re-heapify in place: items[i] is never overwritten first
}

enum class BusEventKind : uint8_t { Gain, Mute };
struct BlockBusEvent {
    int32_t offset;
    uint32_t busIndex;
    BusEventKind kind;
    double value;
    int64_t rampFrames;
};

// One latency line's edge: a bus's voice input (target = the bus), its parent edge or one of its sends.
enum class LatencyEdge : uint8_t { VoiceInput, Parent, Send };
struct LatencyKey {
    LatencyEdge edge;
    uint32_t source; // BusHandle ids: a reused slot never inherits a line still holding another bus's signal
    uint32_t target;
    SendTap tap;
    auto operator<=>(const LatencyKey&) const = default;
};

struct BlockNodeEvent {
    uint32_t busIndex;
    int32_t insertIndex;
    NodeEvent event;
};

} // namespace segue::detail

namespace segue {

struct Engine::Impl {
    explicit Impl(const EngineConfig& config);
    ~Impl();

    // ---- immutable after create ----
    const EngineConfig config;
    const int channels;
    const int64_t smoothingFrames;
    const int physicalVoices;  // voiceCapacity + a reserve for voices fading out after being stolen
    const int maxLiveVoiceIds; // physicalVoices + commandQueueCapacity: the room of the end queue
    const int64_t maxLatencyFrames;

    // ---- shared between threads ----
    detail::SpscQueue<detail::Command> commands;       // control -> audio
    detail::SpscQueue<EngineEvent> events;             // audio -> control, informational (may drop)
    detail::SpscQueue<detail::VoiceEndRecord> endings; // audio -> control, never full (see VoiceEndRecord)
    detail::SpscQueue<detail::RenderPlan*> retired;    // audio -> control
    std::atomic<detail::RenderPlan*> pendingPlan{nullptr};
    std::vector<detail::StreamSlot> streamSlots;
    std::unique_ptr<detail::BusMeterAtomics[]> meters;
    std::atomic<int64_t> renderedFrames{0};
    std::atomic<uint64_t> appliedCommands{
        0}; // audio: commands taken off the pending heap (applied or cancelled)
    std::atomic<int> activeVoices{0};
    std::atomic<int> peakVoices{0};
    std::atomic<int64_t> voicesStarted{0}, voicesStolen{0}, voicesRejected{0};
    std::atomic<int64_t> eventsDropped{0}, streamStarvedFrames{0}, planSwaps{0};
    std::atomic<int64_t> faultyNodes{0};
    std::atomic<int64_t> commandsLate{0};
    std::atomic<int64_t> commandsDropped{0},
        commandsDeferred{0}; // control only writes; atomic so stats() is [any]
    std::atomic<int> virtualVoicesNow{0};
    std::atomic<int64_t> virtualVoiceFrames{0};

    // ---- control thread only ----
    // sounds (EngineSounds.cpp)
    std::map<uint32_t, detail::SoundRecord> sounds;
    std::vector<detail::DeferredPlay> deferredPlays; // in play() order
    uint32_t nextSoundId = 1;
    // buses (EngineBuses.cpp, PlanBuilder.cpp)
    std::vector<detail::BusRecord> buses; // by slot; slot 0 is master
    std::vector<uint32_t> freeBusSlots;   // stack of slots whose bus was destroyed
    std::vector<detail::RenderPlan*> unpublished;
    uint64_t nextPlanGeneration = 1;
    // The latency lines of the last published plan, by edge: the next plan takes over those whose edge
    // and delay are unchanged (LatencyLine.h).
    std::map<detail::LatencyKey, std::shared_ptr<detail::LatencyLine>> latencyLines;
    int outputLatencyFrames = 0; // of the last published plan
    // voices (EngineVoices.cpp)
    std::unordered_map<uint32_t, detail::VoiceRecord> liveVoices;
    std::unordered_map<uint32_t, int> groupVoiceCounts; // live voices by group
    uint32_t nextVoiceId = 1;
    uint32_t nextGroupId = 1;
    uint32_t defaultGroup = 0;
    int64_t frameOrigin = 0; // added to explicit command frames (setFrameOrigin)
    // streams
    std::vector<int> freeStreamSlots;
    std::vector<int> closingStreamSlots;
    std::vector<uint32_t> streamGenerations;
    // commands and events (Engine.cpp)
    std::deque<detail::Command> overflow; // waits for room in flight, in order
    uint64_t nextSequence = 1;
    uint64_t sentCommands = 0; // pushed onto `commands`
    std::vector<EngineEvent> eventBacklog;
    int64_t backlogDropped = 0; // not yet reported

    // ---- audio thread only ----
    detail::RenderPlan* plan = nullptr;
    // voice pool (VoiceLifecycle.cpp): slots, the ids that name them, and the lists the block visits
    std::vector<detail::VoiceSlot> voices;
    std::vector<int> freeVoiceSlots; // stack
    std::vector<int> activeList;     // slots that play, in start order (the mixing order); -1 = a hole
    std::vector<int> activeIndex;    // slot -> position in activeList, -1 when not in it
    int activeHoles = 0;             // -1 entries in activeList, closed by compactActive()
    std::vector<int> frozenList;     // frozen virtual voices (any order)
    std::vector<int> frozenIndex;    // slot -> position in frozenList, -1 when not frozen
    std::vector<int> thawScratch, mergeScratch; // bulk thaws (physicalVoices each)
    int64_t nextFrozenDeadline = INT64_MAX;
    uint64_t nextStartOrder = 1;
    bool virtualFullPending = false; // re-decide every voice, frozen ones too, at the next grid point
    detail::VoiceIdMap voiceIds;
    int liveVoiceCount = 0; // Playing voices (Stopping ones fade out on reserve slots)
    // block loop (EngineRender.cpp)
    int64_t frameCursor = 0; // first frame of the next block
    int currentBlockFrames = 0;
    detail::PendingHeap pending;
    bool blockEventsFull = false; // no room for a mute's fan-out: the rest of the block's commands wait
    int64_t lateThisBlock = 0;
    // bus mixer (BusMixer.cpp)
    std::vector<detail::BusRuntime> busState;
    std::vector<detail::BlockBusEvent> blockBusEvents;
    std::vector<detail::BlockNodeEvent> blockNodeEvents;
    std::vector<NodeEvent> nodeEventScratch;
    std::vector<float> scratchLeft, scratchRight, envelope, window;
    std::vector<float>
        edgeScratch; // channels * blockFrames: a send's signal on its way through a latency line
    int64_t windowFrames = 0;
    std::vector<uint8_t> soloPath, underSolo, soloBelow;
    std::vector<uint32_t> planParent; // by bus slot, from the current plan
    bool anySolo = false;
    int64_t meterWindowFrames = 0;
    // virtual voices (VirtualVoices.cpp)
    bool virtualEnabled = false;
    bool virtualDirty = false; // a gain or mute went up: decide again at this frame, not at the next grid
    float virtualThresholdLinear = 0.0f;
    std::vector<int> budgetRanking;         // slots competing for the real-voice budget
    std::vector<double> busAudibilityCache; // by bus slot, at the last virtual-voice grid point
    int64_t virtualFramesThisBlock = 0;
    int virtualCount = 0;
    std::unique_ptr<detail::Loader> loader; // last: its thread starts when everything else exists

    // control helpers
    bool send(detail::Command command); // Engine.cpp: false only when dropped (reported)
    void flushOverflow();
    uint64_t inFlight() const noexcept;
    void reportDropped(int64_t count);
    Result<void> publishPlan(); // PlanBuilder.cpp: builds and publishes; on failure nothing changed
    // Sets the plan's latencies and latency lines (RenderPlan.h), reusing the last plan's lines.
    void compensateLatency(detail::RenderPlan& next,
                           std::map<detail::LatencyKey, std::shared_ptr<detail::LatencyLine>>& lines);
    void collectRetired();
    void drainAudioEvents();
    void handleEvent(const EngineEvent& event);
    void handleEnd(const detail::VoiceEndRecord& record);
    void backlog(const EngineEvent& event);
    bool wouldCycle(uint32_t bus, uint32_t newParent,
                    const std::vector<detail::BusRecord::Send>& sends) const;
    // The slot of a live bus handle, or -1 (stale, unknown, or 0).
    int busSlot(BusHandle bus) const noexcept;
    std::string busLabel(uint32_t slot) const;
    // Voices (EngineVoices.cpp, EngineSounds.cpp)
    uint32_t issueVoiceId();
    void trackVoice(uint32_t id, const detail::VoiceRecord& record);
    void untrackVoice(uint32_t id);
    // Gives back what a live voice held (its sound's count, its stream slot) and forgets it; false when
    // the id is not alive.
    bool releaseVoice(uint32_t id);
    // Stream slots the loader has released go back to the free list.
    void recycleStreamSlots();
    // Builds the start command of a play whose sound is ready and sends it (opening its stream);
    // returns why it could not (NoSlot: no stream slot, Dropped), or None.
    VoiceEndReason startPlay(uint32_t voiceId, uint32_t group, const detail::SoundRecord& sound,
                             const PlayParams& params);
    // Ends a voice on the control side only (it never reached the audio thread).
    void rejectOnControl(uint32_t voiceId, VoiceEndReason reason);
    void pollLoads();
    // Sends (or rejects) the plays waiting for sounds that have arrived; offline, waits for the sounds
    // of plays due before `untilFrame`.
    void resolveDeferredPlays(int64_t untilFrame, bool wait);

    // audio helpers (EngineRender.cpp / VoiceLifecycle.cpp / VoiceRender.cpp / BusMixer.cpp)
    void renderBlock(float* out, int frames) noexcept;
    // Sets blockEventsFull (and applies nothing) when the block has no room for the command's events.
    void applyCommand(const detail::Command& command, int64_t blockStart) noexcept;
    void fanOutMute(int32_t offset, int64_t now) noexcept;
    void startVoice(const detail::StartVoice& start, uint32_t group, int64_t frame) noexcept;
    void endVoice(int slot, VoiceEndReason why, int64_t frame) noexcept;
    void reportEnd(uint32_t voiceId, EngineEventType type, VoiceEndReason why, int64_t frame) noexcept;
    // Ends the voice at `frame`, or starts its fade-out there.
    void stopVoice(int slot, int64_t fadeFrames, FadeCurve curve, int64_t frame,
                   VoiceEndReason why = VoiceEndReason::Stopped) noexcept;
    // Stops every voice (of `group`, or all when group is 0) at `frame`.
    void stopVoices(uint32_t group, int64_t fadeFrames, FadeCurve curve, int64_t frame) noexcept;
    int stealVoice(int64_t frame) noexcept;
    void renderVoices(int64_t segmentStart, int offset, int frames) noexcept;
    // Renders one voice; returns false when the voice ended inside the segment.
    bool renderVoice(detail::VoiceSlot& voice, int slot, int64_t segmentStart, int offset,
                     int frames) noexcept;
    void processBuses(float* out, int frames, int64_t blockStart) noexcept;
    // Adds `frames` of planar `src` times `gain` (and times env[k] when env is not null) into bus
    // `target`, through `delay` when the edge has one.
    void addToBus(uint32_t target, const float* const* src, int frames, float gain, const float* env,
                  detail::LatencyLine* delay) noexcept;
    // A bus that was skipped this block still empties the latency lines of its outgoing edges.
    void flushEdgeDelays(const detail::PlanBus& bus, int frames) noexcept;
    void recomputeSolo() noexcept;
    // The live slot of a bus handle id in the current plan, or -1.
    int planBusSlot(uint32_t busId) const noexcept;
    double busAudibility(uint32_t bus, int64_t frame) const noexcept;
    double voiceAudibility(const detail::VoiceSlot& voice, int64_t frame) const noexcept;
    void updateVirtualVoices(int64_t frame, bool all) noexcept;
    void freezeVoice(int slot, int64_t frame) noexcept; // leaves a hole in activeList
    // Brings a frozen voice's state to `frame` and back into activeList; false when it ended by then.
    bool thawVoice(int slot, int64_t frame) noexcept;
    // Thaws the slots of thawScratch[0, count) at `frame` and merges them into activeList in one pass.
    void thawVoices(int count, int64_t frame) noexcept;
    // Advances a frozen voice's state to `frame` (no list changes); false when it ends by then.
    bool advanceFrozen(int slot, int64_t frame) noexcept;
    void wakeFrozenVoices(int64_t frame) noexcept;
    void insertActive(int slot) noexcept; // by startOrder
    void removeActive(int slot) noexcept; // leaves a hole
    void compactActive() noexcept;
    void removeFrozen(int slot) noexcept;
    float* touchBus(uint32_t index, int frames) noexcept;
    void emit(const EngineEvent& event) noexcept;
    void swapPlan() noexcept;
};

} // namespace segue
