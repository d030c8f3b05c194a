#pragma once
// The buses as the control thread describes them (EngineBuses.cpp), and what the plan builder keeps
// between plans (PlanBuilder.cpp): slots with generations, the plans not yet published, the latency lines.

#include "LatencyLine.h"
#include "RenderPlan.h"

#include "segue/core/Engine.h"
#include "segue/core/Node.h"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace segue::detail {

// BusHandle ids: (generation << 16) | (slot + 1).
constexpr uint32_t busHandleId(uint32_t slot, uint32_t generation) noexcept {
    return (generation << 16) | (slot + 1);
}
constexpr uint32_t busSlotOf(uint32_t handleId) noexcept {
    return (handleId & 0xFFFFu) - 1;
}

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
    std::vector<uint32_t> sidechains; // per insert: the BusHandle id of its sidechain source, 0 = none
    bool live = false;                // false: a free slot
    uint32_t generation = 0;          // bumped when the slot is freed
    uint32_t handleId(uint32_t slot) const noexcept { return busHandleId(slot, generation); }
};

// One latency line's edge: a bus's voice input (target = the bus), its parent edge or one of its sends.
enum class LatencyEdge : uint8_t { VoiceInput, Parent, Send, Sidechain };
struct LatencyKey {
    LatencyEdge edge;
    uint32_t source; // BusHandle ids: a reused slot never inherits a line still holding another bus's signal
    uint32_t target;
    SendTap tap;
    int32_t insert = -1; // Sidechain: the insert of `target` that reads it
    auto operator<=>(const LatencyKey&) const = default;
};

// A ducking rule as the control thread holds it (EngineDucking.cpp); buses by BusHandle id, so a rule whose
// bus was destroyed is stale and left out of every plan (and removed by the next edit).
constexpr uint32_t duckRuleId(uint32_t slot, uint32_t generation) noexcept {
    return (generation << 16) | (slot + 1);
}
struct DuckRecord {
    DuckRule rule;
    bool live = false;
    uint32_t generation = 0;
};

struct BusTable {
    std::vector<BusRecord> buses;       // by slot; slot 0 is master
    std::vector<uint32_t> freeBusSlots; // stack of slots whose bus was destroyed
    std::vector<DuckRecord> duckRules;  // by rule slot, at most kMaxDuckRules
    std::vector<RenderPlan*> unpublished;
    uint64_t nextPlanGeneration = 1;
    // The latency lines of the last published plan, by edge: the next plan takes over those whose edge
    // and delay are unchanged (LatencyLine.h).
    std::map<LatencyKey, std::shared_ptr<LatencyLine>> latencyLines;
    int outputLatencyFrames = 0; // of the last published plan
};

} // namespace segue::detail
