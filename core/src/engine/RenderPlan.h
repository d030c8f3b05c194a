#pragma once
// RenderPlan: the immutable topology of the mixer graph, built on the control thread and published with
// one atomic pointer swap. The audio thread only reads it; the control thread frees it once the audio
// thread has handed it back through the retire queue.
//
// Runtime state (bus buffers, gain ramps, meters, mute state) lives in the Engine's bus table, indexed
// by bus slot, so it survives plan swaps.
//
// Latency compensation: every path from a voice to the output is delayed to the same total. A bus's
// input latency is the largest output latency among the buses that feed it (0 for voices); its output
// latency adds the latencies its inserts report. Voices playing on a bus are delayed by its input
// latency, and each child-to-parent or send edge by the target's input latency minus the source's output
// latency. Edges that need no delay have no line, so a graph without latency renders exactly as before.

#include "segue/core/Engine.h"
#include "segue/core/Node.h"

#include "LatencyLine.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace segue::detail {

constexpr uint32_t kNoBus = 0xFFFFFFFFu;

struct PlanSend {
    uint32_t target;
    float gainLinear;
    SendTap tap;
    std::shared_ptr<LatencyLine> delay; // null when the edge needs no compensation
};

// A ducking rule in the plan: its envelope state lives in BusMixerState::ducks[slot] (it survives swaps).
struct PlanDuck {
    uint32_t slot;           // rule slot
    uint32_t ruleId;         // DuckRuleHandle id: another id in the slot resets the state
    uint32_t source, target; // bus slots; the source comes first in `order`
    DuckTrigger trigger;
    double thresholdLinear;
    double depthDb;
    int64_t attackFrames, holdFrames, releaseFrames;
    std::vector<uint8_t> watched; // Voices: by bus slot, 1 for the source and every bus below it
};

// An insert's sidechain: the source's post-fader signal from its tap, through a line that aligns it.
struct PlanSidechain {
    int insert;                         // index in the bus's chain
    uint32_t source;                    // bus slot
    uint32_t tap;                       // index in RenderPlan::taps
    std::shared_ptr<LatencyLine> delay; // null when no delay is needed
};

struct PlanBus {
    uint32_t index;  // bus slot
    uint32_t id;     // BusHandle id: when the slot's runtime state belongs to another id, it is reset
    uint32_t parent; // kNoBus for master
    double initialGainLinear = 1.0; // the state a new bus starts in (no command needed, so none can be late)
    bool initialMuted = false;
    std::vector<PlanSend> sends;
    std::vector<std::shared_ptr<Node>> inserts;
    int inputLatencyFrames = 0;               // largest output latency of what feeds it
    int outputLatencyFrames = 0;              // input latency + the inserts' latencies
    std::shared_ptr<LatencyLine> voiceDelay;  // voices' direct input, by inputLatencyFrames
    std::shared_ptr<LatencyLine> parentDelay; // its output into the parent
    std::vector<uint32_t> ducksFrom;          // PlanDuck indices whose source is this bus
    std::vector<uint32_t> ducksOn;            // PlanDuck indices whose target is this bus
    std::vector<PlanSidechain> sidechains;    // of its inserts
    int tap = -1;                             // index in RenderPlan::taps when a sidechain reads this bus
    bool listened = false; // a sidechain or a Level ducking rule reads its post-fader signal (virtual voices)
};

struct RenderPlan {
    uint64_t generation = 0;
    std::vector<PlanBus> order;   // every bus before its parent and before its send targets
    std::vector<uint8_t> inPlan;  // by bus slot: 1 when the bus is in `order`
    std::vector<uint32_t> busIds; // by bus slot: the BusHandle id of the bus in it, 0 when none
    int outputLatencyFrames = 0;  // the master's: how late every path reaches the output
    std::vector<PlanDuck> ducks;
    // Scratch the audio thread writes while this plan is in use (allocated here, on the control thread):
    // each duck's gain in dB per frame of the block, and each tapped bus's post-fader signal.
    std::vector<std::vector<double>> duckGainDb;
    std::vector<std::vector<float>> taps; // channels * blockFrames, planar
    std::vector<uint8_t> tapWritten;      // this block
};

} // namespace segue::detail
