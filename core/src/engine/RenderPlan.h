#pragma once
// RenderPlan: the immutable topology of the mixer graph, built on the control thread and published with
// one atomic pointer swap. The audio thread only reads it; the control thread frees it once the audio
// thread has handed it back through the retire queue.
//
// Runtime state (bus buffers, gain ramps, meters, mute state) lives in the Engine's bus table, indexed
// by bus slot, so it survives plan swaps.

#include "segue/core/Engine.h"
#include "segue/core/Node.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace segue::detail {

constexpr uint32_t kNoBus = 0xFFFFFFFFu;

struct PlanSend {
    uint32_t target;
    float gainLinear;
    SendTap tap;
};

struct PlanBus {
    uint32_t index;  // bus slot
    uint32_t parent; // kNoBus for master
    std::vector<PlanSend> sends;
    std::vector<std::shared_ptr<Node>> inserts;
};

struct RenderPlan {
    uint64_t generation = 0;
    std::vector<PlanBus> order; // every bus before its parent and before its send targets
    std::vector<uint8_t> inPlan; // by bus slot: 1 when the bus is in `order`
};

} // namespace segue::detail
