#pragma once
// The Engine's private state: shared queues and counters, then one room per concern, each a type of its
// own in its own header and owned by one thread (docs/architecture.md):
//   control side   SoundTable (EngineSounds.cpp: loading, plays waiting for a sound), BusTable
//                  (EngineBuses.cpp: bus slots and their edits; PlanBuilder.cpp: the render plan, its
//                  topology and latency compensation), VoiceRegistry and StreamSlotTable (EngineVoices.cpp:
//                  voice ids, groups, stream slots), ControlChannel (Engine.cpp: backpressure, events),
//                  and the Loader (its own thread; a lock-free hand-off)
//   audio side     BlockLoop (EngineRender.cpp: the plan in use, the block loop, the commands),
//                  VoicePool (VoiceLifecycle.cpp: slots, ids, the one lifecycle of a voice),
//                  VirtualVoiceState (VirtualVoices.cpp), BusMixerState (BusMixer.cpp: automation,
//                  inserts, sends, meters), SpatialState (SpatialVoices.cpp: listeners and 3D voices);
//                  VoiceRender.cpp is one voice's inner loop

#include "BlockLoop.h"
#include "BusMixer.h"
#include "BusTable.h"
#include "Command.h"
#include "Loader.h"
#include "Ramp.h"
#include "RenderPlan.h"
#include "SoundData.h"
#include "SoundTable.h"
#include "SpatialState.h"
#include "SpscQueue.h"
#include "StreamSlot.h"
#include "VirtualVoices.h"
#include "VoicePool.h"
#include "VoiceRegistry.h"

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

__extension__ using Wide = unsigned __int128;

