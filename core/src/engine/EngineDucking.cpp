// Engine: ducking rules and insert sidechains on the control side ([control]). Both are order edges of the
// render plan: a rule's source bus is processed before its target, a sidechain's source before the bus
// whose insert reads it (PlanBuilder.cpp). An edit that would need a cycle is refused; an accepted one
// publishes a new plan.
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <cmath>

namespace segue {

using namespace detail;

namespace {

std::string numberText(double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%g", v);
    return buffer;
}

} // namespace

std::vector<uint32_t> Engine::Impl::orderTargets(uint32_t i) const {
    std::vector<uint32_t> out;
    for (const DuckRecord& d : graph.duckRules) {
        if (!d.live) continue;
        const int source = busSlot(d.rule.source), target = busSlot(d.rule.target);
        if (source == int(i) && target >= 0) out.push_back(uint32_t(target));
    }
    for (size_t b = 0; b < graph.buses.size(); ++b) {
        if (!graph.buses[b].live) continue;
        for (const uint32_t source : graph.buses[b].sidechains)
            if (source != 0 && busSlot(BusHandle{source}) == int(i)) out.push_back(uint32_t(b));
    }
    return out;
}

bool Engine::Impl::orderWouldCycle(uint32_t from, uint32_t to) const {
    // Is `from` reachable from `to` (through parents, sends and order edges)?
    std::vector<uint32_t> stack{to};
    std::vector<uint8_t> seen(graph.buses.size(), 0);
    while (!stack.empty()) {
        const uint32_t b = stack.back();
        stack.pop_back();
        if (b == from) return true;
        if (seen[b]) continue;
        seen[b] = 1;
        if (graph.buses[b].parent != kNoBus) stack.push_back(graph.buses[b].parent);
        for (const auto& s : graph.buses[b].sends)
            stack.push_back(s.target);
        for (const uint32_t t : orderTargets(b))
            stack.push_back(t);
    }
    return false;
}

Result<void> Engine::setInsertSidechain(BusHandle bus, int insertIndex, BusHandle source) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int b = m.busSlot(bus);
    if (b < 0) return makeError(ErrorCode::NotFound, "setInsertSidechain: unknown bus");
    BusRecord& record = m.graph.buses[size_t(b)];
    if (insertIndex < 0 || size_t(insertIndex) >= record.inserts.size())
        return makeError(ErrorCode::InvalidArgument, "bus " + m.busLabel(uint32_t(b)) + ": no insert " +
                                                         std::to_string(insertIndex) + " (the chain has " +
                                                         std::to_string(record.inserts.size()) + ")");
    const std::string where = "bus " + m.busLabel(uint32_t(b)) + " insert " + std::to_string(insertIndex) +
                              " (" + record.inserts[size_t(insertIndex)]->typeName() + ")";
    uint32_t sourceId = 0;
    if (source.valid()) {
        const int s = m.busSlot(source);
        if (s < 0) return makeError(ErrorCode::NotFound, where + ": unknown sidechain source bus");
        if (record.inserts[size_t(insertIndex)]->sidechainChannels() <= 0)
            return makeError(ErrorCode::InvalidArgument, where + ": takes no sidechain input");
        if (s == b)
            return makeError(ErrorCode::InvalidArgument,
                             where + ": a bus cannot be its own sidechain source");
        if (m.orderWouldCycle(uint32_t(s), uint32_t(b)))
            return makeError(ErrorCode::InvalidArgument,
                             where + ": sidechain from " + m.busLabel(uint32_t(s)) +
                                 " would need a cycle (that bus is fed by " + m.busLabel(uint32_t(b)) +
                                 ", directly or through other buses)");
        sourceId = source.id;
    }
    record.sidechains.resize(record.inserts.size(), 0);
    const uint32_t before = record.sidechains[size_t(insertIndex)];
    record.sidechains[size_t(insertIndex)] = sourceId;
    if (auto published = m.publishPlan(); !published) {
        m.graph.buses[size_t(b)].sidechains[size_t(insertIndex)] = before;
        return std::move(published).error();
    }
    return {};
}

