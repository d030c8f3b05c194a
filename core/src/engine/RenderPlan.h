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
};

struct RenderPlan {
    uint64_t generation = 0;
    std::vector<PlanBus> order;   // every bus before its parent and before its send targets
    std::vector<uint8_t> inPlan;  // by bus slot: 1 when the bus is in `order`
    std::vector<uint32_t> busIds; // by bus slot: the BusHandle id of the bus in it, 0 when none
    int outputLatencyFrames = 0;  // the master's: how late every path reaches the output
};

} // namespace segue::detail
