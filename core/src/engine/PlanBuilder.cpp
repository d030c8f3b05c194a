// The plan builder ([control]): the topology of the bus graph (every bus before the buses it feeds) and
// latency compensation, built into a new immutable RenderPlan that the audio thread picks up with one
// atomic exchange. Building allocates; a failure (out of memory) leaves the engine's published plan and
// its latency lines as they were.
#include "EngineImpl.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace segue {

using namespace detail;

Result<void> Engine::Impl::publishPlan() {
    std::unique_ptr<RenderPlan> next;
    std::map<LatencyKey, std::shared_ptr<LatencyLine>> lines;
    try {
        next = std::make_unique<RenderPlan>();
        next->generation = graph.nextPlanGeneration;
        const size_t n = graph.buses.size();
        next->inPlan.assign(n, 0);
        next->busIds.assign(n, 0);
        for (size_t i = 0; i < n; ++i)
            if (graph.buses[i].live) {
                next->inPlan[i] = 1;
                next->busIds[i] = graph.buses[i].handleId(uint32_t(i));
            }
        // Kahn's algorithm: a bus comes before every bus it feeds (its parent and its send targets).
        std::vector<int> feeders(n, 0);
        auto targets = [&](size_t i) {
            std::vector<uint32_t> out;
            if (graph.buses[i].parent != kNoBus) out.push_back(graph.buses[i].parent);
            for (const auto& s : graph.buses[i].sends)
                out.push_back(s.target);
            for (const uint32_t t : orderTargets(uint32_t(i))) // ducks and sidechains it sources
                out.push_back(t);
            return out;
        };
        for (size_t i = 0; i < n; ++i)
            if (graph.buses[i].live)
                for (uint32_t t : targets(i))
                    ++feeders[t];
        std::set<uint32_t> ready;
        for (size_t i = 0; i < n; ++i)
            if (feeders[i] == 0 && graph.buses[i].live) ready.insert(uint32_t(i));
        while (!ready.empty()) {
            const uint32_t i = *ready.begin();
            ready.erase(ready.begin());
            PlanBus bus;
            bus.index = i;
            bus.id = graph.buses[i].handleId(i);
            bus.parent = graph.buses[i].parent;
            bus.initialGainLinear = dbToLinear(graph.buses[i].gainDb);
            bus.initialMuted = graph.buses[i].muted;
            for (const auto& s : graph.buses[i].sends)
                bus.sends.push_back({s.target, float(dbToLinear(s.gainDb)), s.tap, nullptr});
            bus.inserts = graph.buses[i].inserts;
            next->order.push_back(std::move(bus));
            for (uint32_t t : targets(i))
                if (--feeders[t] == 0) ready.insert(t);
        }
        assert(next->order.size() == size_t(std::count(next->inPlan.begin(), next->inPlan.end(), 1)) &&
               "cycles are rejected before publishing");
        planDucksAndSidechains(*next);
        compensateLatency(*next, lines);
    } catch (const std::bad_alloc&) {
        return makeError(ErrorCode::CapacityExceeded, "out of memory building the render block.plan");
    }
    // Nothing below allocates or throws: the edit is committed from here on.
    ++graph.nextPlanGeneration;
    graph.latencyLines = std::move(lines);
    graph.outputLatencyFrames = next->outputLatencyFrames;
    RenderPlan* previous = pendingPlan.exchange(next.release(), std::memory_order_acq_rel);
    delete previous; // never seen by the audio thread
    collectRetired();
    return {};
}

void Engine::Impl::planDucksAndSidechains(RenderPlan& next) {
    const size_t n = graph.buses.size();
    std::vector<int> position(n, -1); // index in next.order by bus slot
    for (size_t k = 0; k < next.order.size(); ++k)
        position[next.order[k].index] = int(k);
    const auto inPlan = [&](uint32_t handleId) {
        const int slot = busSlot(BusHandle{handleId});
        return slot >= 0 && position[size_t(slot)] >= 0 ? slot : -1;
    };
    for (size_t r = 0; r < graph.duckRules.size(); ++r) {
        const DuckRecord& record = graph.duckRules[r];
        if (!record.live) continue;
        const int source = inPlan(record.rule.source.id), target = inPlan(record.rule.target.id);
        if (source < 0 || target < 0) continue; // a bus of the rule is gone: the rule is stale
        const DuckRule& rule = record.rule;
        PlanDuck duck{uint32_t(r),
                      duckRuleId(uint32_t(r), record.generation),
                      uint32_t(source),
                      uint32_t(target),
                      rule.trigger,
                      std::pow(10.0, rule.thresholdDb / 20.0),
                      rule.depthDb,
                      rule.attackFrames,
                      rule.holdFrames,
                      rule.releaseFrames,
                      {}};
        if (rule.trigger == DuckTrigger::Voices) {
            // The source and every bus whose parent chain reaches it.
            duck.watched.assign(n, 0);
            for (const PlanBus& bus : next.order)
                for (uint32_t b = bus.index, steps = 0; b != kNoBus && steps <= n;
                     b = graph.buses[b].parent, ++steps)
                    if (b == uint32_t(source)) {
                        duck.watched[bus.index] = 1;
                        break;
                    }
        }
        const uint32_t index = uint32_t(next.ducks.size());
        next.order[size_t(position[size_t(source)])].ducksFrom.push_back(index);
        if (rule.trigger == DuckTrigger::Level) next.order[size_t(position[size_t(source)])].listened = true;
        next.order[size_t(position[size_t(target)])].ducksOn.push_back(index);
        next.ducks.push_back(std::move(duck));
        next.duckGainDb.emplace_back(size_t(config.blockFrames), 0.0);
    }
    for (PlanBus& bus : next.order) {
        const std::vector<uint32_t>& sources = graph.buses[bus.index].sidechains;
        for (size_t i = 0; i < sources.size() && i < bus.inserts.size(); ++i) {
            const int source = sources[i] != 0 ? inPlan(sources[i]) : -1;
            if (source < 0) continue;
            PlanBus& from = next.order[size_t(position[size_t(source)])];
            from.listened = true;
            if (from.tap < 0) {
                from.tap = int(next.taps.size());
                next.taps.emplace_back(size_t(config.blockFrames) * size_t(channels), 0.0f);
            }
            bus.sidechains.push_back({int(i), uint32_t(source), uint32_t(from.tap), nullptr});
        }
    }
    next.tapWritten.assign(next.taps.size(), 0);
}

