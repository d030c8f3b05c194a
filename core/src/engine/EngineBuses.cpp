// Engine: bus slots and their edits ([control]). A bus lives in a slot; destroying it frees the slot
// and bumps its generation, so the next bus there has a new handle and the old handle is stale. Every
// edit changes the bus records, then publishes a plan; if the plan cannot be built, the records are
// put back and the edit fails as a whole.
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>

namespace segue {

using namespace detail;

int Engine::Impl::busSlot(BusHandle bus) const noexcept {
    if (!bus.valid()) return -1;
    const uint32_t slot = busSlotOf(bus.id);
    if (slot >= graph.buses.size() || !graph.buses[slot].live || graph.buses[slot].handleId(slot) != bus.id)
        return -1;
    return int(slot);
}

std::string Engine::Impl::busLabel(uint32_t slot) const {
    return slot < graph.buses.size() && graph.buses[slot].live ? "'" + graph.buses[slot].name + "'"
                                                               : "#" + std::to_string(slot);
}

BusHandle Engine::masterBus() const noexcept {
    return BusHandle{busHandleId(0, 0)};
}

Result<BusHandle> Engine::createBus(const BusDesc& desc) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    if (desc.name.empty()) return makeError(ErrorCode::InvalidArgument, "a bus needs a name");
    if (findBus(desc.name))
        return makeError(ErrorCode::InvalidArgument, "bus '" + desc.name + "' exists already");
    if (!std::isfinite(desc.gainDb) || desc.gainDb > 24.0)
        return makeError(ErrorCode::InvalidArgument, "bus '" + desc.name +
                                                         "': gainDb: expected -inf..24, found " +
                                                         std::to_string(desc.gainDb));
    const int parent = desc.parent.valid() ? m.busSlot(desc.parent) : 0;
    if (parent < 0) return makeError(ErrorCode::NotFound, "bus '" + desc.name + "': unknown parent");
    const bool reuse = !m.graph.freeBusSlots.empty();
    if (!reuse && int(m.graph.buses.size()) >= m.config.busCapacity)
        return makeError(ErrorCode::CapacityExceeded, "bus '" + desc.name + "': all " +
                                                          std::to_string(m.config.busCapacity) +
                                                          " bus slots are used (EngineConfig.busCapacity)");
    const uint32_t slot = reuse ? m.graph.freeBusSlots.back() : uint32_t(m.graph.buses.size());
    if (!reuse) m.graph.buses.emplace_back();
    BusRecord& record = m.graph.buses[slot];
    const uint32_t generation = record.generation;
    record = BusRecord{};
    record.generation = generation;
    record.name = desc.name;
    record.parent = uint32_t(parent);
    record.gainDb = desc.gainDb;
    record.muted = desc.muted;
    record.live = true;
    if (auto published = m.publishPlan(); !published) {
        record = BusRecord{};
        record.generation = generation;
        if (!reuse) m.graph.buses.pop_back();
        return std::move(published).error();
    }
    if (reuse) m.graph.freeBusSlots.pop_back();
    // The plan carries the new bus's gain and mute: it starts in that state on the audio thread.
    return BusHandle{record.handleId(slot)};
}

int Engine::outputLatencyFrames() const noexcept {
    return m_impl->graph.outputLatencyFrames;
}

Result<BusHandle> Engine::findBus(const std::string& name) const {
    const Impl& m = *m_impl;
    for (size_t i = 0; i < m.graph.buses.size(); ++i)
        if (m.graph.buses[i].live && m.graph.buses[i].name == name)
            return BusHandle{m.graph.buses[i].handleId(uint32_t(i))};
    return makeError(ErrorCode::NotFound, "no bus named '" + name + "'");
}

bool Engine::busExists(BusHandle bus) const {
    return m_impl->busSlot(bus) >= 0;
}

