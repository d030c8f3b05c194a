// Engine: construction and the control-thread operations (sounds, buses, voices, housekeeping).
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>

namespace segue {

using namespace detail;

namespace {
constexpr int kMaxInsertsPerBus = 16;
constexpr int kBlockEventCapacity = 4096;
constexpr size_t kEventBacklogCapacity = 1 << 16;
constexpr int kStealReserve = 32;

Command busCommand(CommandType type, BusHandle bus, double value, int64_t atFrame, int64_t rampFrames);

std::string busLabel(const std::vector<BusRecord>& buses, uint32_t index) {
    return index < buses.size() ? "'" + buses[index].name + "'" : "#" + std::to_string(index);
}
} // namespace

Result<void> validate(const EngineConfig& c) {
    auto bad = [](const std::string& field, const std::string& expected, double found) {
        return makeError(ErrorCode::InvalidArgument, "EngineConfig." + field + ": expected " + expected +
                                                         ", found " + std::to_string(found));
    };
    if (c.sampleRate < 8000 || c.sampleRate > 192000) return bad("sampleRate", "8000..192000", c.sampleRate);
    if (c.blockFrames < 1 || c.blockFrames > 8192) return bad("blockFrames", "1..8192", c.blockFrames);
    if (c.outputChannels < 1 || c.outputChannels > 2)
        return bad("outputChannels", "1 or 2", c.outputChannels);
    if (c.voiceCapacity < 1 || c.voiceCapacity > 65536)
        return bad("voiceCapacity", "1..65536", c.voiceCapacity);
    if (c.busCapacity < 1 || c.busCapacity > 4096) return bad("busCapacity", "1..4096", c.busCapacity);
    if (c.streamCapacity < 0 || c.streamCapacity > 256)
        return bad("streamCapacity", "0..256", c.streamCapacity);
    const int64_t minRing =
        int64_t(c.blockFrames) * 4 + 2 * kStreamHistoryFrames + 2 * kMaxKernelExtent + 1024;
    if (c.streamRingFrames < minRing)
        return bad("streamRingFrames", ">= " + std::to_string(minRing) + " (4 blocks and history)",
                   double(c.streamRingFrames));
    if (c.commandQueueCapacity < 16) return bad("commandQueueCapacity", ">= 16", c.commandQueueCapacity);
    if (c.eventQueueCapacity < 16) return bad("eventQueueCapacity", ">= 16", c.eventQueueCapacity);
    if (!(c.gainSmoothingSeconds >= 0.0 && c.gainSmoothingSeconds <= 1.0))
        return bad("gainSmoothingSeconds", "0..1", c.gainSmoothingSeconds);
    if (c.stealFadeFrames < 0) return bad("stealFadeFrames", ">= 0", double(c.stealFadeFrames));
    if (c.realVoiceBudget < 0) return bad("realVoiceBudget", ">= 0 (0 = no budget)", c.realVoiceBudget);
    if (std::isnan(c.virtualThresholdDb) || c.virtualThresholdDb > 0.0)
        return bad("virtualThresholdDb", "<= 0 dB, or -inf to disable", c.virtualThresholdDb);
    return {};
}

Engine::Impl::Impl(const EngineConfig& cfg)
    : config(cfg), channels(cfg.outputChannels),
      smoothingFrames(int64_t(std::llround(cfg.gainSmoothingSeconds * cfg.sampleRate))),
      physicalVoices(cfg.voiceCapacity + kStealReserve), commands(size_t(cfg.commandQueueCapacity)),
      events(size_t(cfg.eventQueueCapacity)), retired(256), streamSlots(size_t(cfg.streamCapacity)),
      meters(new BusMeterAtomics[size_t(cfg.busCapacity)]), voices(size_t(physicalVoices)),
      voiceIds(physicalVoices), busState(size_t(cfg.busCapacity)) {
    for (auto& slot : streamSlots) {
        slot.capacityFrames = cfg.streamRingFrames;
        slot.ring.reset(new float[size_t(cfg.streamRingFrames) * 2]());
    }
    for (int i = cfg.streamCapacity - 1; i >= 0; --i)
        freeStreamSlots.push_back(i);
    streamGenerations.assign(size_t(cfg.streamCapacity), 0);
    freeVoiceSlots.reserve(size_t(physicalVoices));
    for (int i = physicalVoices - 1; i >= 0; --i)
        freeVoiceSlots.push_back(i);
    activeList.reserve(size_t(physicalVoices));
    activeIndex.assign(size_t(physicalVoices), -1);
    frozenList.reserve(size_t(physicalVoices));
    frozenIndex.assign(size_t(physicalVoices), -1);
    for (auto& bus : busState) {
        bus.buffer.assign(size_t(cfg.blockFrames) * size_t(channels), 0.0f);
        bus.insertAwake.assign(kMaxInsertsPerBus, 1);
    }
    pending.items.resize(size_t(cfg.commandQueueCapacity));
    blockBusEvents.reserve(kBlockEventCapacity);
    blockNodeEvents.reserve(kBlockEventCapacity);
    nodeEventScratch.resize(kBlockEventCapacity);
    scratchLeft.assign(size_t(cfg.blockFrames), 0.0f);
    scratchRight.assign(size_t(cfg.blockFrames), 0.0f);
    envelope.assign(size_t(cfg.blockFrames) * 2, 0.0f);
    edgeScratch.assign(size_t(cfg.blockFrames) * size_t(channels), 0.0f);
    windowFrames = 4096 + 2 * (kMaxKernelExtent + 2);
    window.assign(size_t(windowFrames) * 2, 0.0f);
    soloPath.assign(size_t(cfg.busCapacity), 1);
    underSolo.assign(size_t(cfg.busCapacity), 0);
    soloBelow.assign(size_t(cfg.busCapacity), 0);
    planParent.assign(size_t(cfg.busCapacity), kNoBus);
    meterWindowFrames = std::max<int64_t>(1, cfg.sampleRate / 20);
    virtualEnabled = std::isfinite(cfg.virtualThresholdDb) || cfg.realVoiceBudget > 0;
    virtualThresholdLinear =
        std::isfinite(cfg.virtualThresholdDb) ? float(dbToLinear(cfg.virtualThresholdDb)) : 0.0f;
    budgetRanking.reserve(size_t(physicalVoices));
    busAudibilityCache.assign(size_t(cfg.busCapacity), 1.0);
    loader = std::make_unique<Loader>(streamSlots, cfg.limits, cfg.streamThresholdFrames);
}

Engine::Impl::~Impl() {
    loader.reset();
    delete plan;
    delete pendingPlan.exchange(nullptr);
    RenderPlan* old = nullptr;
    while (retired.pop(old))
        delete old;
    for (RenderPlan* p : unpublished)
        delete p;
}

Result<std::unique_ptr<Engine>> Engine::create(const EngineConfig& config) {
    if (auto valid = validate(config); !valid) return std::move(valid).error();
    (void)sincTable(); // build the interpolation tables here, never on the audio thread
    auto impl = std::make_unique<Impl>(config);
    BusRecord master;
    master.name = "master";
    impl->buses.push_back(std::move(master));
    impl->publishPlan();
    return std::unique_ptr<Engine>(new Engine(std::move(impl)));
}

Engine::Engine(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Engine::~Engine() = default;

const EngineConfig& Engine::config() const noexcept {
    return m_impl->config;
}

// ---- control helpers ---------------------------------------------------------------------------

bool Engine::Impl::send(Command command) {
    command.sequence = nextSequence++;
    if (!commands.push(command)) {
        commandsDropped.fetch_add(1, std::memory_order_relaxed);
        return false;
    }
    return true;
}

void Engine::Impl::publishPlan() {
    auto* next = new RenderPlan;
    next->generation = nextPlanGeneration++;
    next->inPlan.assign(buses.size(), 1);
    for (size_t i = 0; i < buses.size(); ++i)
        if (buses[i].destroyed) next->inPlan[i] = 0;
    // Kahn's algorithm: a bus comes before every bus it feeds (its parent and its send targets).
    const size_t n = buses.size();
    std::vector<int> feeders(n, 0);
    auto targets = [&](size_t i) {
        std::vector<uint32_t> out;
        if (buses[i].parent != kNoBus) out.push_back(buses[i].parent);
        for (const auto& s : buses[i].sends)
            out.push_back(s.target);
        return out;
    };
    for (size_t i = 0; i < n; ++i)
        for (uint32_t t : targets(i))
            ++feeders[t];
    std::set<uint32_t> ready;
    for (size_t i = 0; i < n; ++i)
        if (feeders[i] == 0 && !buses[i].destroyed) ready.insert(uint32_t(i));
    while (!ready.empty()) {
        const uint32_t i = *ready.begin();
        ready.erase(ready.begin());
        PlanBus bus;
        bus.index = i;
        bus.parent = buses[i].parent;
        for (const auto& s : buses[i].sends)
            bus.sends.push_back({s.target, float(dbToLinear(s.gainDb)), s.tap});
        bus.inserts = buses[i].inserts;
        next->order.push_back(std::move(bus));
        for (uint32_t t : targets(i))
            if (--feeders[t] == 0) ready.insert(t);
    }
    assert(next->order.size() == size_t(std::count(next->inPlan.begin(), next->inPlan.end(), 1)) &&
           "cycles are rejected before publishing");
    compensateLatency(*next);
    RenderPlan* previous = pendingPlan.exchange(next, std::memory_order_acq_rel);
    delete previous; // never seen by the audio thread
    collectRetired();
}

void Engine::Impl::compensateLatency(RenderPlan& next) {
    // Feeders come first in plan order, so a bus's input latency is final when the pass reaches it.
    std::vector<int> inputLatency(buses.size(), 0);
    for (PlanBus& bus : next.order) {
        int64_t out = inputLatency[bus.index];
        for (const std::shared_ptr<Node>& node : bus.inserts)
            out += std::max(0, node->latencyFrames());
        bus.inputLatencyFrames = inputLatency[bus.index];
        bus.outputLatencyFrames = int(std::min<int64_t>(out, INT32_MAX / 2));
        if (bus.parent != kNoBus)
            inputLatency[bus.parent] = std::max(inputLatency[bus.parent], bus.outputLatencyFrames);
        for (const PlanSend& send : bus.sends)
            inputLatency[send.target] = std::max(inputLatency[send.target], bus.outputLatencyFrames);
    }
    std::map<LatencyKey, std::shared_ptr<LatencyLine>> lines;
    const auto line = [&](LatencyKey key, int delay) -> std::shared_ptr<LatencyLine> {
        if (delay <= 0) return nullptr;
        auto it = latencyLines.find(key);
        std::shared_ptr<LatencyLine> l = it != latencyLines.end() && it->second->delayFrames() == delay
                                             ? it->second
                                             : std::make_shared<LatencyLine>(delay, channels);
        lines[key] = l;
        return l;
    };
    for (PlanBus& bus : next.order) {
        bus.voiceDelay =
            line({LatencyEdge::VoiceInput, bus.index, bus.index, SendTap::PostFader}, bus.inputLatencyFrames);
        if (bus.parent != kNoBus)
            bus.parentDelay = line({LatencyEdge::Parent, bus.index, bus.parent, SendTap::PostFader},
                                   inputLatency[bus.parent] - bus.outputLatencyFrames);
        for (PlanSend& send : bus.sends)
            send.delay = line({LatencyEdge::Send, bus.index, send.target, send.tap},
                              inputLatency[send.target] - bus.outputLatencyFrames);
        if (bus.parent == kNoBus && bus.index == 0) next.outputLatencyFrames = bus.outputLatencyFrames;
    }
    latencyLines = std::move(lines);
    outputLatencyFrames = next.outputLatencyFrames;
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
    std::vector<uint8_t> seen(buses.size(), 0);
    while (!stack.empty()) {
        const uint32_t b = stack.back();
        stack.pop_back();
        if (b == bus) return true;
        if (seen[b]) continue;
        seen[b] = 1;
        if (buses[b].parent != kNoBus) stack.push_back(buses[b].parent);
        for (const auto& s : buses[b].sends)
            stack.push_back(s.target);
    }
    return false;
}

void Engine::Impl::handleEvent(const EngineEvent& event) {
    if (event.type == EngineEventType::VoiceEnded || event.type == EngineEventType::VoiceRejected) {
        auto it = liveVoices.find(event.voice.id);
        if (it != liveVoices.end()) {
            auto sound = sounds.find(it->second.soundId);
            if (sound != sounds.end()) --sound->second.activeVoices;
            if (it->second.streamSlot >= 0) {
                loader->closeStream(it->second.streamSlot);
                closingStreamSlots.push_back(it->second.streamSlot);
            }
            liveVoices.erase(it);
        }
    }
    if (eventBacklog.size() < kEventBacklogCapacity) eventBacklog.push_back(event);
}

// ---- sounds ------------------------------------------------------------------------------------

SoundHandle Engine::loadSoundAsync(const std::string& path, const LoadOptions& options) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    const uint32_t id = m_impl->nextSoundId++;
    SoundRecord record;
    record.loading = true;
    m_impl->sounds[id] = std::move(record);
    m_impl->loader->requestSound(id, path, options.stream);
    return SoundHandle{id};
}

Result<void> Engine::waitForSound(SoundHandle sound) {
    auto it = m_impl->sounds.find(sound.id);
    if (it == m_impl->sounds.end()) return makeError(ErrorCode::NotFound, "unknown sound handle");
    SoundRecord& record = it->second;
    if (record.loading) {
        auto result = m_impl->loader->waitSound(sound.id);
        record.loading = false;
        if (!result)
            record.loadError = std::move(result).error();
        else
            record.data = std::move(*result);
    }
    if (record.loadError) return *record.loadError;
    if (record.data && record.data->streamed && m_impl->config.streamCapacity == 0)
        return makeError(ErrorCode::CapacityExceeded,
                         record.data->path + ": needs streaming, but EngineConfig.streamCapacity is 0");
    return {};
}

Result<SoundHandle> Engine::loadSound(const std::string& path, const LoadOptions& options) {
    const SoundHandle handle = loadSoundAsync(path, options);
    if (auto done = waitForSound(handle); !done) {
        m_impl->sounds.erase(handle.id);
        return std::move(done).error();
    }
    return handle;
}

Result<SoundInfo> Engine::soundInfo(SoundHandle sound) const {
    auto it = m_impl->sounds.find(sound.id);
    if (it == m_impl->sounds.end() || !it->second.data)
        return makeError(ErrorCode::NotFound, "unknown or not yet loaded sound");
    const SoundData& d = *it->second.data;
    return SoundInfo{d.path, d.sampleRate, d.channels, d.frames, d.streamed};
}

void Engine::unloadSound(SoundHandle sound) {
    auto it = m_impl->sounds.find(sound.id);
    if (it == m_impl->sounds.end()) return;
    it->second.unloadRequested = true;
    update();
}

// ---- buses -------------------------------------------------------------------------------------

BusHandle Engine::masterBus() const noexcept {
    return BusHandle{1};
}

Result<BusHandle> Engine::createBus(const BusDesc& desc) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    if (int(m.buses.size()) >= m.config.busCapacity)
        return makeError(ErrorCode::CapacityExceeded, "bus '" + desc.name + "': all " +
                                                          std::to_string(m.config.busCapacity) +
                                                          " bus slots are used (EngineConfig.busCapacity)");
    if (desc.name.empty()) return makeError(ErrorCode::InvalidArgument, "a bus needs a name");
    if (findBus(desc.name))
        return makeError(ErrorCode::InvalidArgument, "bus '" + desc.name + "' exists already");
    const uint32_t parent = desc.parent.valid() ? desc.parent.id - 1 : 0;
    if (parent >= m.buses.size())
        return makeError(ErrorCode::NotFound, "bus '" + desc.name + "': unknown parent");
    BusRecord record;
    record.name = desc.name;
    record.parent = parent;
    record.gainDb = desc.gainDb;
    record.muted = desc.muted;
    m.buses.push_back(std::move(record));
    m.publishPlan();
    const BusHandle handle{uint32_t(m.buses.size())};
    setBusGain(handle, desc.gainDb, -1, 0);
    if (desc.muted) m.send(busCommand(CommandType::BusMute, handle, 1.0, -1, 0)); // silent from the start
    return handle;
}