void Engine::Impl::compensateLatency(RenderPlan& next,
                                     std::map<LatencyKey, std::shared_ptr<LatencyLine>>& lines) {
    // Feeders come first in plan order, so a bus's input latency is final when the pass reaches it.
    // A sidechain source comes first too: an insert whose sidechain arrives later than its own input
    // raises its bus's input latency so that the sidechain never needs to be early.
    std::vector<int> inputLatency(graph.buses.size(), 0), outputLatency(graph.buses.size(), 0);
    const auto insertsBefore = [&](const PlanBus& bus, int insert) {
        int64_t sum = 0;
        for (int k = 0; k < insert; ++k)
            sum += std::clamp<int64_t>(bus.inserts[size_t(k)]->latencyFrames(), 0, maxLatencyFrames);
        return sum;
    };
    for (PlanBus& bus : next.order) {
        for (const PlanSidechain& sc : bus.sidechains)
            inputLatency[bus.index] = int(std::max<int64_t>(
                inputLatency[bus.index], int64_t(outputLatency[sc.source]) - insertsBefore(bus, sc.insert)));
        int64_t out = inputLatency[bus.index];
        for (const std::shared_ptr<Node>& node : bus.inserts)
            out += std::clamp<int64_t>(node->latencyFrames(), 0, maxLatencyFrames);
        bus.inputLatencyFrames = inputLatency[bus.index];
        bus.outputLatencyFrames = int(std::min<int64_t>(out, INT32_MAX / 2));
        outputLatency[bus.index] = bus.outputLatencyFrames;
        if (bus.parent != kNoBus)
            inputLatency[bus.parent] = std::max(inputLatency[bus.parent], bus.outputLatencyFrames);
        for (const PlanSend& send : bus.sends)
            inputLatency[send.target] = std::max(inputLatency[send.target], bus.outputLatencyFrames);
    }
    const auto id = [&](uint32_t slot) { return graph.buses[slot].handleId(slot); };
    const auto line = [&](LatencyKey key, int delay) -> std::shared_ptr<LatencyLine> {
        if (delay <= 0) return nullptr;
        auto it = graph.latencyLines.find(key);
        std::shared_ptr<LatencyLine> l = it != graph.latencyLines.end() && it->second->delayFrames() == delay
                                             ? it->second
                                             : std::make_shared<LatencyLine>(delay, channels);
        lines[key] = l;
        return l;
    };
    for (PlanBus& bus : next.order) {
        bus.voiceDelay =
            line({LatencyEdge::VoiceInput, bus.id, bus.id, SendTap::PostFader}, bus.inputLatencyFrames);
        if (bus.parent != kNoBus)
            bus.parentDelay = line({LatencyEdge::Parent, bus.id, id(bus.parent), SendTap::PostFader},
                                   inputLatency[bus.parent] - bus.outputLatencyFrames);
        for (PlanSend& send : bus.sends)
            send.delay = line({LatencyEdge::Send, bus.id, id(send.target), send.tap},
                              inputLatency[send.target] - bus.outputLatencyFrames);
        for (PlanSidechain& sc : bus.sidechains)
            sc.delay = line({LatencyEdge::Sidechain, id(sc.source), bus.id, SendTap::PostFader, sc.insert},
                            int(int64_t(bus.inputLatencyFrames) + insertsBefore(bus, sc.insert) -
                                outputLatency[sc.source]));
        if (bus.parent == kNoBus && bus.index == 0) next.outputLatencyFrames = bus.outputLatencyFrames;
    }
}

void Engine::Impl::collectRetired() {
    RenderPlan* old = nullptr;
    while (retired.pop(old))
        delete old;
}

bool Engine::Impl::wouldCycle(uint32_t bus, uint32_t newParent,
                              const std::vector<BusRecord::Send>& sends) const {
    // Is `bus` reachable from any bus it would feed?
    std::vector<uint32_t> stack;
    if (newParent != kNoBus) stack.push_back(newParent);
    for (const auto& s : sends)
        stack.push_back(s.target);
    std::vector<uint8_t> seen(graph.buses.size(), 0);
    while (!stack.empty()) {
        const uint32_t b = stack.back();
        stack.pop_back();
        if (b == bus) return true;
        if (seen[b]) continue;
        seen[b] = 1;
        if (graph.buses[b].parent != kNoBus) stack.push_back(graph.buses[b].parent);
        for (const auto& s : graph.buses[b].sends)
            stack.push_back(s.target);
        for (const uint32_t t : orderTargets(b)) // ducking and sidechain order edges
            stack.push_back(t);
    }
    return false;
}

} // namespace segue