Result<void> Engine::destroyBus(BusHandle bus) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int b = m.busSlot(bus);
    if (b < 0) return makeError(ErrorCode::NotFound, "destroyBus: unknown bus");
    if (b == 0) return makeError(ErrorCode::InvalidArgument, "the master bus cannot be destroyed");
    const std::vector<BusRecord> before = m.graph.buses;
    BusRecord& record = m.graph.buses[size_t(b)];
    for (BusRecord& other : m.graph.buses) {
        if (!other.live) continue;
        if (other.parent == uint32_t(b)) other.parent = record.parent;
        std::erase_if(other.sends, [&](const auto& s) { return s.target == uint32_t(b); });
    }
    const uint32_t generation = (record.generation + 1) & 0xFFFFu;
    record = BusRecord{};
    record.generation = generation; // the nodes die with the last plan holding them, on this thread
    if (auto published = m.publishPlan(); !published) {
        m.graph.buses = before;
        return std::move(published).error();
    }
    m.graph.freeBusSlots.push_back(uint32_t(b));
    return {};
}

Result<void> Engine::setBusParent(BusHandle bus, BusHandle parent) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int b = m.busSlot(bus), p = m.busSlot(parent);
    if (b < 0 || p < 0) return makeError(ErrorCode::NotFound, "setBusParent: unknown bus");
    if (b == 0) return makeError(ErrorCode::InvalidArgument, "the master bus has no parent");
    if (m.wouldCycle(uint32_t(b), uint32_t(p), m.graph.buses[size_t(b)].sends))
        return makeError(ErrorCode::RoutingCycle, "routing bus " + m.busLabel(uint32_t(b)) + " into " +
                                                      m.busLabel(uint32_t(p)) + " would close a cycle");
    const uint32_t previous = m.graph.buses[size_t(b)].parent;
    m.graph.buses[size_t(b)].parent = uint32_t(p);
    if (auto published = m.publishPlan(); !published) {
        m.graph.buses[size_t(b)].parent = previous;
        return std::move(published).error();
    }
    return {};
}

Result<void> Engine::setSend(BusHandle from, BusHandle to, double gainDb, SendTap tap) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int f = m.busSlot(from), t = m.busSlot(to);
    if (f < 0 || t < 0) return makeError(ErrorCode::NotFound, "setSend: unknown bus");
    if (std::isnan(gainDb) || gainDb > 24.0)
        return makeError(ErrorCode::InvalidArgument,
                         "setSend: gainDb: expected -inf..24, found " + std::to_string(gainDb));
    auto sends = m.graph.buses[size_t(f)].sends;
    auto it =
        std::find_if(sends.begin(), sends.end(), [&](const auto& s) { return s.target == uint32_t(t); });
    const bool gainChanged = it != sends.end() && it->gainDb != gainDb;
    if (it != sends.end())
        *it = {uint32_t(t), gainDb, tap};
    else if (sends.size() >= size_t(detail::kMaxSendsPerBus))
        return makeError(ErrorCode::CapacityExceeded, "bus " + m.busLabel(uint32_t(f)) + ": at most " +
                                                          std::to_string(detail::kMaxSendsPerBus) +
                                                          " sends, a send to " + m.busLabel(uint32_t(t)) +
                                                          " would be one more");
    else
        sends.push_back({uint32_t(t), gainDb, tap});
    if (f == t || m.wouldCycle(uint32_t(f), m.graph.buses[size_t(f)].parent, sends))
        return makeError(ErrorCode::RoutingCycle, "a send from " + m.busLabel(uint32_t(f)) + " to " +
                                                      m.busLabel(uint32_t(t)) + " would close a cycle");
    std::swap(m.graph.buses[size_t(f)].sends, sends);
    if (auto published = m.publishPlan(); !published) {
        std::swap(m.graph.buses[size_t(f)].sends, sends);
        return std::move(published).error();
    }
    // A send the audio thread already has keeps its level at run time: move it there.
    if (gainChanged) m.send(makeCommand(SendGain{from.id, to.id, dbToLinear(gainDb), -1}, -1));
    return {};
}

