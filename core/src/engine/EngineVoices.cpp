// Engine: voices as the control thread knows them ([control]): ids, groups, plays and the commands
// that reach a voice. A voice is tracked from play() until its one end record arrives from the audio
// thread (VoiceEndRecord), or until it is rejected here before it ever reached the audio thread.
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>

namespace segue {

using namespace detail;

StreamSlotTable::StreamSlotTable(int streamCapacity) : streamGenerations(size_t(streamCapacity), 0) {
    for (int i = streamCapacity - 1; i >= 0; --i)
        freeStreamSlots.push_back(i);
}

uint32_t Engine::Impl::issueVoiceId() {
    // Ids wrap at 2^32: skip 0 and every id still alive, so a handle never names two voices at once.
    for (;;) {
        const uint32_t id = registry.nextVoiceId++;
        if (registry.nextVoiceId == 0) registry.nextVoiceId = 1;
        if (id != 0 && registry.liveVoices.count(id) == 0) return id;
    }
}

void Engine::Impl::trackVoice(uint32_t id, const VoiceRecord& record) {
    registry.liveVoices[id] = record;
    if (record.group != 0) ++registry.groupVoiceCounts[record.group];
    if (auto sound = library.sounds.find(record.soundId); sound != library.sounds.end())
        ++sound->second.activeVoices;
}

void Engine::Impl::untrackVoice(uint32_t id) {
    auto it = registry.liveVoices.find(id);
    if (it == registry.liveVoices.end()) return;
    if (it->second.group != 0) {
        auto g = registry.groupVoiceCounts.find(it->second.group);
        if (g != registry.groupVoiceCounts.end() && --g->second <= 0) registry.groupVoiceCounts.erase(g);
    }
    if (auto sound = library.sounds.find(it->second.soundId); sound != library.sounds.end())
        --sound->second.activeVoices;
    registry.liveVoices.erase(it);
}

void Engine::Impl::rejectOnControl(uint32_t voiceId, VoiceEndReason reason) {
    if (!releaseVoice(voiceId)) return;
    voicesRejected.fetch_add(1, std::memory_order_relaxed);
    EngineEvent event{};
    event.type = EngineEventType::VoiceRejected;
    event.voice = VoiceHandle{voiceId};
    event.frame = renderedFrames.load(std::memory_order_acquire);
    event.reason = reason;
    backlog(event);
}

VoiceEndReason Engine::Impl::startPlay(uint32_t voiceId, uint32_t group, const SoundRecord& record,
                                       const PlayParams& params) {
    const SoundData& data = *record.data;
    int64_t loopEnd = params.loopEndFrame < 0 ? data.frames : std::min(params.loopEndFrame, data.frames);
    int64_t loopStart = std::clamp<int64_t>(params.loopStartFrame, 0, data.frames);
    LoopMode loop = params.loop;
    if (loop == LoopMode::Loop && loopEnd <= loopStart) loop = LoopMode::Once; // empty loop: play once
    const int64_t offset = std::clamp<int64_t>(params.offsetFrames, 0, data.frames);

    StartVoice a{};
    a.voiceId = voiceId;
    a.sound = &data;
    a.streamSlot = -1;
    a.bus = params.bus.valid() ? params.bus.id : busHandleId(0, 0);
    a.gainLinear = dbToLinear(params.gainDb);
    a.pan = float(std::clamp(params.pan, -1.0, 1.0));
    a.pitchSemitones = params.pitchSemitones;
    a.pitchRatio = params.pitchRatio > 0.0 && std::isfinite(params.pitchRatio) ? params.pitchRatio : 1.0;
    a.loopStart = loopStart;
    a.loopEnd = loopEnd;
    a.offsetFrames = offset;
    a.fadeInFrames = std::max<int64_t>(0, params.fadeIn.frames);
    a.fadeInCurve = params.fadeIn.curve;
    a.loop = loop;
    a.tier = params.interpolation.value_or(config.interpolation);
    a.priority = params.priority;
    a.whenVirtual = params.whenVirtual;
    a.spatial = nullptr;
    if (params.spatial) { // kept in the voice's record until its end: the command points there
        VoiceRecord& voice = registry.liveVoices[voiceId];
        voice.spatial = params.spatial;
        a.spatial = &*voice.spatial;
    }

    if (data.streamed) {
        recycleStreamSlots();
        if (streams.freeStreamSlots.empty()) return VoiceEndReason::NoSlot;
        const int slot = streams.freeStreamSlots.back();
        streams.freeStreamSlots.pop_back();
        const uint32_t generation = ++streams.streamGenerations[size_t(slot)];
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
        loader->openStream(request);
    }
    Command c{};
    c.frame = params.startFrame;
    c.group = group;
    c.body = a;
    if (!send(c)) {
        if (a.streamSlot >= 0) {
            loader->closeStream(a.streamSlot);
            streams.closingStreamSlots.push_back(a.streamSlot);
        }
        return VoiceEndReason::Dropped;
    }
    registry.liveVoices[voiceId].streamSlot = a.streamSlot;
    return VoiceEndReason::None;
}

VoiceHandle Engine::play(SoundHandle sound, const PlayParams& params) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    Impl& m = *m_impl;
    auto it = m.library.sounds.find(sound.id);
    const auto refuse = [&]() -> VoiceHandle {
        m.voicesRejected.fetch_add(1, std::memory_order_relaxed);
        return {};
    };
    if (it == m.library.sounds.end() || it->second.unloadRequested) return refuse();
    if (params.spatial && !validate(*params.spatial)) return refuse(); // see validate(const Voice3D&)
    SoundRecord& record = it->second;
    if (record.loading) m.pollLoads(); // takes finished loads into their records, never waits
    if (!record.loading && !record.data) return refuse();
    if (int(m.registry.liveVoices.size()) >= m.maxLiveVoiceIds) return refuse();