int Engine::outputLatencyFrames() const noexcept {
    return m_impl->outputLatencyFrames;
}

Result<BusHandle> Engine::findBus(const std::string& name) const {
    for (size_t i = 0; i < m_impl->buses.size(); ++i)
        if (!m_impl->buses[i].destroyed && m_impl->buses[i].name == name) return BusHandle{uint32_t(i + 1)};
    return makeError(ErrorCode::NotFound, "no bus named '" + name + "'");
}

Result<void> Engine::destroyBus(BusHandle bus) {
    Impl& m = *m_impl;
    const uint32_t b = bus.id - 1;
    if (!bus.valid() || b >= m.buses.size() || m.buses[b].destroyed)
        return makeError(ErrorCode::NotFound, "destroyBus: unknown bus");
    if (b == 0) return makeError(ErrorCode::InvalidArgument, "the master bus cannot be destroyed");
    BusRecord& record = m.buses[b];
    for (BusRecord& other : m.buses) {
        if (other.parent == b) other.parent = record.parent;
        std::erase_if(other.sends, [&](const auto& s) { return s.target == b; });
    }
    record.destroyed = true;
    record.name.clear();
    record.sends.clear();
    record.inserts.clear(); // the nodes die with the last plan holding them, on this thread
    m.publishPlan();
    return {};
}

