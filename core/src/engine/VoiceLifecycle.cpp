// Engine: the one lifecycle of a voice on the audio thread ([audio], noexcept): a slot is taken (or
// stolen) when its start command applies, the voice plays, may fade out (Stopping), and ends exactly
// once, with one end record to the control thread (VoiceEndRecord). The pool's lists: activeList holds
// the slots the block visits in start order (the mixing order); removals leave holes that
// compactActive() closes in one pass, so ending or freezing N voices costs O(N), not O(N^2).
#include "EngineImpl.h"

#include <algorithm>

namespace segue {

using namespace detail;

VoicePool::VoicePool(int physicalVoices) : voices(size_t(physicalVoices)), voiceIds(physicalVoices) {
    freeVoiceSlots.reserve(size_t(physicalVoices));
    for (int i = physicalVoices - 1; i >= 0; --i)
        freeVoiceSlots.push_back(i);
    // Holes are closed before anything is appended, so the list never outgrows the slots.
    activeList.reserve(size_t(physicalVoices) * 2);
    activeIndex.assign(size_t(physicalVoices), -1);
    frozenList.reserve(size_t(physicalVoices));
    frozenIndex.assign(size_t(physicalVoices), -1);
    thawScratch.assign(size_t(physicalVoices), 0);
    mergeScratch.assign(size_t(physicalVoices) * 2, 0);
}

void Engine::Impl::reportEnd(uint32_t voiceId, EngineEventType type, VoiceEndReason why,
                             int64_t frame) noexcept {
    // The queue has room for every voice id the control thread tracks: this push cannot fail.
    const bool pushed = endings.push(VoiceEndRecord{voiceId, type, why, frame});
    assert(pushed && "the end queue holds every live voice id");
    if (!pushed) eventsDropped.fetch_add(1, std::memory_order_relaxed);
    if (type == EngineEventType::VoiceRejected) voicesRejected.fetch_add(1, std::memory_order_relaxed);
}

int Engine::Impl::stealVoice(int64_t frame) noexcept {
    for (;;) {
        int victim = -1;
        const auto consider = [&](int slot) {
            const VoiceSlot& v = pool.voices[size_t(slot)];
            if (v.state != VoiceState::Playing) return;
            if (victim < 0) {
                victim = slot;
                return;
            }
            const VoiceSlot& best = pool.voices[size_t(victim)];
            bool better = false;
            switch (config.stealPolicy) {
            case StealPolicy::Oldest:
                better = v.startedFrame < best.startedFrame;
                break;
            case StealPolicy::Quietest:
                better = v.audibility < best.audibility;
                break;
            case StealPolicy::LowestPriority:
                better = v.priority < best.priority ||
                         (v.priority == best.priority && v.startedFrame < best.startedFrame);
                break;
            case StealPolicy::Reject:
                break;
            }
            if (better) victim = slot;
        };
        for (const int slot : pool.activeList)
            if (slot >= 0) consider(slot);
        for (const int slot : pool.frozenList)
            consider(slot);
        // A frozen victim is brought to the command's frame (not the block's start) before it fades out.
        if (victim >= 0 && pool.voices[size_t(victim)].frozen && !thawVoice(victim, frame))
            continue; // it ended by then
        return victim;
    }
}

void Engine::Impl::startVoice(const StartVoice& a, uint32_t group, int64_t frame) noexcept {
    const int busSlot = planBusSlot(a.bus);
    if (busSlot < 0) {
        reportEnd(a.voiceId, EngineEventType::VoiceRejected, VoiceEndReason::UnknownBus, frame);
        return;
    }
    if (pool.liveVoiceCount >= config.voiceCapacity) {
        const int victim = config.stealPolicy == StealPolicy::Reject ? -1 : stealVoice(frame);
        if (victim < 0) {
            reportEnd(a.voiceId, EngineEventType::VoiceRejected, VoiceEndReason::NoSlot, frame);
            return;
        }
        const uint32_t stolenId = pool.voices[size_t(victim)].id;
        stopVoice(victim, std::max<int64_t>(1, config.stealFadeFrames), FadeCurve::Linear, frame);
        voicesStolen.fetch_add(1, std::memory_order_relaxed);
        emit({EngineEventType::VoiceStolen, VoiceHandle{stolenId}, frame, 0});
    }
    if (pool.freeVoiceSlots.empty()) {
        // Every reserve slot is fading out a stolen voice: cut the oldest of them.
        int oldest = -1;
        for (const int slot : pool.activeList)
            if (slot >= 0 && pool.voices[size_t(slot)].state == VoiceState::Stopping &&
                (oldest < 0 ||
                 pool.voices[size_t(slot)].startedFrame < pool.voices[size_t(oldest)].startedFrame))
                oldest = slot;
        if (oldest < 0) {
            reportEnd(a.voiceId, EngineEventType::VoiceRejected, VoiceEndReason::NoSlot, frame);
            return;
        }
        endVoice(oldest, VoiceEndReason::Stopped, frame);
    }
    if (pool.activeList.size() == pool.activeList.capacity())
        pool.compactActive(); // never grows past its reservation
    const int slot = pool.freeVoiceSlots.back();
    pool.freeVoiceSlots.pop_back();
    VoiceSlot& v = pool.voices[size_t(slot)];
    v = VoiceSlot{};
    v.id = a.voiceId;
    v.group = group;
    v.state = VoiceState::Playing;
    v.sound = a.sound;
    v.streamSlot = a.streamSlot;
    v.streamGeneration = a.streamGeneration;
    v.busIndex = uint32_t(busSlot);
    v.busId = a.bus;
    v.tier = a.tier;
    v.loop = a.loop;
    v.loopStart = a.loopStart;
    v.loopEnd = a.loopEnd;
    v.baseRatio = a.pitchRatio * double(a.sound->sampleRate) / double(config.sampleRate);
    v.pitchSemitones = Ramp::settled(a.pitchSemitones);
    v.gainLinear = Ramp::settled(a.gainLinear);
    v.pan = Ramp::settled(a.pan);
    v.fadeInFrames = a.fadeInFrames;
    v.fadeInCurve = a.fadeInCurve;
    v.priority = a.priority;
    v.whenVirtual = a.whenVirtual;
    v.startOffsetFrames = a.offsetFrames;
    v.startedFrame = frame;
    v.startOrder = pool.nextStartOrder++;
    v.step = voiceStep(v);
    if (a.streamSlot >= 0) {
        // Streams are unrolled by the loader: the voice reads its own timeline from 0.
        v.position = SourcePosition{0, 0};
        v.loop = LoopMode::Once;
    } else {
        v.position = SourcePosition{a.offsetFrames, 0};
        if (v.loop == LoopMode::Loop && v.position.frame >= v.loopEnd) v.position.frame = v.loopStart;
    }
    if (a.spatial != nullptr) startSpatial(v, slot, *a.spatial, frame);
    pool.voiceIds.insert(v.id, slot);
    noteVoiceChange(v.busIndex, frame, +1);
    pool.activeIndex[size_t(slot)] = int(pool.activeList.size());
    pool.activeList.push_back(slot);
    ++pool.liveVoiceCount;
    if (config.realVoiceBudget > 0)
        virtuals.virtualFullPending = true; // rank it against every voice at the grid
    voicesStarted.fetch_add(1, std::memory_order_relaxed);
    if (pool.liveVoiceCount > peakVoices.load(std::memory_order_relaxed))
        peakVoices.store(pool.liveVoiceCount, std::memory_order_relaxed);
    emit({EngineEventType::VoiceStarted, VoiceHandle{v.id}, frame, 0});
}

void Engine::Impl::stopVoice(int slot, int64_t fadeFrames, FadeCurve curve, int64_t frame,
                             VoiceEndReason why) noexcept {
    VoiceSlot& v = pool.voices[size_t(slot)];
    if (fadeFrames == 0) {
        endVoice(slot, why, frame);
    } else if (v.state == VoiceState::Playing) { // a voice already fading out keeps its fade
        v.state = VoiceState::Stopping;
        v.stopReason = why;
        --pool.liveVoiceCount;
        v.fadeOutFrames = fadeFrames;
        v.fadeOutPosition = 0;
        v.fadeOutCurve = curve;
    }
}

void Engine::Impl::stopVoices(uint32_t group, int64_t fadeFrames, FadeCurve curve, int64_t frame) noexcept {
    // Frozen voices of the group are brought to `frame` in one pass, then everything stops there.
    int count = 0;
    for (const int slot : pool.frozenList)
        if (group == 0 || pool.voices[size_t(slot)].group == group) pool.thawScratch[size_t(count++)] = slot;
    thawVoices(count, frame);
    const VoiceEndReason reason = group == 0 ? VoiceEndReason::Stopped : VoiceEndReason::GroupStopped;
    for (size_t i = 0; i < pool.activeList.size(); ++i) {
        const int slot = pool.activeList[i];
        if (slot < 0) continue;
        VoiceSlot& v = pool.voices[size_t(slot)];
        if (group != 0 && v.group != group) continue;
        stopVoice(slot, fadeFrames, curve, frame, reason);
    }
    pool.compactActive();
}

void Engine::Impl::endVoice(int slot, VoiceEndReason why, int64_t frame) noexcept {
    VoiceSlot& v = pool.voices[size_t(slot)];
    if (v.state == VoiceState::Free) return;
    if (v.state == VoiceState::Playing) --pool.liveVoiceCount;
    reportEnd(v.id, EngineEventType::VoiceEnded, why, frame);
    noteVoiceChange(v.busIndex, frame, -1);
    pool.voiceIds.erase(v.id);
    if (v.frozen)
        pool.removeFrozen(slot);
    else
        pool.removeActive(slot);
    if (config.realVoiceBudget > 0) virtuals.virtualFullPending = true; // a budget place may have come free
    v.state = VoiceState::Free;
    v.id = 0;
    pool.freeVoiceSlots.push_back(slot);
}

void Engine::Impl::renderVoices(int64_t segmentStart, int offset, int frames) noexcept {
    if (frames <= 0) return;
    for (size_t i = 0; i < pool.activeList.size(); ++i) {
        const int slot = pool.activeList[i];
        if (slot >= 0) renderVoice(pool.voices[size_t(slot)], slot, segmentStart, offset, frames);
    }
    pool.compactActive();
}

// ---- the pool's lists ----------------------------------------------------------------------------

void VoicePool::insertActive(int slot) noexcept {
    compactActive();
    const uint64_t order = voices[size_t(slot)].startOrder;
    const auto at = std::lower_bound(activeList.begin(), activeList.end(), order,
                                     [&](int s, uint64_t o) { return voices[size_t(s)].startOrder < o; });
    const size_t index = size_t(at - activeList.begin());
    activeList.insert(at, slot); // within the capacity reserved at creation: no allocation
    for (size_t i = index; i < activeList.size(); ++i)
        activeIndex[size_t(activeList[i])] = int(i);
}

void VoicePool::removeActive(int slot) noexcept {
    const int index = activeIndex[size_t(slot)];
    if (index < 0) return;
    activeList[size_t(index)] = -1;
    activeIndex[size_t(slot)] = -1;
    ++activeHoles;
}

void VoicePool::compactActive() noexcept {
    if (activeHoles == 0) return;
    size_t kept = 0;
    for (size_t i = 0; i < activeList.size(); ++i) {
        const int slot = activeList[i];
        if (slot < 0) continue;
        activeIndex[size_t(slot)] = int(kept);
        activeList[kept++] = slot;
    }
    activeList.resize(kept);
    activeHoles = 0;
}

void VoicePool::removeFrozen(int slot) noexcept {
    const int index = frozenIndex[size_t(slot)];
    const int last = frozenList.back();
    frozenList[size_t(index)] = last;
    frozenIndex[size_t(last)] = index;
    frozenList.pop_back();
    frozenIndex[size_t(slot)] = -1;
    voices[size_t(slot)].frozen = false;
}

} // namespace segue