Result<void> Engine::removeSend(BusHandle from, BusHandle to) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int f = m.busSlot(from), t = m.busSlot(to);
    if (f < 0) return makeError(ErrorCode::NotFound, "removeSend: unknown bus");
    auto sends = m.graph.buses[size_t(f)].sends;
    const auto before = sends.size();
    std::erase_if(sends, [&](const auto& s) { return t >= 0 && s.target == uint32_t(t); });
    if (sends.size() == before) return makeError(ErrorCode::NotFound, "removeSend: no such send");
    std::swap(m.graph.buses[size_t(f)].sends, sends);
    if (auto published = m.publishPlan(); !published) {
        std::swap(m.graph.buses[size_t(f)].sends, sends);
        return std::move(published).error();
    }
    return {};
}

Result<ParameterInfo> Engine::insertParameter(BusHandle bus, int insertIndex, const std::string& name) const {
    const Impl& m = *m_impl;
    const int b = m.busSlot(bus);
    if (b < 0)
        return makeError(ErrorCode::InvalidArgument,
                         "bus " + std::to_string(bus.id) + " does not exist (any more)");
    const auto& inserts = m.graph.buses[size_t(b)].inserts;
    if (insertIndex < 0 || size_t(insertIndex) >= inserts.size())
        return makeError(ErrorCode::InvalidArgument,
                         "bus " + m.busLabel(uint32_t(b)) + ": insert " + std::to_string(insertIndex) +
                             ": expected 0.." + std::to_string(int(inserts.size()) - 1) + " (the bus has " +
                             std::to_string(inserts.size()) + " inserts)");
    const Node& node = *inserts[size_t(insertIndex)];
    std::string names;
    for (int i = 0; i < node.parameterCount(); ++i) {
        ParameterInfo info = node.parameterInfo(i);
        if (info.name == name) return info;
        names += (names.empty() ? "" : ", ") + info.name;
    }
    return makeError(ErrorCode::NotFound, "bus " + m.busLabel(uint32_t(b)) + ": insert " +
                                              std::to_string(insertIndex) + " (" + node.typeName() +
                                              "): no parameter '" + name + "'; expected one of " +
                                              (names.empty() ? "(none: it has no parameters)" : names));
}

Result<void> Engine::setInserts(BusHandle bus, std::vector<std::shared_ptr<Node>> inserts) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    const int b = m.busSlot(bus);
    if (b < 0) return makeError(ErrorCode::NotFound, "setInserts: unknown bus");
    if (inserts.size() > size_t(kMaxInsertsPerBus))
        return makeError(ErrorCode::CapacityExceeded, "bus " + m.busLabel(uint32_t(b)) +
                                                          ": at most 16 inserts, found " +
                                                          std::to_string(inserts.size()));
    // A node already in a chain is live on the audio thread: preparing it again would race with its
    // process(). Only nodes new to the engine are prepared.
    const auto live = [&](const Node* node) {
        for (const BusRecord& record : m.graph.buses)
            if (record.live)
                for (const auto& n : record.inserts)
                    if (n.get() == node) return true;
        return false;
    };
    const NodePrepare prepare{m.config.sampleRate, m.config.blockFrames, m.channels, m.config.renderMode};
    for (size_t i = 0; i < inserts.size(); ++i) {
        if (!inserts[i]) return makeError(ErrorCode::InvalidArgument, "setInserts: null node");
        for (size_t j = 0; j < i; ++j)
            if (inserts[j] == inserts[i])
                return makeError(ErrorCode::InvalidArgument, "bus " + m.busLabel(uint32_t(b)) + " insert " +
                                                                 std::to_string(i) +
                                                                 ": the same node twice in one chain");
        const std::string where = "bus " + m.busLabel(uint32_t(b)) + " insert " + std::to_string(i) + " (" +
                                  inserts[i]->typeName() + ")";
        if (!live(inserts[i].get()))
            if (auto ok = inserts[i]->prepare(prepare); !ok)
                return makeError(ok.error().code, where + ": " + ok.error().message);
        const int latency = inserts[i]->latencyFrames();
        if (latency < 0 || int64_t(latency) > m.maxLatencyFrames)
            return makeError(ErrorCode::LimitExceeded, where + ": reports " + std::to_string(latency) +
                                                           " frames of latency, expected 0.." +
                                                           std::to_string(m.maxLatencyFrames) +
                                                           " (EngineConfig.maxLatencySeconds)");
    }
    std::swap(m.graph.buses[size_t(b)].inserts, inserts);
    std::vector<uint32_t> sidechains(m.graph.buses[size_t(b)].inserts.size(), 0); // a new chain has none
    std::swap(m.graph.buses[size_t(b)].sidechains, sidechains);
    if (auto published = m.publishPlan(); !published) {
        std::swap(m.graph.buses[size_t(b)].inserts, inserts);
        std::swap(m.graph.buses[size_t(b)].sidechains, sidechains);
        return std::move(published).error();
    }
    return {};
}

