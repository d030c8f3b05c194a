#pragma once
// The voice pool, audio thread only: the slots, the ids that name them (VoiceIdMap), and the lists a
// block visits. A slot is taken when a start command applies and given back when the voice ends
// (VoiceLifecycle.cpp, the one lifecycle of a voice). activeList holds the slots that play in start order
// (the mixing order); removals leave holes that compactActive() closes in one pass, so ending or freezing
// N voices costs O(N), not O(N^2). frozenList holds the frozen virtual voices (VirtualVoices.cpp).

#include "Ramp.h"
#include "VoiceTable.h"

#include "segue/core/Engine.h"
#include "segue/core/Interpolation.h"

#include <cstdint>
#include <vector>

namespace segue::detail {

struct SoundData;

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
    bool spatial = false; // a 3D voice: its state is SpatialState::voices[slot] (SpatialVoices.cpp)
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

class VoicePool {
public:
    explicit VoicePool(int physicalVoices);

    std::vector<VoiceSlot> voices;
    std::vector<int> freeVoiceSlots; // stack
    std::vector<int> activeList;     // slots that play, in start order (the mixing order); -1 = a hole
    std::vector<int> activeIndex;    // slot -> position in activeList, -1 when not in it
    int activeHoles = 0;             // -1 entries in activeList, closed by compactActive()
    std::vector<int> frozenList;     // frozen virtual voices (any order)
    std::vector<int> frozenIndex;    // slot -> position in frozenList, -1 when not frozen
    std::vector<int> thawScratch, mergeScratch; // bulk thaws (physicalVoices each)
    uint64_t nextStartOrder = 1;
    VoiceIdMap voiceIds;
    int liveVoiceCount = 0; // Playing voices (Stopping ones fade out on reserve slots)

    void insertActive(int slot) noexcept; // by startOrder
    void removeActive(int slot) noexcept; // leaves a hole
    void compactActive() noexcept;
    void removeFrozen(int slot) noexcept; // the slot is no longer frozen
};

} // namespace segue::detail