Result<void> Engine::setBusParent(BusHandle bus, BusHandle parent) {
    Impl& m = *m_impl;
    const uint32_t b = bus.id - 1, p = parent.id - 1;
    if (!bus.valid() || b >= m.buses.size() || !parent.valid() || p >= m.buses.size())
        return makeError(ErrorCode::NotFound, "setBusParent: unknown bus");
    if (b == 0) return makeError(ErrorCode::InvalidArgument, "the master bus has no parent");
    if (m.wouldCycle(b, p, m.buses[b].sends))
        return makeError(ErrorCode::RoutingCycle, "routing bus " + busLabel(m.buses, b) + " into " +
                                                      busLabel(m.buses, p) + " would close a cycle");
    m.buses[b].parent = p;
    m.publishPlan();
    return {};
}

Result<void> Engine::setSend(BusHandle from, BusHandle to, double gainDb, SendTap tap) {
    Impl& m = *m_impl;
    const uint32_t f = from.id - 1, t = to.id - 1;
    if (!from.valid() || f >= m.buses.size() || !to.valid() || t >= m.buses.size())
        return makeError(ErrorCode::NotFound, "setSend: unknown bus");
    auto sends = m.buses[f].sends;
    auto it = std::find_if(sends.begin(), sends.end(), [&](const auto& s) { return s.target == t; });
    if (it != sends.end())
        *it = {t, gainDb, tap};
    else
        sends.push_back({t, gainDb, tap});
    if (f == t || m.wouldCycle(f, m.buses[f].parent, sends))
        return makeError(ErrorCode::RoutingCycle, "a send from " + busLabel(m.buses, f) + " to " +
                                                      busLabel(m.buses, t) + " would close a cycle");
    m.buses[f].sends = std::move(sends);
    m.publishPlan();
    return {};
}