bool Engine::setBusGain(BusHandle bus, double gainDb, int64_t atFrame, int64_t rampFrames) {
    Impl& m = *m_impl;
    const int b = m.busSlot(bus);
    if (b < 0) return true; // stale: a harmless no-op
    m.graph.buses[size_t(b)].gainDb = gainDb;
    return m.send(makeCommand(BusGain{bus.id, dbToLinear(gainDb), rampFrames}, atFrame));
}
bool Engine::setSendGain(BusHandle from, BusHandle to, double gainDb, int64_t atFrame, int64_t rampFrames) {
    Impl& m = *m_impl;
    const int f = m.busSlot(from), t = m.busSlot(to);
    if (f < 0 || t < 0) return true; // stale: a harmless no-op
    for (auto& s : m.graph.buses[size_t(f)].sends)
        if (s.target == uint32_t(t)) {
            s.gainDb = gainDb; // a later plan starts the send here
            return m.send(makeCommand(SendGain{from.id, to.id, dbToLinear(gainDb), rampFrames}, atFrame));
        }
    return true;
}

bool Engine::hasSend(BusHandle from, BusHandle to) const {
    const Impl& m = *m_impl;
    const int f = m.busSlot(from), t = m.busSlot(to);
    if (f < 0 || t < 0) return false;
    const auto& sends = m.graph.buses[size_t(f)].sends;
    return std::any_of(sends.begin(), sends.end(), [&](const auto& s) { return s.target == uint32_t(t); });
}

bool Engine::setBusMute(BusHandle bus, bool muted, int64_t atFrame) {
    Impl& m = *m_impl;
    const int b = m.busSlot(bus);
    if (b < 0) return true;
    m.graph.buses[size_t(b)].muted = muted;
    return m.send(makeCommand(BusMute{bus.id, muted}, atFrame));
}
bool Engine::setBusSolo(BusHandle bus, bool soloed, int64_t atFrame) {
    Impl& m = *m_impl;
    if (m.busSlot(bus) < 0) return true;
    return m.send(makeCommand(BusSolo{bus.id, soloed}, atFrame));
}

bool Engine::setInsertParameter(BusHandle bus, int insertIndex, uint32_t parameterId, double value,
                                int64_t atFrame) {
    Impl& m = *m_impl;
    if (m.busSlot(bus) < 0) return true;
    NodeEvent event;
    event.type = NodeEventType::Parameter;
    event.parameterId = parameterId;
    event.value = value;
    return m.send(makeCommand(InsertEvent{bus.id, insertIndex, event}, atFrame));
}

bool Engine::sendMidi(BusHandle bus, int insertIndex, const uint8_t (&message)[3], int64_t atFrame) {
    Impl& m = *m_impl;
    if (m.busSlot(bus) < 0) return true;
    NodeEvent event;
    event.type = NodeEventType::Midi;
    std::copy(message, message + 3, event.midi);
    return m.send(makeCommand(InsertEvent{bus.id, insertIndex, event}, atFrame));
}

BusMeter Engine::busMeter(BusHandle bus) const {
    // [any]: reads only the slot's atomics (a stale handle reads whatever bus holds the slot now).
    const uint32_t b = busSlotOf(bus.id);
    if (!bus.valid() || b >= uint32_t(m_impl->config.busCapacity)) return {};
    const auto& meter = m_impl->meters[b];
    return BusMeter{meter.peak.load(std::memory_order_relaxed), meter.rms.load(std::memory_order_relaxed)};
}

} // namespace segue
