#pragma once
// The Engine's private state, grouped by owner. Engine.cpp holds the control-thread operations,
// EngineRender.cpp the audio thread's block loop, VoiceRender.cpp one voice's inner loop.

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
#include <map>
#include <memory>
#include <unordered_map>
#include <vector>

namespace segue::detail {

enum class VoiceState : uint8_t { Free, Playing, Stopping };

// One voice slot, audio thread only.
struct VoiceSlot {
    uint32_t id = 0;
    VoiceState state = VoiceState::Free;
    const SoundData* sound = nullptr;
    int32_t streamSlot = -1;
    uint32_t streamGeneration = 0;
    uint32_t busIndex = 0;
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

// One bus slot's runtime state, audio thread only (buffers allocated at creation).
struct BusRuntime {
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
    uint64_t planGeneration = 0;      // plan that last saw this slot: resets state of reused slots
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
    bool destroyed = false;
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

struct VoiceRecord {
    uint32_t soundId = 0;
    int32_t streamSlot = -1;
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
    const Command& top() const noexcept { return items[0]; }
};

struct BlockBusEvent {
    int32_t offset;
    uint32_t busIndex;
    CommandType type; // BusGain, BusMute, BusSolo
    double value;
    int64_t rampFrames;
};

// One latency line's edge: a bus's voice input (target = the bus), its parent edge or one of its sends.
enum class LatencyEdge : uint8_t { VoiceInput, Parent, Send };
struct LatencyKey {
    LatencyEdge edge;
    uint32_t source;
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
    const int physicalVoices; // voiceCapacity + a reserve for voices fading out after being stolen

    // ---- shared between threads ----
    detail::SpscQueue<detail::Command> commands;    // control -> audio
    detail::SpscQueue<EngineEvent> events;          // audio -> control
    detail::SpscQueue<detail::RenderPlan*> retired; // audio -> control
    std::atomic<detail::RenderPlan*> pendingPlan{nullptr};
    std::vector<detail::StreamSlot> streamSlots;
    std::unique_ptr<detail::BusMeterAtomics[]> meters;
    std::atomic<int64_t> renderedFrames{0};
    std::atomic<int> activeVoices{0};
    std::atomic<int> peakVoices{0};
    std::atomic<int64_t> voicesStarted{0}, voicesStolen{0}, voicesRejected{0};
    std::atomic<int64_t> eventsDropped{0}, streamStarvedFrames{0}, planSwaps{0};
    std::atomic<int64_t> faultyNodes{0};
    std::atomic<int64_t> commandsDropped{0}; // control only writes; atomic so stats() is [any]

    // ---- control thread only ----
    std::map<uint32_t, detail::SoundRecord> sounds;
    std::vector<detail::BusRecord> buses; // by slot; slot 0 is master
    std::unordered_map<uint32_t, detail::VoiceRecord> liveVoices;
    std::vector<int> freeStreamSlots;
    std::vector<int> closingStreamSlots;
    std::vector<uint32_t> streamGenerations;
    std::vector<detail::RenderPlan*> unpublished;
    std::vector<EngineEvent> eventBacklog;
    uint32_t nextSoundId = 1;
    uint32_t nextVoiceId = 1;
    uint64_t nextSequence = 1;
    uint64_t nextPlanGeneration = 1;
    int pendingCommandsEstimate = 0;
    // The latency lines of the last published plan, by edge: the next plan takes over those whose edge
    // and delay are unchanged (LatencyLine.h).
    std::map<detail::LatencyKey, std::shared_ptr<detail::LatencyLine>> latencyLines;
    int outputLatencyFrames = 0; // of the last published plan

    // ---- audio thread only ----
    detail::RenderPlan* plan = nullptr;
    std::vector<detail::VoiceSlot> voices;
    std::vector<int> freeVoiceSlots; // stack
    std::vector<int> activeList;     // slots that play, in start order (deterministic mixing order)
    std::vector<int> activeIndex;    // slot -> position in activeList, -1 when free
    std::vector<int> frozenList;     // frozen virtual voices (any order)
    std::vector<int> frozenIndex;    // slot -> position in frozenList, -1 when not frozen
    int64_t nextFrozenDeadline = INT64_MAX;
    uint64_t nextStartOrder = 1;
    bool virtualFullPending = false; // re-decide every voice, frozen ones too, at the next grid point
    int64_t frameCursor = 0;         // first frame of the next block
    int currentBlockFrames = 0;
    detail::VoiceIdMap voiceIds;
    int liveVoiceCount = 0; // Playing voices (Stopping ones fade out on reserve slots)
    int usedSlotCount = 0;
    std::vector<detail::BusRuntime> busState;
    detail::PendingHeap pending;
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
    bool soloDirty = false;
    int64_t meterWindowFrames = 0;
    bool virtualEnabled = false;
    bool virtualDirty = false; // a gain or mute went up: decide again at this frame, not at the next grid
    float virtualThresholdLinear = 0.0f;
    std::vector<int> budgetRanking;         // slots competing for the real-voice budget
    std::vector<double> busAudibilityCache; // by bus slot, at the last virtual-voice grid point
    int64_t virtualFramesThisBlock = 0;
    int virtualCount = 0;
    std::atomic<int> virtualVoicesNow{0};
    std::atomic<int64_t> virtualVoiceFrames{0};
    std::unique_ptr<detail::Loader> loader; // last: its thread starts when everything else exists

    // control helpers (Engine.cpp)
    bool send(detail::Command command);
    void publishPlan();
    // Sets the plan's latencies and latency lines (RenderPlan.h), reusing the last plan's lines.
    void compensateLatency(detail::RenderPlan& next);
    void collectRetired();
    void handleEvent(const EngineEvent& event);
    bool wouldCycle(uint32_t bus, uint32_t newParent,
                    const std::vector<detail::BusRecord::Send>& sends) const;

    // audio helpers (EngineRender.cpp / VoiceRender.cpp)
    void renderBlock(float* out, int frames) noexcept;
    void applyCommand(const detail::Command& command, int64_t blockStart) noexcept;
    void startVoice(const detail::Command& command, int64_t frame) noexcept;
    void endVoice(int slot, EngineEventType why, int64_t frame) noexcept;
    // Ends the voice at `frame`, or starts its fade-out there.
    void stopVoice(int slot, int64_t fadeFrames, FadeCurve curve, int64_t frame) noexcept;
    int stealVoice() noexcept;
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
    double busAudibility(uint32_t bus, int64_t frame) const noexcept;
    double voiceAudibility(const detail::VoiceSlot& voice, int64_t frame) const noexcept;
    void updateVirtualVoices(int64_t frame, bool all) noexcept;
    void freezeVoice(int slot, int64_t frame) noexcept;
    // Brings a frozen voice's state to `frame` and back into activeList; false when it ended by then.
    bool thawVoice(int slot, int64_t frame) noexcept;
    void wakeFrozenVoices(int64_t frame) noexcept;
    void insertActive(int slot) noexcept; // by startOrder
    void removeActive(int slot) noexcept;
    void removeFrozen(int slot) noexcept;
    float* touchBus(uint32_t index, int frames) noexcept;
    void emit(const EngineEvent& event) noexcept;
    void swapPlan() noexcept;
};

} // namespace segue