    const uint32_t group = params.group.valid() ? params.group.id : m.registry.defaultGroup;
    const uint32_t id = m.issueVoiceId();
    m.trackVoice(id, VoiceRecord{sound.id, -1, group, record.loading, params.spatial});
    if (record.loading) {
        PlayParams absolute = params; // waits with an absolute start frame (update() sends it at origin 0)
        if (absolute.startFrame >= 0) absolute.startFrame += m.registry.frameOrigin;
        m.library.deferredPlays.push_back(DeferredPlay{id, sound.id, group, absolute});
        return VoiceHandle{id};
    }
    if (const VoiceEndReason refused = m.startPlay(id, group, record, params);
        refused != VoiceEndReason::None) {
        m.untrackVoice(id);
        if (refused != VoiceEndReason::Dropped) m.voicesRejected.fetch_add(1, std::memory_order_relaxed);
        return {};
    }
    return VoiceHandle{id};
}

namespace {
DeferredPlay* findDeferred(std::vector<DeferredPlay>& plays, uint32_t voiceId) {
    for (DeferredPlay& p : plays)
        if (p.voiceId == voiceId) return &p;
    return nullptr;
}
} // namespace

bool Engine::stop(VoiceHandle voice, const Fade& fadeOut, int64_t atFrame) {
    Impl& m = *m_impl;
    if (!voice.valid()) return true;
    auto it = m.registry.liveVoices.find(voice.id);
    if (it != m.registry.liveVoices.end() && it->second.waiting) {
        std::erase_if(m.library.deferredPlays, [&](const DeferredPlay& p) { return p.voiceId == voice.id; });
        m.rejectOnControl(voice.id, VoiceEndReason::Cancelled);
        return true;
    }
    return m.send(
        makeCommand(StopVoice{voice.id, std::max<int64_t>(0, fadeOut.frames), fadeOut.curve}, atFrame));
}