Result<void> Engine::removeSend(BusHandle from, BusHandle to) {
    Impl& m = *m_impl;
    const uint32_t f = from.id - 1, t = to.id - 1;
    if (!from.valid() || f >= m.buses.size())
        return makeError(ErrorCode::NotFound, "removeSend: unknown bus");
    auto& sends = m.buses[f].sends;
    const auto before = sends.size();
    std::erase_if(sends, [&](const auto& s) { return s.target == t; });
    if (sends.size() == before) return makeError(ErrorCode::NotFound, "removeSend: no such send");
    m.publishPlan();
    return {};
}

Result<void> Engine::setInserts(BusHandle bus, std::vector<std::shared_ptr<Node>> inserts) {
    Impl& m = *m_impl;
    const uint32_t b = bus.id - 1;
    if (!bus.valid() || b >= m.buses.size()) return makeError(ErrorCode::NotFound, "setInserts: unknown bus");
    if (inserts.size() > size_t(kMaxInsertsPerBus))
        return makeError(ErrorCode::CapacityExceeded, "bus " + busLabel(m.buses, b) +
                                                          ": at most 16 inserts, found " +
                                                          std::to_string(inserts.size()));
    const NodePrepare prepare{m.config.sampleRate, m.config.blockFrames, m.channels, m.config.renderMode};
    for (size_t i = 0; i < inserts.size(); ++i) {
        if (!inserts[i]) return makeError(ErrorCode::InvalidArgument, "setInserts: null node");
        if (auto ok = inserts[i]->prepare(prepare); !ok)
            return makeError(ok.error().code, "bus " + busLabel(m.buses, b) + " insert " + std::to_string(i) +
                                                  " (" + inserts[i]->typeName() + "): " + ok.error().message);
    }
    m.buses[b].inserts = std::move(inserts);
    m.publishPlan();
    return {};
}

