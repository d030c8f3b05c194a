// Engine: construction, the command channel with its backpressure, and housekeeping ([control]).
#include "EngineImpl.h"

#include "segue/core/spatial/Hrtf.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>

namespace segue {

using namespace detail;

namespace {
constexpr size_t kEventBacklogCapacity = 1 << 16;
constexpr int kStealReserve = 32;
} // namespace

const char* toString(VoiceEndReason reason) noexcept {
    switch (reason) {
    case VoiceEndReason::None:
        return "none";
    case VoiceEndReason::Finished:
        return "finished";
    case VoiceEndReason::Stopped:
        return "stopped";
    case VoiceEndReason::GroupStopped:
        return "group stopped";
    case VoiceEndReason::Virtual:
        return "turned virtual";
    case VoiceEndReason::BusDestroyed:
        return "bus destroyed";
    case VoiceEndReason::NoSlot:
        return "no voice slot";
    case VoiceEndReason::LoadFailed:
        return "sound failed to load";
    case VoiceEndReason::Late:
        return "sound arrived late";
    case VoiceEndReason::Cancelled:
        return "cancelled before it started";
    case VoiceEndReason::UnknownBus:
        return "unknown bus";
    case VoiceEndReason::TooManyVoices:
        return "too many live pool.voices";
    case VoiceEndReason::Dropped:
        return "start command dropped";
    }
    return "?";
}

spatial::Layout outputLayoutOf(const EngineConfig& config) noexcept {
    if (config.outputLayout) return *config.outputLayout;
    return config.outputChannels == 1 ? spatial::Layout::Mono : spatial::Layout::Stereo;
}

Result<void> validate(const EngineConfig& c) {
    auto bad = [](const std::string& field, const std::string& expected, double found) {
        return makeError(ErrorCode::InvalidArgument, "EngineConfig." + field + ": expected " + expected +
                                                         ", found " + std::to_string(found));
    };
    if (c.sampleRate < 8000 || c.sampleRate > 192000) return bad("sampleRate", "8000..192000", c.sampleRate);
    if (c.blockFrames < 1 || c.blockFrames > 8192) return bad("blockFrames", "1..8192", c.blockFrames);
    if (c.outputChannels < 1 || c.outputChannels > spatial::kMaxSpeakers)
        return bad("outputChannels", "1.." + std::to_string(spatial::kMaxSpeakers), c.outputChannels);
    if (!c.outputLayout && c.outputChannels > 2)
        return bad("outputChannels",
                   "1 or 2 without an outputLayout (more channels need one: quad 4, 5.1 6, 7.1 8)",
                   c.outputChannels);
    if (c.outputLayout && spatial::speakerLayout(*c.outputLayout).channels != c.outputChannels)
        return bad("outputChannels",
                   std::to_string(spatial::speakerLayout(*c.outputLayout).channels) + " (the channels of " +
                       "outputLayout " + spatial::toString(*c.outputLayout) + ")",
                   c.outputChannels);
    if (c.hrtf) {
        const spatial::Layout layout = outputLayoutOf(c);
        if (layout != spatial::Layout::Stereo)
            return makeError(ErrorCode::InvalidArgument,
                             std::string("EngineConfig.hrtf: binaural output needs a stereo output layout, "
                                         "found ") +
                                 spatial::toString(layout) + " (outputLayout / outputChannels)");
        if (c.hrtf->sampleRate() != c.sampleRate)
            return makeError(ErrorCode::InvalidArgument,
                             "EngineConfig.hrtf: expected an Hrtf prepared for sampleRate " +
                                 std::to_string(c.sampleRate) + ", found one for " +
                                 std::to_string(c.hrtf->sampleRate()) + " (" + c.hrtf->path() + ")");
    }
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
    if (c.commandQueueCapacity < 16 || c.commandQueueCapacity > (1 << 22))
        return bad("commandQueueCapacity", "16..4194304", c.commandQueueCapacity);
    if (c.commandOverflowCapacity < 0 || c.commandOverflowCapacity > (1 << 24))
        return bad("commandOverflowCapacity", "0..16777216", c.commandOverflowCapacity);
    if (c.eventQueueCapacity < 16) return bad("eventQueueCapacity", ">= 16", c.eventQueueCapacity);
    if (!(c.gainSmoothingSeconds >= 0.0 && c.gainSmoothingSeconds <= 1.0))
        return bad("gainSmoothingSeconds", "0..1", c.gainSmoothingSeconds);
    if (c.stealFadeFrames < 0) return bad("stealFadeFrames", ">= 0", double(c.stealFadeFrames));
    if (c.realVoiceBudget < 0) return bad("realVoiceBudget", ">= 0 (0 = no budget)", c.realVoiceBudget);
    if (std::isnan(c.virtualThresholdDb) || c.virtualThresholdDb > 0.0)
        return bad("virtualThresholdDb", "<= 0 dB, or -inf to disable", c.virtualThresholdDb);
    if (!(c.maxLatencySeconds >= 0.0 && c.maxLatencySeconds <= 60.0))
        return bad("maxLatencySeconds", "0..60", c.maxLatencySeconds);
    return {};
}

Engine::Impl::Impl(const EngineConfig& cfg)
    : config(cfg), channels(cfg.outputChannels),
      smoothingFrames(int64_t(std::llround(cfg.gainSmoothingSeconds * cfg.sampleRate))),
      physicalVoices(cfg.voiceCapacity + kStealReserve),
      maxLiveVoiceIds(cfg.voiceCapacity + kStealReserve + cfg.commandQueueCapacity),
      maxLatencyFrames(int64_t(std::llround(cfg.maxLatencySeconds * cfg.sampleRate))),
      commands(size_t(cfg.commandQueueCapacity)), events(size_t(cfg.eventQueueCapacity)),
      endings(size_t(maxLiveVoiceIds)), retired(256), streamSlots(size_t(cfg.streamCapacity)),
      meters(new BusMeterAtomics[size_t(cfg.busCapacity)]), streams(cfg.streamCapacity), pool(physicalVoices),
      mixer(cfg, channels, cfg.voiceCapacity + kStealReserve + 2 * cfg.commandQueueCapacity),
      virtuals(cfg, physicalVoices), spatial(cfg, physicalVoices) {
    for (auto& slot : streamSlots) {
        slot.capacityFrames = cfg.streamRingFrames;
        slot.ring.reset(new float[size_t(cfg.streamRingFrames) * 2]());
    }
    block.pending.items.resize(size_t(cfg.commandQueueCapacity));
    loader = std::make_unique<Loader>(streamSlots, cfg.limits, cfg.streamThresholdFrames);
}

Engine::Impl::~Impl() {
    loader.reset();
    delete block.plan;
    delete pendingPlan.exchange(nullptr);
    RenderPlan* old = nullptr;
    while (retired.pop(old))
        delete old;
    for (RenderPlan* p : graph.unpublished)
        delete p;
}

Result<std::unique_ptr<Engine>> Engine::create(const EngineConfig& config) {
    if (auto valid = validate(config); !valid) return std::move(valid).error();
    (void)sincTable(); // build the interpolation tables here, never on the audio thread
    auto impl = std::make_unique<Impl>(config);
    if (config.hrtf) { // binaural: every voice slot's renderer, allocated here, never on the audio thread
        for (spatial::BinauralRenderer& renderer : impl->spatial.renderers)
            if (auto prepared = renderer.prepare(config.hrtf); !prepared) return std::move(prepared).error();
    }
    BusRecord master;
    master.name = "master";
    master.live = true;
    impl->graph.buses.push_back(std::move(master));
    if (auto published = impl->publishPlan(); !published) return std::move(published).error();
    return std::unique_ptr<Engine>(new Engine(std::move(impl)));
}

Engine::Engine(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
Engine::~Engine() = default;

const EngineConfig& Engine::config() const noexcept {
    return m_impl->config;
}

// ---- the command channel -----------------------------------------------------------------------

uint64_t Engine::Impl::inFlight() const noexcept {
    return channel.sentCommands - appliedCommands.load(std::memory_order_acquire);
}

void Engine::Impl::reportDropped(int64_t count) {
    commandsDropped.fetch_add(count, std::memory_order_relaxed);
    EngineEvent event{};
    event.type = EngineEventType::QueueOverflow;
    event.frame = renderedFrames.load(std::memory_order_acquire);
    event.count = count;
    backlog(event);
}

bool Engine::Impl::send(Command command) {
    command.sequence = channel.nextSequence++;
    if (command.frame >= 0) command.frame += registry.frameOrigin;
    // In flight never exceeds the pending heap's room, so the audio thread drains the whole queue at every
    // block start and a command due now is never stuck behind a full heap.
    if (channel.overflow.empty() && inFlight() < uint64_t(config.commandQueueCapacity)) {
        const bool pushed = commands.push(command);
        assert(pushed && "in flight <= capacity, so the queue has room");
        if (pushed) {
            ++channel.sentCommands;
            return true;
        }
    }
    if (channel.overflow.size() >= size_t(config.commandOverflowCapacity)) {
        reportDropped(1);
        return false;
    }
    channel.overflow.push_back(command);
    commandsDeferred.fetch_add(1, std::memory_order_relaxed);
    return true;
}

void Engine::Impl::flushOverflow() {
    while (!channel.overflow.empty() && inFlight() < uint64_t(config.commandQueueCapacity)) {
        if (!commands.push(channel.overflow.front())) break;
        ++channel.sentCommands;
        channel.overflow.pop_front();
    }
}

// ---- events ------------------------------------------------------------------------------------

void Engine::Impl::backlog(const EngineEvent& event) {
    if (channel.eventBacklog.size() < kEventBacklogCapacity) {
        channel.eventBacklog.push_back(event);
        return;
    }
    ++channel.backlogDropped;
    eventsDropped.fetch_add(1, std::memory_order_relaxed);
}

void Engine::Impl::handleEvent(const EngineEvent& event) {
    backlog(event);
}

bool Engine::Impl::releaseVoice(uint32_t id) {
    auto it = registry.liveVoices.find(id);
    if (it == registry.liveVoices.end()) return false;
    if (it->second.streamSlot >= 0) {
        loader->closeStream(it->second.streamSlot);
        streams.closingStreamSlots.push_back(it->second.streamSlot);
    }
    untrackVoice(id);
    return true;
}

void Engine::Impl::recycleStreamSlots() {
    for (auto it = streams.closingStreamSlots.begin(); it != streams.closingStreamSlots.end();) {
        if (loader->slotClosed(*it)) {
            streams.freeStreamSlots.push_back(*it);
            it = streams.closingStreamSlots.erase(it);
        } else {
            ++it;
        }
    }
}

void Engine::Impl::handleEnd(const VoiceEndRecord& record) {
    releaseVoice(record.voiceId);
    EngineEvent event{};
    event.type = record.type;
    event.voice = VoiceHandle{record.voiceId};
    event.frame = record.frame;
    event.reason = record.reason;
    backlog(event);
}

void Engine::Impl::drainAudioEvents() {
    // Informational events first: a voice's start comes before its end at the same frame.
    EngineEvent event;
    while (events.pop(event))
        handleEvent(event);
    VoiceEndRecord end;
    while (endings.pop(end))
        handleEnd(end);
}

// ---- housekeeping ------------------------------------------------------------------------------

void Engine::update() {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    m.drainAudioEvents();
    m.collectRetired();
    m.flushOverflow();
    m.pollLoads();
    m.resolveDeferredPlays(-1, false);
    m.recycleStreamSlots();
    std::erase_if(m.library.sounds, [](const auto& entry) {
        return entry.second.unloadRequested && entry.second.activeVoices == 0 && !entry.second.loading;
    });
}

std::vector<EngineEvent> Engine::takeEvents() {
    update();
    Impl& m = *m_impl;
    std::vector<EngineEvent> out;
    out.swap(m.channel.eventBacklog);
    if (m.channel.backlogDropped > 0) {
        EngineEvent overflow{};
        overflow.type = EngineEventType::QueueOverflow;
        overflow.frame = m.renderedFrames.load(std::memory_order_acquire);
        overflow.count = m.channel.backlogDropped;
        out.push_back(overflow);
        m.channel.backlogDropped = 0;
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const EngineEvent& a, const EngineEvent& b) { return a.frame < b.frame; });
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
    s.commandsDeferred = m.commandsDeferred.load(std::memory_order_relaxed);
    s.commandsLate = m.commandsLate.load(std::memory_order_relaxed);
    s.eventsDropped = m.eventsDropped.load(std::memory_order_relaxed);
    s.streamStarvedFrames = m.streamStarvedFrames.load(std::memory_order_relaxed);
    s.planSwaps = m.planSwaps.load(std::memory_order_relaxed);
    s.faultyNodes = m.faultyNodes.load(std::memory_order_relaxed);
    s.virtualVoices = m.virtualVoicesNow.load(std::memory_order_relaxed);
    s.virtualVoiceFrames = m.virtualVoiceFrames.load(std::memory_order_relaxed);
    return s;
}

EngineUsage Engine::usage() const {
    const Impl& m = *m_impl;
    EngineUsage u;
    u.liveVoiceIds = int(m.registry.liveVoices.size());
    u.maxLiveVoiceIds = m.maxLiveVoiceIds;
    u.deferredPlays = int(m.library.deferredPlays.size());
    for (const BusRecord& bus : m.graph.buses) {
        if (!bus.live) continue;
        ++u.buses;
        u.nodes += int(bus.inserts.size());
    }
    u.busSlotsFree = m.config.busCapacity - u.buses;
    u.streamsInUse = m.config.streamCapacity - int(m.streams.freeStreamSlots.size());
    u.sounds = int(m.library.sounds.size());
    u.commandsInFlight = int(m.inFlight());
    u.commandsWaiting = int(m.channel.overflow.size());
    u.voiceGroups = int(m.registry.groupVoiceCounts.size());
    return u;
}

MemoryFootprint Engine::memoryFootprint() const {
    const Impl& m = *m_impl;
    MemoryFootprint f;
    f.voiceSlots = m.physicalVoices;
    // slot state + its 3D state + its share of the id map (two buckets of key and value) + free list +
    // active list (twice, for holes) + index + frozen list and index + the two bulk-thaw scratch lists
    f.bytesPerVoiceSlot = int64_t(sizeof(VoiceSlot)) + int64_t(sizeof(SpatialVoice)) +
                          2 * int64_t(sizeof(uint32_t) + sizeof(int)) + 9 * int64_t(sizeof(int));
    f.voiceBytes = f.bytesPerVoiceSlot * f.voiceSlots;
    for (const BusRuntime& bus : m.mixer.busState)
        f.busBytes +=
            int64_t(sizeof(BusRuntime) + bus.buffer.capacity() * sizeof(float) + bus.insertAwake.capacity());
    for (const StreamSlot& slot : m.streamSlots)
        f.streamBytes += int64_t(sizeof(StreamSlot)) + slot.capacityFrames * 2 * 4;
    f.queueBytes =
        int64_t((m.commands.capacity() + m.block.pending.items.size()) * sizeof(Command) +
                m.events.capacity() * sizeof(EngineEvent) + m.endings.capacity() * sizeof(VoiceEndRecord));
    f.scratchBytes =
        int64_t((m.mixer.scratchLeft.size() + m.mixer.scratchRight.size() + m.mixer.envelope.size() +
                 m.mixer.sendEnvelope.size() + m.mixer.window.size() + m.mixer.edgeScratch.size()) *
                sizeof(float));
    for (const auto& [id, record] : m.library.sounds)
        if (record.data) f.soundBytes += int64_t(record.data->storage.capacity() * sizeof(float));
    return f;
}

bool Engine::idle() {
    update();
    return m_impl->registry.liveVoices.empty() && m_impl->commands.empty() &&
           m_impl->channel.overflow.empty();
}

int64_t Engine::renderedFrames() const noexcept {
    return m_impl->renderedFrames.load(std::memory_order_acquire);
}

void Engine::waitForStreams(int frames) {
    Impl& m = *m_impl;
    // Plays due in the next block whose sound is still loading: wait for it (offline renders only call
    // this), so the voice starts on its frame whatever the loader's speed.
    m.resolveDeferredPlays(m.renderedFrames.load(std::memory_order_acquire) + frames, true);
    m.flushOverflow();
    if (m.config.streamCapacity > 0) m.loader->waitForStreams();
}

} // namespace segue