bool Engine::stopAll(const Fade& fadeOut, int64_t atFrame) {
    Impl& m = *m_impl;
    std::vector<DeferredPlay> cancelled;
    cancelled.swap(m.library.deferredPlays);
    for (const DeferredPlay& p : cancelled)
        m.rejectOnControl(p.voiceId, VoiceEndReason::Cancelled);
    return m.send(makeCommand(StopAll{std::max<int64_t>(0, fadeOut.frames), fadeOut.curve}, atFrame));
}

bool Engine::setVoiceGain(VoiceHandle voice, double gainDb, int64_t atFrame, int64_t rampFrames) {
    Impl& m = *m_impl;
    if (!voice.valid()) return true;
    if (DeferredPlay* p = findDeferred(m.library.deferredPlays, voice.id)) {
        p->params.gainDb = gainDb;
        return true;
    }
    return m.send(makeCommand(VoiceGain{voice.id, dbToLinear(gainDb), rampFrames}, atFrame));
}
bool Engine::setVoicePan(VoiceHandle voice, double pan, int64_t atFrame, int64_t rampFrames) {
    Impl& m = *m_impl;
    if (!voice.valid()) return true;
    if (DeferredPlay* p = findDeferred(m.library.deferredPlays, voice.id)) {
        p->params.pan = std::clamp(pan, -1.0, 1.0);
        return true;
    }
    return m.send(makeCommand(VoicePan{voice.id, std::clamp(pan, -1.0, 1.0), rampFrames}, atFrame));
}
bool Engine::setVoicePitch(VoiceHandle voice, double semitones, int64_t atFrame, int64_t rampFrames) {
    Impl& m = *m_impl;
    if (!voice.valid()) return true;
    if (DeferredPlay* p = findDeferred(m.library.deferredPlays, voice.id)) {
        p->params.pitchSemitones = semitones;
        return true;
    }
    return m.send(makeCommand(VoicePitch{voice.id, semitones, rampFrames}, atFrame));
}

bool Engine::voiceLive(VoiceHandle voice) const {
    return voice.valid() && m_impl->registry.liveVoices.count(voice.id) != 0;
}

// ---- groups ------------------------------------------------------------------------------------

VoiceGroup Engine::createVoiceGroup() {
    Impl& m = *m_impl;
    uint32_t id = m.registry.nextGroupId++;
    if (m.registry.nextGroupId == 0) m.registry.nextGroupId = 1;
    return VoiceGroup{id};
}

bool Engine::stopGroup(VoiceGroup group, const Fade& fadeOut, int64_t atFrame) {
    Impl& m = *m_impl;
    if (!group.valid()) return true;
    std::vector<DeferredPlay> kept;
    std::vector<uint32_t> cancelled;
    for (DeferredPlay& p : m.library.deferredPlays) {
        if (p.group == group.id)
            cancelled.push_back(p.voiceId);
        else
            kept.push_back(std::move(p));
    }
    m.library.deferredPlays = std::move(kept);
    for (uint32_t id : cancelled)
        m.rejectOnControl(id, VoiceEndReason::Cancelled);
    return m.send(
        makeCommand(StopGroup{group.id, std::max<int64_t>(0, fadeOut.frames), fadeOut.curve}, atFrame));
}

int Engine::groupVoices(VoiceGroup group) const {
    auto it = m_impl->registry.groupVoiceCounts.find(group.id);
    return it == m_impl->registry.groupVoiceCounts.end() ? 0 : it->second;
}

int64_t Engine::setFrameOrigin(int64_t origin) {
    const int64_t previous = m_impl->registry.frameOrigin;
    m_impl->registry.frameOrigin = origin;
    return previous;
}

VoiceGroup Engine::setDefaultVoiceGroup(VoiceGroup group) {
    const VoiceGroup previous{m_impl->registry.defaultGroup};
    m_impl->registry.defaultGroup = group.id;
    return previous;
}

} // namespace segue