namespace {
Command busCommand(CommandType type, BusHandle bus, double value, int64_t atFrame, int64_t rampFrames) {
    Command c{};
    c.type = type;
    c.frame = atFrame;
    c.busIndex = bus.id - 1;
    c.param.value = value;
    c.param.rampFrames = rampFrames;
    return c;
}
Command voiceCommand(CommandType type, VoiceHandle voice, double value, int64_t atFrame, int64_t rampFrames) {
    Command c{};
    c.type = type;
    c.frame = atFrame;
    c.voiceId = voice.id;
    c.param.value = value;
    c.param.rampFrames = rampFrames;
    return c;
}
} // namespace

void Engine::setBusGain(BusHandle bus, double gainDb, int64_t atFrame, int64_t rampFrames) {
    if (!bus.valid() || bus.id > m_impl->buses.size()) return;
    m_impl->buses[bus.id - 1].gainDb = gainDb;
    m_impl->send(busCommand(CommandType::BusGain, bus, dbToLinear(gainDb), atFrame, rampFrames));
}
void Engine::setBusMute(BusHandle bus, bool muted, int64_t atFrame) {
    if (!bus.valid() || bus.id > m_impl->buses.size()) return;
    m_impl->buses[bus.id - 1].muted = muted;
    m_impl->send(busCommand(CommandType::BusMute, bus, muted ? 1.0 : 0.0, atFrame, -1));
}
void Engine::setBusSolo(BusHandle bus, bool soloed, int64_t atFrame) {
    if (!bus.valid() || bus.id > m_impl->buses.size()) return;
    m_impl->send(busCommand(CommandType::BusSolo, bus, soloed ? 1.0 : 0.0, atFrame, -1));
}

