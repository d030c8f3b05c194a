// Engine: the audio thread's block loop. Everything here is [audio] and noexcept: no allocation (every
// container was sized at creation and only used within its capacity), no lock, no I/O.
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace segue {

using namespace detail;

void PendingHeap::push(const Command& c) noexcept {
    size_t i = size++;
    items[i] = c;
    while (i > 0) {
        const size_t parent = (i - 1) / 2;
        if (!before(items[i], items[parent])) break;
        std::swap(items[i], items[parent]);
        i = parent;
    }
}

void PendingHeap::pop() noexcept {
    items[0] = items[--size];
    size_t i = 0;
    for (;;) {
        const size_t l = 2 * i + 1, r = l + 1;
        size_t best = i;
        if (l < size && before(items[l], items[best])) best = l;
        if (r < size && before(items[r], items[best])) best = r;
        if (best == i) break;
        std::swap(items[i], items[best]);
        i = best;
    }
}

void Engine::render(float* out, int frames) noexcept {
    Impl& m = *m_impl;
    detail::t_insideRender = true;
    int done = 0;
    while (done < frames) {
        const int n = std::min(frames - done, m.config.blockFrames);
        m.renderBlock(out + size_t(done) * size_t(m.channels), n);
        done += n;
    }
    detail::t_insideRender = false;
}

void Engine::Impl::emit(const EngineEvent& event) noexcept {
    if (!events.push(event)) eventsDropped.fetch_add(1, std::memory_order_relaxed);
}

void Engine::Impl::swapPlan() noexcept {
    if (pendingPlan.load(std::memory_order_relaxed) == nullptr) return;
    if (plan != nullptr && retired.capacity() == 0) return;
    RenderPlan* next = pendingPlan.exchange(nullptr, std::memory_order_acq_rel);
    if (next == nullptr) return;
    if (plan != nullptr && !retired.push(plan)) {
        // The control thread has not collected old plans: keep the current one, try next block.
        RenderPlan* expected = nullptr;
        if (!pendingPlan.compare_exchange_strong(expected, next, std::memory_order_acq_rel))
            retired.push(next);
        return;
    }
    plan = next;
    planSwaps.fetch_add(1, std::memory_order_relaxed);
    std::fill(planParent.begin(), planParent.end(), kNoBus);
    for (const PlanBus& bus : plan->order) {
        planParent[bus.index] = bus.parent;
        BusRuntime& state = busState[bus.index];
        std::fill(state.insertAwake.begin(), state.insertAwake.end(), uint8_t{1});
    }
    recomputeSolo();
}

float* Engine::Impl::touchBus(uint32_t index, int frames) noexcept {
    BusRuntime& bus = busState[index];
    if (!bus.touched) {
        for (int c = 0; c < channels; ++c)
            std::memset(bus.buffer.data() + size_t(c) * size_t(config.blockFrames), 0,
                        sizeof(float) * size_t(frames));
        bus.touched = true;
    }
    return bus.buffer.data();
}

void Engine::Impl::renderBlock(float* out, int frames) noexcept {
    swapPlan();
    const int64_t blockStart = frameCursor;
    const int64_t blockEnd = blockStart + frames;
    currentBlockFrames = frames;

    Command command;
    while (!pending.full() && commands.pop(command))
        pending.push(command);

    for (const PlanBus& bus : plan->order)
        busState[bus.index].touched = false;
    blockBusEvents.clear();
    blockNodeEvents.clear();

    int64_t cursor = blockStart;
    virtualFramesThisBlock = 0;
    while (cursor < blockEnd) {
        while (pending.size > 0 && pending.top().frame <= cursor) {
            applyCommand(pending.top(), blockStart);
            pending.pop();
        }
        int64_t next = blockEnd;
        if (pending.size > 0 && pending.top().frame < blockEnd) next = pending.top().frame;
        if (virtualEnabled) {
            // Virtual-voice decisions are taken on a grid of absolute frames (block-size independent).
            // A raised gain or mute re-decides every voice at its own frame; the grid re-decides the voices
            // that play (virtual or not); frozen voices wake at grid points after their deadlines.
            if (cursor % kVirtualGridFrames == 0) {
                wakeFrozenVoices(cursor);
                updateVirtualVoices(cursor, virtualDirty || virtualFullPending);
                virtualFullPending = false;
            } else if (virtualDirty) {
                updateVirtualVoices(cursor, true);
            }
            virtualDirty = false;
            next = std::min(next, (cursor / kVirtualGridFrames + 1) * kVirtualGridFrames);
        }
        renderVoices(cursor, int(cursor - blockStart), int(next - cursor));
        cursor = next;
    }

    processBuses(out, frames, blockStart);
    frameCursor = blockEnd;
    if (virtualEnabled) {
        virtualVoicesNow.store(virtualCount, std::memory_order_relaxed);
        virtualVoiceFrames.fetch_add(virtualFramesThisBlock, std::memory_order_relaxed);
    }
    activeVoices.store(liveVoiceCount, std::memory_order_relaxed);
    renderedFrames.store(blockEnd, std::memory_order_release);
}

void Engine::Impl::applyCommand(const Command& c, int64_t blockStart) noexcept {
    const int64_t now = std::max(c.frame, blockStart); // commands for past frames apply at once
    const int32_t offset = int32_t(now - blockStart);
    auto voiceSlot = [&]() -> VoiceSlot* {
        const int slot = voiceIds.find(c.voiceId);
        if (slot < 0) return nullptr;
        if (voices[size_t(slot)].frozen && !thawVoice(slot, now)) return nullptr; // it ended meanwhile
        return &voices[size_t(slot)];
    };
    auto ramp = [&](int64_t requested) { return requested < 0 ? smoothingFrames : requested; };
    switch (c.type) {
    case CommandType::StartVoice:
        startVoice(c, now);
        break;
    case CommandType::StopVoice: {
        const int slot = voiceIds.find(c.voiceId);
        if (slot < 0) break;
        if (voices[size_t(slot)].frozen && !thawVoice(slot, now)) break;
        stopVoice(slot, c.stop.fadeFrames, c.stop.curve, now);
        break;
    }
    case CommandType::StopAll:
        while (!frozenList.empty())
            thawVoice(frozenList.back(), now);
        for (size_t i = activeList.size(); i-- > 0;)
            stopVoice(activeList[i], c.stop.fadeFrames, c.stop.curve, now);
        break;
    case CommandType::VoiceGain:
        if (VoiceSlot* v = voiceSlot()) {
            virtualDirty = virtualDirty || (v->isVirtual && c.param.value > v->gainLinear.to);
            v->gainLinear.retarget(c.param.value, ramp(c.param.rampFrames));
        }
        break;
    case CommandType::VoicePan:
        if (VoiceSlot* v = voiceSlot()) v->pan.retarget(c.param.value, ramp(c.param.rampFrames));
        break;
    case CommandType::VoicePitch:
        if (VoiceSlot* v = voiceSlot()) {
            v->pitchSemitones.retarget(c.param.value, ramp(c.param.rampFrames));
            v->stepStale = true;
        }
        break;
    case CommandType::BusGain:
    case CommandType::BusMute:
    case CommandType::BusSolo: {
        if (c.busIndex >= busState.size() || !plan || c.busIndex >= plan->inPlan.size()) break;
        if (blockBusEvents.size() == blockBusEvents.capacity()) {
            commandsDropped.fetch_add(1, std::memory_order_relaxed);
            break;
        }
        if (c.type == CommandType::BusGain) {
            const int64_t rampFrames = ramp(c.param.rampFrames);
            blockBusEvents.push_back({offset, c.busIndex, c.type, c.param.value, rampFrames});
            BusRuntime& b = busState[c.busIndex];
            b.gainPreviousTarget =
                now < b.gainRampEndFrame ? std::max(b.gainPreviousTarget, b.gainTarget) : b.gainTarget;
            virtualDirty = virtualDirty || c.param.value > b.gainTarget;
            b.gainTarget = c.param.value;
            b.gainRampEndFrame = now + rampFrames;
            break;
        }
        BusRuntime& bus = busState[c.busIndex];
        if (c.type == CommandType::BusMute)
            bus.muted = c.param.value != 0.0;
        else
            bus.soloed = c.param.value != 0.0;
        // Mute and solo change the audible set; every bus whose state flips gets a ramp at this offset.
        recomputeSolo();
        for (const PlanBus& pb : plan->order) {
            BusRuntime& b = busState[pb.index];
            const bool silent = b.muted || (anySolo && !soloPath[pb.index]);
            const double target = silent ? 0.0 : 1.0;
            if (b.muteTarget != target && blockBusEvents.size() < blockBusEvents.capacity()) {
                // A bus created muted starts silent (ramp 0); later mutes and solos ramp.
                const int64_t muteRamp = c.param.rampFrames >= 0 ? c.param.rampFrames : smoothingFrames;
                blockBusEvents.push_back({offset, pb.index, CommandType::BusMute, target, muteRamp});
                b.mutePreviousTarget =
                    now < b.muteRampEndFrame ? std::max(b.mutePreviousTarget, b.muteTarget) : b.muteTarget;
                virtualDirty = virtualDirty || target > b.muteTarget;
                b.muteTarget = target;
                b.muteRampEndFrame = now + muteRamp;
            }
        }
        break;
    }
    case CommandType::NodeEvent: {
        if (blockNodeEvents.size() == blockNodeEvents.capacity()) {
            commandsDropped.fetch_add(1, std::memory_order_relaxed);
            break;
        }
        BlockNodeEvent e{c.node.busIndex, c.node.insertIndex, c.node.event};
        e.event.frameOffset = offset;
        blockNodeEvents.push_back(e);
        break;
    }
    }
}

void Engine::Impl::recomputeSolo() noexcept {
    anySolo = false;
    if (!plan) return;
    for (const PlanBus& pb : plan->order) {
        anySolo = anySolo || busState[pb.index].soloed;
        soloBelow[pb.index] = 0;
    }
    // Children come before parents in plan order: a forward pass marks buses with a soloed descendant,
    // a backward pass marks buses under a soloed ancestor.
    for (const PlanBus& pb : plan->order) {
        if (pb.parent != kNoBus && (soloBelow[pb.index] || busState[pb.index].soloed))
            soloBelow[pb.parent] = 1;
    }
    for (size_t i = plan->order.size(); i-- > 0;) {
        const PlanBus& pb = plan->order[i];
        underSolo[pb.index] = busState[pb.index].soloed || (pb.parent != kNoBus && underSolo[pb.parent]);
        soloPath[pb.index] = underSolo[pb.index] || soloBelow[pb.index];
    }
}

int Engine::Impl::stealVoice() noexcept {
    int victim = -1;
    const auto consider = [&](int slot) {
        const VoiceSlot& v = voices[size_t(slot)];
        if (v.state != VoiceState::Playing) return;
        if (victim < 0) {
            victim = slot;
            return;
        }
        const VoiceSlot& best = voices[size_t(victim)];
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
    for (const int slot : activeList)
        consider(slot);
    for (const int slot : frozenList)
        consider(slot);
    if (victim >= 0 && voices[size_t(victim)].frozen && !thawVoice(victim, frameCursor)) return stealVoice();
    return victim;
}

void Engine::Impl::startVoice(const Command& c, int64_t frame) noexcept {
    const StartVoiceArgs& a = c.start;
    if (liveVoiceCount >= config.voiceCapacity) {
        const int victim = config.stealPolicy == StealPolicy::Reject ? -1 : stealVoice();
        if (victim < 0) {
            voicesRejected.fetch_add(1, std::memory_order_relaxed);
            emit({EngineEventType::VoiceRejected, VoiceHandle{c.voiceId}, frame, 0});
            return;
        }
        const uint32_t stolenId = voices[size_t(victim)].id;
        stopVoice(victim, std::max<int64_t>(1, config.stealFadeFrames), FadeCurve::Linear, frame);
        voicesStolen.fetch_add(1, std::memory_order_relaxed);
        emit({EngineEventType::VoiceStolen, VoiceHandle{stolenId}, frame, 0});
    }
    if (freeVoiceSlots.empty()) {
        // Every reserve slot is fading out a stolen voice: cut the oldest of them.
        int oldest = -1;
        for (const int slot : activeList)
            if (voices[size_t(slot)].state == VoiceState::Stopping &&
                (oldest < 0 || voices[size_t(slot)].startedFrame < voices[size_t(oldest)].startedFrame))
                oldest = slot;
        if (oldest < 0) {
            voicesRejected.fetch_add(1, std::memory_order_relaxed);
            emit({EngineEventType::VoiceRejected, VoiceHandle{c.voiceId}, frame, 0});
            return;
        }
        endVoice(oldest, EngineEventType::VoiceEnded, frame);
    }
    const int slot = freeVoiceSlots.back();
    freeVoiceSlots.pop_back();
    VoiceSlot& v = voices[size_t(slot)];
    v = VoiceSlot{};
    v.id = c.voiceId;
    v.state = VoiceState::Playing;
    v.sound = a.sound;
    v.streamSlot = a.streamSlot;
    v.streamGeneration = a.streamGeneration;
    v.busIndex = (plan && a.busIndex < plan->inPlan.size()) ? a.busIndex : 0;
    v.tier = a.tier;
    v.loop = a.loop;
    v.loopStart = a.loopStart;
    v.loopEnd = a.loopEnd;
    v.baseRatio = a.pitchRatio * double(a.sound->sampleRate) / double(config.sampleRate);
    v.pitchSemitones = Ramp::settled(a.pitchSemitones);
    v.gainLinear = Ramp::settled(dbToLinear(a.gainDb));
    v.pan = Ramp::settled(a.pan);
    v.fadeInFrames = a.fadeInFrames;
    v.fadeInCurve = a.fadeInCurve;
    v.priority = a.priority;
    v.whenVirtual = a.whenVirtual;
    v.startOffsetFrames = a.offsetFrames;
    v.startedFrame = frame;
    v.startOrder = nextStartOrder++;
    v.step = voiceStep(v);
    if (a.streamSlot >= 0) {
        // Streams are unrolled by the loader: the voice reads its own timeline from 0.
        v.position = SourcePosition{0, 0};
        v.loop = LoopMode::Once;
    } else {
        v.position = SourcePosition{a.offsetFrames, 0};
        if (v.loop == LoopMode::Loop && v.position.frame >= v.loopEnd) v.position.frame = v.loopStart;
    }
    voiceIds.insert(v.id, slot);
    activeIndex[size_t(slot)] = int(activeList.size());
    activeList.push_back(slot);
    ++liveVoiceCount;
    if (config.realVoiceBudget > 0) virtualFullPending = true; // rank it against every voice at the grid
    voicesStarted.fetch_add(1, std::memory_order_relaxed);
    if (liveVoiceCount > peakVoices.load(std::memory_order_relaxed))
        peakVoices.store(liveVoiceCount, std::memory_order_relaxed);
    emit({EngineEventType::VoiceStarted, VoiceHandle{v.id}, frame, 0});
}

void Engine::Impl::stopVoice(int slot, int64_t fadeFrames, FadeCurve curve, int64_t frame) noexcept {
    VoiceSlot& v = voices[size_t(slot)];
    if (fadeFrames == 0) {
        endVoice(slot, EngineEventType::VoiceEnded, frame);
    } else if (v.state == VoiceState::Playing) { // a voice already fading out keeps its fade
        v.state = VoiceState::Stopping;
        --liveVoiceCount;
        v.fadeOutFrames = fadeFrames;
        v.fadeOutPosition = 0;
        v.fadeOutCurve = curve;
    }
}

void Engine::Impl::endVoice(int slot, EngineEventType why, int64_t frame) noexcept {
    VoiceSlot& v = voices[size_t(slot)];
    if (v.state == VoiceState::Free) return;
    if (v.state == VoiceState::Playing) --liveVoiceCount;
    emit({why, VoiceHandle{v.id}, frame, 0});
    voiceIds.erase(v.id);
    if (v.frozen)
        removeFrozen(slot);
    else
        removeActive(slot);
    if (config.realVoiceBudget > 0) virtualFullPending = true; // a budget place may have come free
    v.state = VoiceState::Free;
    v.id = 0;
    freeVoiceSlots.push_back(slot);
}

void Engine::Impl::renderVoices(int64_t segmentStart, int offset, int frames) noexcept {
    if (frames <= 0) return;
    for (size_t i = 0; i < activeList.size();) {
        const int slot = activeList[i];
        if (renderVoice(voices[size_t(slot)], slot, segmentStart, offset, frames)) ++i;
        // else: the voice ended and was removed from activeList; the same index now holds the next one
    }
}

namespace {

// Fills env[0, n) with the product of a gain ramp and a mute ramp, advancing both.
void fillBusEnvelope(Ramp& gain, Ramp& mute, float* env, int n) noexcept {
    for (int i = 0; i < n; ++i)
        env[i] = float(gain.valueAt(i) * mute.valueAt(i));
    gain.advance(n);
    mute.advance(n);
}

} // namespace

void Engine::Impl::addToBus(uint32_t target, const float* const* src, int frames, float gain,
                            const float* env, LatencyLine* delay) noexcept {
    const size_t stride = size_t(config.blockFrames);
    float* dstBase = touchBus(target, frames);
    if (delay == nullptr) {
        for (int c = 0; c < channels; ++c) {
            float* dst = dstBase + size_t(c) * stride;
            if (env == nullptr)
                for (int k = 0; k < frames; ++k)
                    dst[k] += src[c][k] * gain;
            else
                for (int k = 0; k < frames; ++k)
                    dst[k] += src[c][k] * (env[k] * gain);
        }
        return;
    }
    float* scratch[2] = {edgeScratch.data(), edgeScratch.data() + stride};
    for (int c = 0; c < channels; ++c) {
        if (src == nullptr)
            std::memset(scratch[c], 0, sizeof(float) * size_t(frames));
        else if (env == nullptr)
            for (int k = 0; k < frames; ++k)
                scratch[c][k] = src[c][k] * gain;
        else
            for (int k = 0; k < frames; ++k)
                scratch[c][k] = src[c][k] * (env[k] * gain);
    }
    delay->process(scratch, frames);
    for (int c = 0; c < channels; ++c) {
        float* dst = dstBase + size_t(c) * stride;
        for (int k = 0; k < frames; ++k)
            dst[k] += scratch[c][k];
    }
}

void Engine::Impl::flushEdgeDelays(const PlanBus& pb, int frames) noexcept {
    if (pb.parentDelay && pb.parentDelay->holdsSignal())
        addToBus(pb.parent, nullptr, frames, 1.0f, nullptr, pb.parentDelay.get());
    for (const PlanSend& send : pb.sends)
        if (send.delay && send.delay->holdsSignal())
            addToBus(send.target, nullptr, frames, 1.0f, nullptr, send.delay.get());
}

void Engine::Impl::processBuses(float* out, int frames, int64_t blockStart) noexcept {
    const size_t stride = size_t(config.blockFrames);
    float* env = envelope.data();
    float* muteEnv = envelope.data() + stride;
    // Latency compensation of the voices' direct input (children and sends add later, already delayed).
    for (const PlanBus& pb : plan->order) {
        if (!pb.voiceDelay || (!busState[pb.index].touched && !pb.voiceDelay->holdsSignal())) continue;
        float* buffer = touchBus(pb.index, frames);
        float* chans[2] = {buffer, buffer + stride};
        pb.voiceDelay->process(chans, frames);
    }
    for (const PlanBus& pb : plan->order) {
        BusRuntime& bus = busState[pb.index];
        const bool hadInput = bus.touched;
        bool anyAwake = false;
        for (size_t i = 0; i < pb.inserts.size(); ++i)
            anyAwake = anyAwake || bus.insertAwake[i];
        // An event for an insert wakes it (a note for a sleeping instrument), input or not.
        for (const BlockNodeEvent& e : blockNodeEvents)
            anyAwake = anyAwake || e.busIndex == pb.index;

        // Gain and mute automation of this block, split at its events.
        bool hasEvents = false;
        for (const BlockBusEvent& e : blockBusEvents)
            hasEvents = hasEvents || e.busIndex == pb.index;
        const bool steady = !hasEvents && !bus.gainLinear.moving() && !bus.muteGain.moving();

        if (!hadInput && !(anyAwake && !pb.inserts.empty())) {
            // Nothing reaches this bus: it costs nothing, but its ramps keep time.
            if (!steady) {
                int from = 0;
                for (const BlockBusEvent& e : blockBusEvents) {
                    if (e.busIndex != pb.index) continue;
                    bus.gainLinear.advance(e.offset - from);
                    bus.muteGain.advance(e.offset - from);
                    from = e.offset;
                    if (e.type == CommandType::BusGain)
                        bus.gainLinear.retarget(e.value, e.rampFrames);
                    else
                        bus.muteGain.retarget(e.value, e.rampFrames);
                }
                bus.gainLinear.advance(frames - from);
                bus.muteGain.advance(frames - from);
            }
            bus.meterFrames += frames;
            if (bus.meterFrames >= meterWindowFrames) {
                meters[pb.index].peak.store(0.0f, std::memory_order_relaxed);
                meters[pb.index].rms.store(0.0f, std::memory_order_relaxed);
                bus.meterFrames = 0;
            }
            if (pb.parent == kNoBus) std::memset(out, 0, sizeof(float) * size_t(frames) * size_t(channels));
            flushEdgeDelays(pb, frames);
            continue;
        }
        float* buffer = touchBus(pb.index, frames);
        float* chans[2] = {buffer, buffer + stride};

        // Insert chain. `silent`: the chain's signal at this point is exactly zero (no input reached the
        // bus and every insert so far slept), so an instrument or a tail upstream wakes what follows it.
        bool silent = !hadInput;
        for (size_t i = 0; i < pb.inserts.size(); ++i) {
            int count = 0;
            for (const BlockNodeEvent& e : blockNodeEvents)
                if (e.busIndex == pb.index && e.insertIndex == int32_t(i) &&
                    count < int(nodeEventScratch.size()))
                    nodeEventScratch[size_t(count++)] = e.event;
            if (silent && !bus.insertAwake[i] && count == 0) continue;
            ProcessContext context;
            context.inputs = chans;
            context.outputs = chans;
            context.channels = channels;
            context.frames = frames;
            context.events = nodeEventScratch.data();
            context.eventCount = count;
            context.engineFrame = blockStart;
            context.inputSilent = silent;
            const ProcessStatus status = pb.inserts[i]->process(context);
            bus.insertAwake[i] = !(status == ProcessStatus::Sleep);
            if (status != ProcessStatus::Sleep) silent = false;
            if (status == ProcessStatus::Faulted) {
                faultyNodes.fetch_add(1, std::memory_order_relaxed);
                EngineEvent fault{};
                fault.type = EngineEventType::PluginFault;
                fault.frame = blockStart;
                fault.bus = BusHandle{pb.index + 1};
                fault.insert = int32_t(i);
                emit(fault);
            }
        }

        // Envelopes: gain * mute, and mute alone for pre-fader sends.
        if (!steady) {
            int from = 0;
            for (const BlockBusEvent& e : blockBusEvents) {
                if (e.busIndex != pb.index) continue;
                for (int k = from; k < e.offset; ++k)
                    muteEnv[k] = float(bus.muteGain.valueAt(k - from));
                fillBusEnvelope(bus.gainLinear, bus.muteGain, env + from, e.offset - from);
                from = e.offset;
                if (e.type == CommandType::BusGain)
                    bus.gainLinear.retarget(e.value, e.rampFrames);
                else
                    bus.muteGain.retarget(e.value, e.rampFrames);
            }
            for (int k = from; k < frames; ++k)
                muteEnv[k] = float(bus.muteGain.valueAt(k - from));
            fillBusEnvelope(bus.gainLinear, bus.muteGain, env + from, frames - from);
        }
        const float steadyMute = float(bus.muteGain.value());
        const float steadyGain = float(bus.gainLinear.value() * bus.muteGain.value());

        for (const PlanSend& send : pb.sends) {
            if (send.tap != SendTap::PreFader) continue;
            if (steady)
                addToBus(send.target, chans, frames, steadyMute * send.gainLinear, nullptr, send.delay.get());
            else
                addToBus(send.target, chans, frames, send.gainLinear, muteEnv, send.delay.get());
        }
        for (int c = 0; c < channels; ++c) {
            float* s = chans[c];
            if (steady) {
                if (steadyGain != 1.0f)
                    for (int k = 0; k < frames; ++k)
                        s[k] *= steadyGain;
            } else {
                for (int k = 0; k < frames; ++k)
                    s[k] *= env[k];
            }
        }
        for (const PlanSend& send : pb.sends)
            if (send.tap == SendTap::PostFader)
                addToBus(send.target, chans, frames, send.gainLinear, nullptr, send.delay.get());

        // Meter.
        float peak = bus.meterPeak;
        double sum = 0.0;
        for (int c = 0; c < channels; ++c)
            for (int k = 0; k < frames; ++k) {
                const float x = chans[c][k];
                peak = std::max(peak, std::fabs(x));
                sum += double(x) * double(x);
            }
        bus.meterPeak = peak;
        bus.meterSumSquares += sum;
        bus.meterFrames += frames;
        if (bus.meterFrames >= meterWindowFrames) {
            meters[pb.index].peak.store(bus.meterPeak, std::memory_order_relaxed);
            meters[pb.index].rms.store(
                float(std::sqrt(bus.meterSumSquares / double(bus.meterFrames * channels))),
                std::memory_order_relaxed);
            bus.meterPeak = 0.0f;
            bus.meterSumSquares = 0.0;
            bus.meterFrames = 0;
        }

        if (pb.parent != kNoBus) {
            if (pb.parentDelay) pb.parentDelay->process(chans, frames); // the meter has seen it undelayed
            float* parent = touchBus(pb.parent, frames);
            for (int c = 0; c < channels; ++c) {
                float* dst = parent + size_t(c) * stride;
                const float* src = chans[c];
                for (int k = 0; k < frames; ++k)
                    dst[k] += src[k];
            }
        } else {
            for (int k = 0; k < frames; ++k)
                for (int c = 0; c < channels; ++c)
                    out[size_t(k) * size_t(channels) + size_t(c)] = chans[c][k];
        }
    }
}

} // namespace segue
