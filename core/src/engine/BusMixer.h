#pragma once
// The bus mixer's state, audio thread only (BusMixer.cpp): every bus slot's runtime (buffers, gain and
// mute ramps, solo, meters; it survives plan swaps and is reset when the slot holds another bus), the
// events of the block being rendered, and the scratch buffers of the mix. Sized at creation.

#include "Command.h"
#include "DuckEnvelope.h"
#include "Ramp.h"
#include "RenderPlan.h"

#include "segue/core/EngineConfig.h"
#include "segue/core/Node.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <cstdint>
#include <vector>

namespace segue::detail {

constexpr int kMaxInsertsPerBus = 16;                  // Engine::setInserts refuses longer chains
constexpr int kBlockEventCapacity = 4096;              // bus and insert events one block holds
constexpr int kMaxSendsPerBus = 16;                    // Engine::setSend refuses more
constexpr int kMaxBusChannels = spatial::kMaxSpeakers; // EngineConfig::outputChannels at most (7.1)

// [any] Points out[0, channels) at the channels of a planar buffer (`channels` runs of `stride` floats).
inline void planarChannels(float* base, size_t stride, int channels, float** out) noexcept {
    for (int c = 0; c < channels; ++c)
        out[c] = base + size_t(c) * stride;
}

// One send's level at run time (it survives plan swaps while the send exists).
struct SendRuntime {
    uint32_t targetId = 0; // BusHandle id of the send's target; 0: a free entry
    Ramp gainLinear = Ramp::settled(1.0);
    // Audibility bookkeeping, as for the bus gain: while a ramp runs, the louder target counts.
    double target = 1.0, previousTarget = 1.0;
    int64_t rampEndFrame = 0;
};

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
    SendRuntime sends[kMaxSendsPerBus];
    SendRuntime* send(uint32_t targetId) noexcept {
        for (SendRuntime& s : sends)
            if (s.targetId == targetId && targetId != 0) return &s;
        return nullptr;
    }
    // metering window
    double meterSumSquares = 0.0;
    float meterPeak = 0.0f;
    int64_t meterFrames = 0;
};

enum class BusEventKind : uint8_t { Gain, Mute };
struct BlockBusEvent {
    int32_t offset;
    uint32_t busIndex;
    BusEventKind kind;
    double value;
    int64_t rampFrames;
};

struct BlockSendEvent {
    int32_t offset;
    uint32_t busIndex;
    uint32_t targetId;
    double value;
    int64_t rampFrames;
};

struct BlockNodeEvent {
    uint32_t busIndex;
    int32_t insertIndex;
    NodeEvent event;
};

// A voice starting or ending on a bus inside the block being rendered (for Voices ducking rules).
struct VoiceChange {
    int32_t offset; // in the block
    uint32_t busSlot;
    int32_t delta; // +1 started, -1 ended
};

struct BusMixerState {
    BusMixerState(const EngineConfig& config, int channels, int voiceChangeCapacity);

    std::vector<BusRuntime> busState; // by bus slot
    std::vector<BlockBusEvent> blockBusEvents;
    std::vector<BlockSendEvent> blockSendEvents;
    std::vector<BlockNodeEvent> blockNodeEvents;
    std::vector<NodeEvent> nodeEventScratch;
    std::vector<float> scratchLeft, scratchRight, envelope, window;
    std::vector<float>
        sendEnvelope; // blockFrames: one send's gain (times the bus's mute for a pre-fader send)
    std::vector<float>
        edgeScratch; // channels * blockFrames: a send's signal on its way through a latency line
    int64_t windowFrames = 0;
    std::vector<uint8_t> soloPath, underSolo, soloBelow;
    std::vector<uint32_t> planParent; // by bus slot, from the current plan
    bool anySolo = false;
    int64_t meterWindowFrames = 0;
    // Ducking: each rule slot's envelope (ruleId 0 = none yet), the voices playing on each bus slot at the
    // block's start, the starts and ends inside the block, and the per-frame count scratch.
    struct DuckState {
        uint32_t ruleId = 0;
        DuckEnvelope envelope;
    };
    std::vector<DuckState> ducks; // kMaxDuckRules
    std::vector<int32_t> voicesOnBus;
    std::vector<VoiceChange> voiceChanges; // reserved for every start and end one block can hold
    std::vector<int32_t> voiceDelta;       // blockFrames
    std::vector<float> duckGain;           // blockFrames: the target's combined duck gain
    std::vector<float> sidechainScratch;   // channels * blockFrames: a sidechain on its way through its line
    std::vector<float> silence;            // blockFrames of zeros
    // What an insert's ProcessContext::sidechain points to (channels of them).
    const float* sidechainInputs[kMaxBusChannels] = {};

    // Solo paths of `plan`'s buses from their soloed flags.
    void recomputeSolo(const RenderPlan* plan) noexcept;
    // The gain times mute a bus will have at `frame` (the louder target while a ramp runs).
    double busAudibility(uint32_t bus, int64_t frame) const noexcept;
    // A send's level at `frame` for audibility (the louder target while a ramp runs); `planGain` when the
    // send has no runtime entry yet.
    double sendAudibility(uint32_t bus, uint32_t targetId, float planGain, int64_t frame) noexcept;
    // Makes the runtime sends of bus slot `bus` those of `pb` (new ones at their plan gain).
    void syncSends(const PlanBus& pb, const RenderPlan& plan) noexcept;
};

} // namespace segue::detail