namespace {
Command nodeCommand(BusHandle bus, int insertIndex, const NodeEvent& event, int64_t atFrame) {
    Command c{};
    c.type = CommandType::NodeEvent;
    c.frame = atFrame;
    c.node.busIndex = bus.id - 1;
    c.node.insertIndex = insertIndex;
    c.node.event = event;
    return c;
}
} // namespace

void Engine::setInsertParameter(BusHandle bus, int insertIndex, uint32_t parameterId, double value,
                                int64_t atFrame) {
    if (!bus.valid() || bus.id > m_impl->buses.size()) return;
    NodeEvent event;
    event.type = NodeEventType::Parameter;
    event.parameterId = parameterId;
    event.value = value;
    m_impl->send(nodeCommand(bus, insertIndex, event, atFrame));
}

void Engine::sendMidi(BusHandle bus, int insertIndex, const uint8_t (&message)[3], int64_t atFrame) {
    if (!bus.valid() || bus.id > m_impl->buses.size()) return;
    NodeEvent event;
    event.type = NodeEventType::Midi;
    std::copy(message, message + 3, event.midi);
    m_impl->send(nodeCommand(bus, insertIndex, event, atFrame));
}

BusMeter Engine::busMeter(BusHandle bus) const {
    if (!bus.valid() || bus.id > uint32_t(m_impl->config.busCapacity)) return {};
    const auto& m = m_impl->meters[bus.id - 1];
    return BusMeter{m.peak.load(std::memory_order_relaxed), m.rms.load(std::memory_order_relaxed)};
}

// ---- voices ------------------------------------------------------------------------------------

