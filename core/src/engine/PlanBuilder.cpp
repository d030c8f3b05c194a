// The plan builder ([control]): the topology of the bus graph (every bus before the buses it feeds) and
// latency compensation, built into a new immutable RenderPlan that the audio thread picks up with one
// atomic exchange. Building allocates; a failure (out of memory) leaves the engine's published plan and
// its latency lines as they were.
#include "EngineImpl.h"

#include <algorithm>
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

void Engine::Impl::compensateLatency(RenderPlan& next,
                                     std::map<LatencyKey, std::shared_ptr<LatencyLine>>& lines) {
    // Feeders come first in plan order, so a bus's input latency is final when the pass reaches it.
    std::vector<int> inputLatency(graph.buses.size(), 0);
    for (PlanBus& bus : next.order) {
        int64_t out = inputLatency[bus.index];
        for (const std::shared_ptr<Node>& node : bus.inserts)
            out += std::clamp<int64_t>(node->latencyFrames(), 0, maxLatencyFrames);
        bus.inputLatencyFrames = inputLatency[bus.index];
        bus.outputLatencyFrames = int(std::min<int64_t>(out, INT32_MAX / 2));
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
    }
    return false;
}

} // namespace segue