Result<DuckRuleHandle> Engine::addDuckRule(const DuckRule& rule) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int target = m.busSlot(rule.target), source = m.busSlot(rule.source);
    if (target < 0) return makeError(ErrorCode::NotFound, "addDuckRule: unknown target bus");
    if (source < 0) return makeError(ErrorCode::NotFound, "addDuckRule: unknown source bus");
    const std::string where =
        "duck rule " + m.busLabel(uint32_t(target)) + " <- " + m.busLabel(uint32_t(source));
    if (target == source) return makeError(ErrorCode::InvalidArgument, where + ": a bus cannot duck itself");
    if (!(rule.depthDb >= -96.0 && rule.depthDb <= 0.0))
        return makeError(ErrorCode::InvalidArgument,
                         where + ": depth " + numberText(rule.depthDb) + " dB, expected -96 to 0");
    if (rule.trigger == DuckTrigger::Level && !(rule.thresholdDb >= -120.0 && rule.thresholdDb <= 0.0))
        return makeError(ErrorCode::InvalidArgument,
                         where + ": threshold " + numberText(rule.thresholdDb) + " dB, expected -120 to 0");
    const int64_t maxFrames = int64_t(60) * m.config.sampleRate;
    for (const auto& [name, frames] :
         {std::pair{"attack", rule.attackFrames}, std::pair{"hold", rule.holdFrames},
          std::pair{"release", rule.releaseFrames}})
        if (frames < 0 || frames > maxFrames)
            return makeError(ErrorCode::InvalidArgument, where + ": " + name + " " + std::to_string(frames) +
                                                             " frames, expected 0 to " +
                                                             std::to_string(maxFrames) + " (60 s)");
    if (m.orderWouldCycle(uint32_t(source), uint32_t(target)))
        return makeError(ErrorCode::InvalidArgument,
                         where + ": would need a cycle (" + m.busLabel(uint32_t(source)) + " is fed by " +
                             m.busLabel(uint32_t(target)) +
                             ", directly or through other buses, so it cannot be processed first)");
    // Rules whose bus was destroyed give their slot back.
    for (DuckRecord& d : m.graph.duckRules)
        if (d.live && (m.busSlot(d.rule.source) < 0 || m.busSlot(d.rule.target) < 0)) {
            d.live = false;
            d.generation = (d.generation + 1) & 0xFFFFu;
        }
    size_t slot = 0;
    while (slot < m.graph.duckRules.size() && m.graph.duckRules[slot].live)
        ++slot;
    if (slot >= size_t(kMaxDuckRules))
        return makeError(ErrorCode::CapacityExceeded,
                         where + ": at most " + std::to_string(kMaxDuckRules) + " ducking rules");
    if (slot == m.graph.duckRules.size()) m.graph.duckRules.emplace_back();
    DuckRecord& record = m.graph.duckRules[slot];
    record.rule = rule;
    record.live = true;
    if (auto published = m.publishPlan(); !published) {
        m.graph.duckRules[slot].live = false;
        return std::move(published).error();
    }
    return DuckRuleHandle{duckRuleId(uint32_t(slot), record.generation)};
}

Result<void> Engine::removeDuckRule(DuckRuleHandle rule) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const uint32_t slot = (rule.id & 0xFFFFu) - 1;
    if (rule.id == 0 || slot >= m.graph.duckRules.size() || !m.graph.duckRules[slot].live ||
        duckRuleId(slot, m.graph.duckRules[slot].generation) != rule.id)
        return makeError(ErrorCode::NotFound, "removeDuckRule: unknown or removed rule");
    DuckRecord& record = m.graph.duckRules[slot];
    record.live = false;
    record.generation = (record.generation + 1) & 0xFFFFu;
    if (auto published = m.publishPlan(); !published) {
        record.live = true;
        record.generation = (record.generation + 0xFFFFu) & 0xFFFFu;
        return std::move(published).error();
    }
    return {};
}

} // namespace segue