VoiceHandle Engine::play(SoundHandle sound, const PlayParams& params) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    auto it = m.sounds.find(sound.id);
    if (it == m.sounds.end() || it->second.unloadRequested) return {};
    SoundRecord& record = it->second;
    if (record.loading) (void)waitForSound(sound);
    if (!record.data) return {};
    const SoundData& data = *record.data;

    int64_t loopEnd = params.loopEndFrame < 0 ? data.frames : std::min(params.loopEndFrame, data.frames);
    int64_t loopStart = std::clamp<int64_t>(params.loopStartFrame, 0, data.frames);
    LoopMode loop = params.loop;
    if (loop == LoopMode::Loop && loopEnd <= loopStart) loop = LoopMode::Once; // empty loop: play once
    const int64_t offset = std::clamp<int64_t>(params.offsetFrames, 0, data.frames);

    Command c{};
    c.type = CommandType::StartVoice;
    c.frame = params.startFrame;
    c.voiceId = m.nextVoiceId++;
    if (m.nextVoiceId == 0) m.nextVoiceId = 1;
    StartVoiceArgs& a = c.start;
    a.sound = &data;
    a.streamSlot = -1;
    a.busIndex = params.bus.valid() ? params.bus.id - 1 : 0;
    a.gainDb = float(params.gainDb);
    a.pan = float(std::clamp(params.pan, -1.0, 1.0));
    a.pitchSemitones = params.pitchSemitones;
    a.pitchRatio = params.pitchRatio > 0.0 && std::isfinite(params.pitchRatio) ? params.pitchRatio : 1.0;
    a.loopStart = loopStart;
    a.loopEnd = loopEnd;
    a.offsetFrames = offset;
    a.fadeInFrames = std::max<int64_t>(0, params.fadeIn.frames);
    a.fadeInCurve = params.fadeIn.curve;
    a.loop = loop;
    a.tier = params.interpolation.value_or(m.config.interpolation);
    a.priority = params.priority;
    a.whenVirtual = params.whenVirtual;

    if (data.streamed) {
        update();
        if (m.freeStreamSlots.empty()) {
            m.voicesRejected.fetch_add(1, std::memory_order_relaxed);
            return {};
        }
        const int slot = m.freeStreamSlots.back();
        m.freeStreamSlots.pop_back();
        const uint32_t generation = ++m.streamGenerations[size_t(slot)];
        a.streamSlot = slot;
        a.streamGeneration = generation;
        StreamRequest request;
        request.slot = slot;
        request.generation = generation;
        request.path = data.path;
        request.loop = loop;
        request.offsetFrames = offset;
        request.loopStart = loopStart;
        request.loopEnd = loopEnd;
        m.loader->openStream(request);
    }
    if (!m.send(c)) {
        if (a.streamSlot >= 0) {
            m.loader->closeStream(a.streamSlot);
            m.closingStreamSlots.push_back(a.streamSlot);
        }
        return {};
    }
    m.liveVoices[c.voiceId] = VoiceRecord{sound.id, a.streamSlot};
    ++record.activeVoices;
    return VoiceHandle{c.voiceId};
}

void Engine::stop(VoiceHandle voice, const Fade& fadeOut, int64_t atFrame) {
    if (!voice.valid()) return;
    Command c{};
    c.type = CommandType::StopVoice;
    c.frame = atFrame;
    c.voiceId = voice.id;
    c.stop.fadeFrames = std::max<int64_t>(0, fadeOut.frames);
    c.stop.curve = fadeOut.curve;
    m_impl->send(c);
}

void Engine::stopAll(const Fade& fadeOut, int64_t atFrame) {
    Command c{};
    c.type = CommandType::StopAll;
    c.frame = atFrame;
    c.stop.fadeFrames = std::max<int64_t>(0, fadeOut.frames);
    c.stop.curve = fadeOut.curve;
    m_impl->send(c);
}

void Engine::setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame, int64_t rampFrames) {
    if (voice.valid())
        m_impl->send(voiceCommand(CommandType::VoiceGain, voice, dbToLinear(gainDb), atFrame, rampFrames));
}
void Engine::setVoicePan(VoiceHandle voice, double pan, int64_t atFrame, int64_t rampFrames) {
    if (voice.valid())
        m_impl->send(
            voiceCommand(CommandType::VoicePan, voice, std::clamp(pan, -1.0, 1.0), atFrame, rampFrames));
}
void Engine::setVoicePitch(VoiceHandle voice, double semitones, int64_t atFrame, int64_t rampFrames) {
    if (voice.valid())
        m_impl->send(voiceCommand(CommandType::VoicePitch, voice, semitones, atFrame, rampFrames));
}