// Pitch ramps update the step on this grid of absolute engine frames, so the result does not depend
// on how frames are split into blocks.
constexpr int64_t kPitchGridFrames = 16;
// Output frames, starting at `pos`, whose position is below `end` (at least 0). `pos` may be negative (a
// 3D voice before its sound arrives) while `end` is INT64_MAX (a stream's unknown end): the difference is
// taken in unsigned arithmetic, where it cannot overflow.
inline int64_t framesBefore(SourcePosition pos, uint64_t step, int64_t end) noexcept {
    if (pos.frame >= end) return 0;
    const Wide distance = (static_cast<Wide>(uint64_t(end) - uint64_t(pos.frame)) << kFixedShift) - pos.frac;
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

struct BusMeterAtomics {
    std::atomic<float> peak{0.0f};
    std::atomic<float> rms{0.0f};
};

// The end of a voice, audio -> control, on a queue with room for every voice id that is alive: a voice
// ends (or is rejected) once, and the control thread never tracks more ids than the queue holds.
struct VoiceEndRecord {
    uint32_t voiceId;
    EngineEventType type; // VoiceEnded or VoiceRejected
    VoiceEndReason reason;
    int64_t frame;
};

// Commands and events on the control side (Engine.cpp): the commands waiting for room in flight, and the
// events read from the audio thread that the caller has not taken yet.
struct ControlChannel {
    std::deque<Command> overflow; // waits for room in flight, in order
    uint64_t nextSequence = 1;
    uint64_t sentCommands = 0; // pushed onto the command queue
    std::vector<EngineEvent> eventBacklog;
    int64_t backlogDropped = 0; // not yet reported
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

    // ---- control thread only: one room each (docs/architecture.md) ----
    detail::SoundTable library;      // sounds and plays waiting for them (EngineSounds.cpp)
    detail::BusTable graph;          // bus slots, plans and latency lines (EngineBuses.cpp, PlanBuilder.cpp)
    detail::VoiceRegistry registry;  // voice ids and groups (EngineVoices.cpp)
    detail::StreamSlotTable streams; // stream slots handed to voices
    detail::ControlChannel channel;  // the command backlog and the event backlog (Engine.cpp)

    // ---- audio thread only: one room each ----
    detail::BlockLoop block;            // the plan in use and the pending commands (EngineRender.cpp)
    detail::VoicePool pool;             // voice slots, ids and lists (VoiceLifecycle.cpp)
    detail::BusMixerState mixer;        // bus runtime state and mix scratch (BusMixer.cpp)
    detail::VirtualVoiceState virtuals; // virtual-voice decisions (VirtualVoices.cpp)
    detail::SpatialState spatial;       // listeners and 3D voices (SpatialVoices.cpp)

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
    // The plan's duck rules, sidechains, taps and their scratch (PlanBuilder.cpp), before latency.
    void planDucksAndSidechains(detail::RenderPlan& next);
    void collectRetired();
    void drainAudioEvents();
    void handleEvent(const EngineEvent& event);
    void handleEnd(const detail::VoiceEndRecord& record);
    void backlog(const EngineEvent& event);
    bool wouldCycle(uint32_t bus, uint32_t newParent,
                    const std::vector<detail::BusRecord::Send>& sends) const;
    // Would an order edge from -> to (a duck rule's source before its target, a sidechain source before
    // the bus reading it) close a cycle with the routing and the other order edges?
    bool orderWouldCycle(uint32_t from, uint32_t to) const;
    // The buses that must come after bus slot `i` only for ordering (ducks and sidechains it sources).
    std::vector<uint32_t> orderTargets(uint32_t i) const;
    // The slot of a live bus handle, or -1 (stale, unknown, or 0).
    int busSlot(BusHandle bus) const noexcept;
    std::string busLabel(uint32_t slot) const;
    // Voices (EngineVoices.cpp, EngineSounds.cpp)
    uint32_t issueVoiceId();
    // The one place a voice is tracked and untracked on the control side (its group and sound counts too).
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
    // This block's level of `send` of `pb`: a constant (`env` null), or per sample in mixer.sendEnvelope
    // (`env` points there, the constant is 1); its events applied and its ramp advanced by `frames`.
    float sendGain(const detail::PlanBus& pb, const detail::PlanSend& send, int frames, float*& env) noexcept;
    // The live slot of a bus handle id in the current plan, or -1.
    int planBusSlot(uint32_t busId) const noexcept;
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
    float* touchBus(uint32_t index, int frames) noexcept;
    // 3D voices (SpatialVoices.cpp, SpatialMix.cpp), [audio]. A start with a description makes the slot's
    // SpatialVoice live; the render asks prepareSpatial at every chunk (it evaluates at grid points and
    // after commands, may set the step and move the read position by the lag) and how many frames are
    // silence before the sound arrives; mixSpatial pans one chunk into the bus.
    void startSpatial(detail::VoiceSlot& voice, int slot, const Voice3D& desc, int64_t frame) noexcept;
    int64_t prepareSpatial(detail::VoiceSlot& voice, int slot, int64_t now) noexcept; // frames to the grid
    void evaluateSpatial(detail::VoiceSlot& voice, int slot, int64_t now) noexcept;
    int64_t spatialSilence(const detail::VoiceSlot& voice, int slot, uint64_t step) const noexcept;
    void advanceSpatial(int slot, uint64_t step, int64_t frames) noexcept; // after a chunk: the lag
    // Adds one chunk of the voice (scratch, enveloped by env or g) to the bus's channels at `offset`.
    void mixSpatial(detail::VoiceSlot& voice, int slot, int64_t now, float* bus, int offset, int64_t frames,
                    const float* env, float g, bool stereoSource) noexcept;
    void spatialTurnedVirtual(detail::VoiceSlot& voice, int slot) noexcept;
    void spatialBackFromVirtual(int slot, bool restarted) noexcept;
    void applySpatialCommand(const detail::VoiceEmitter& c, int64_t now) noexcept;
    void applySpatialCommand(const detail::VoiceOcclusion& c, int64_t now) noexcept;
    void applySpatialCommand(const detail::ListenerMotion& c, int64_t now) noexcept;
    void applySpatialCommand(const detail::ListenerEnable& c, int64_t now) noexcept;
    void reevaluateSpatialVoices() noexcept; // a listener changed: every 3D voice re-plans at this frame
    // The 3D voice's attenuation at `frame` for audibility (1 for a 2D voice).
    double spatialAudibility(const detail::VoiceSlot& voice, int slot, int64_t frame) const noexcept;
    // Ducking and sidechains (BusDucking.cpp): a voice started (+1) or ended (-1) on a bus at `frame`.
    void noteVoiceChange(uint32_t busSlot, int64_t frame, int32_t delta) noexcept;
    // Runs the envelopes of the rules whose source is `pb` over the block (`post`: its post-fader
    // signal, null when it was silent), into the plan's duckGainDb.
    void runDuckSources(const detail::PlanBus& pb, const float* const* post, int frames) noexcept;
    // The combined duck gain of `pb` per frame into mixer.duckGain; false when it is 1 throughout.
    bool duckGainOf(const detail::PlanBus& pb, int frames) noexcept;
    // Copies `pb`'s post-fader signal to its tap (or marks it silent).
    void writeTap(const detail::PlanBus& pb, const float* const* post, int frames) noexcept;
    // The sidechain of insert `insert` of `pb` for this block, through its line; null when none.
    const float* const* sidechainFor(const detail::PlanBus& pb, int insert, int frames,
                                     bool& silent) noexcept;
    // After the buses: this block's voice starts and ends folded into the per-bus counts.
    void foldVoiceChanges() noexcept;
    bool sidechainLive(const detail::PlanBus& pb) const noexcept;
    void emit(const EngineEvent& event) noexcept;
    void swapPlan() noexcept;
};

} // namespace segue