// ---- housekeeping ------------------------------------------------------------------------------

void Engine::update() {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    EngineEvent event;
    while (m.events.pop(event))
        m.handleEvent(event);
    m.collectRetired();
    for (auto it = m.closingStreamSlots.begin(); it != m.closingStreamSlots.end();) {
        if (m.loader->slotClosed(*it)) {
            m.freeStreamSlots.push_back(*it);
            it = m.closingStreamSlots.erase(it);
        } else {
            ++it;
        }
    }
    std::erase_if(m.sounds, [](const auto& entry) {
        return entry.second.unloadRequested && entry.second.activeVoices == 0 && !entry.second.loading;
    });
}

std::vector<EngineEvent> Engine::takeEvents() {
    update();
    std::vector<EngineEvent> out;
    out.swap(m_impl->eventBacklog);
    return out;
}

EngineStats Engine::stats() const {
    const Impl& m = *m_impl;
    EngineStats s;
    s.renderedFrames = m.renderedFrames.load(std::memory_order_acquire);
    s.activeVoices = m.activeVoices.load(std::memory_order_relaxed);
    s.peakVoices = m.peakVoices.load(std::memory_order_relaxed);
    s.voicesStarted = m.voicesStarted.load(std::memory_order_relaxed);
    s.voicesStolen = m.voicesStolen.load(std::memory_order_relaxed);
    s.voicesRejected = m.voicesRejected.load(std::memory_order_relaxed);
    s.commandsDropped = m.commandsDropped.load(std::memory_order_relaxed);
    s.eventsDropped = m.eventsDropped.load(std::memory_order_relaxed);
    s.streamStarvedFrames = m.streamStarvedFrames.load(std::memory_order_relaxed);
    s.planSwaps = m.planSwaps.load(std::memory_order_relaxed);
    s.faultyNodes = m.faultyNodes.load(std::memory_order_relaxed);
    s.virtualVoices = m.virtualVoicesNow.load(std::memory_order_relaxed);
    s.virtualVoiceFrames = m.virtualVoiceFrames.load(std::memory_order_relaxed);
    return s;
}

MemoryFootprint Engine::memoryFootprint() const {
    const Impl& m = *m_impl;
    MemoryFootprint f;
    f.voiceSlots = m.physicalVoices;
    // slot state + its share of the id map (two buckets of key and value) + free list + active list + index
    f.bytesPerVoiceSlot =
        int64_t(sizeof(VoiceSlot)) + 2 * int64_t(sizeof(uint32_t) + sizeof(int)) + 3 * int64_t(sizeof(int));
    f.voiceBytes = f.bytesPerVoiceSlot * f.voiceSlots;
    for (const BusRuntime& bus : m.busState)
        f.busBytes +=
            int64_t(sizeof(BusRuntime) + bus.buffer.capacity() * sizeof(float) + bus.insertAwake.capacity());
    for (const StreamSlot& slot : m.streamSlots)
        f.streamBytes += int64_t(sizeof(StreamSlot)) + slot.capacityFrames * 2 * 4;
    f.queueBytes = int64_t((m.commands.capacity() + m.pending.items.size()) * sizeof(Command) +
                           m.events.capacity() * sizeof(EngineEvent));
    f.scratchBytes = int64_t((m.scratchLeft.size() + m.scratchRight.size() + m.envelope.size() +
                              m.window.size() + m.edgeScratch.size()) *
                             sizeof(float));
    for (const auto& [id, record] : m.sounds)
        if (record.data) f.soundBytes += int64_t(record.data->storage.capacity() * sizeof(float));
    return f;
}

bool Engine::idle() {
    update();
    return m_impl->liveVoices.empty() && m_impl->commands.empty();
}

int64_t Engine::renderedFrames() const noexcept {
    return m_impl->renderedFrames.load(std::memory_order_acquire);
}

void Engine::waitForStreams(int frames) {
    (void)frames; // rings hold at least four blocks at the largest streamed step (EngineConfig check)
    if (m_impl->config.streamCapacity > 0) m_impl->loader->waitForStreams();
}

} // namespace segue
