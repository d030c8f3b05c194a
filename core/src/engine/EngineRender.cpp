// Engine: the audio thread's block loop and the commands it applies. Everything here is [audio] and
// noexcept: no allocation (every container was sized at creation and only used within its capacity),
// no lock, no I/O.
#include "EngineImpl.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cmath>
#include <cstring>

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

int Engine::Impl::planBusSlot(uint32_t busId) const noexcept {
    const uint32_t slot = busSlotOf(busId);
    if (busId == 0 || slot >= block.plan->busIds.size() || block.plan->busIds[slot] != busId) return -1;
    return int(slot);
}

void Engine::Impl::swapPlan() noexcept {
    if (pendingPlan.load(std::memory_order_relaxed) == nullptr) return;
    if (block.plan != nullptr && retired.capacity() == 0) return;
    RenderPlan* next = pendingPlan.exchange(nullptr, std::memory_order_acq_rel);
    if (next == nullptr) return;
    if (block.plan != nullptr && !retired.push(block.plan)) {
        // The control thread has not collected old plans: keep the current one, try next block.
        RenderPlan* expected = nullptr;
        if (!pendingPlan.compare_exchange_strong(expected, next, std::memory_order_acq_rel))
            retired.push(next);
        return;
    }
    block.plan = next;
    planSwaps.fetch_add(1, std::memory_order_relaxed);
    // New routing (a send, a parent, a bus) can make any frozen voice audible: weigh them all again.
    virtuals.virtualFullPending = true;
    std::fill(mixer.planParent.begin(), mixer.planParent.end(), kNoBus);
    bool fresh = false;
    for (const PlanBus& bus : block.plan->order) {
        mixer.planParent[bus.index] = bus.parent;
        BusRuntime& state = mixer.busState[bus.index];
        if (state.busId != bus.id)
            for (SendRuntime& s : state.sends)
                s = SendRuntime{};
        mixer.syncSends(bus, *block.plan);
        std::fill(state.insertAwake.begin(), state.insertAwake.end(), uint8_t{1});
        if (state.busId == bus.id) continue;
        // A new bus in this slot (a first bus, or one that replaced a destroyed bus): it starts in the
        // state its description gives, with nothing of the slot's previous bus left.
        fresh = true;
        state.justReset = true;
        state.busId = bus.id;
        state.gainLinear = Ramp::settled(bus.initialGainLinear);
        state.gainTarget = state.gainPreviousTarget = bus.initialGainLinear;
        state.gainRampEndFrame = 0;
        state.muted = bus.initialMuted;
        state.soloed = false;
        state.muteTarget = state.mutePreviousTarget = bus.initialMuted ? 0.0 : 1.0;
        state.muteGain = Ramp::settled(state.muteTarget);
        state.muteRampEndFrame = 0;
        state.meterSumSquares = 0.0;
        state.meterPeak = 0.0f;
        state.meterFrames = 0;
        meters[bus.index].peak.store(0.0f, std::memory_order_relaxed);
        meters[bus.index].rms.store(0.0f, std::memory_order_relaxed);
    }
    mixer.recomputeSolo(block.plan);
    if (fresh)
        for (const PlanBus& bus : block.plan->order) {
            BusRuntime& state = mixer.busState[bus.index];
            if (!state.justReset) continue;
            state.justReset = false;
            if (!mixer.anySolo) continue;
            const double target = state.muted || !mixer.soloPath[bus.index] ? 0.0 : 1.0;
            state.muteTarget = state.mutePreviousTarget = target;
            state.muteGain = Ramp::settled(target);
        }
    // Voices whose bus is gone end here: they never leak onto the master or onto the slot's next bus.
    for (size_t i = pool.frozenList.size(); i-- > 0;) {
        const int slot = pool.frozenList[i];
        if (planBusSlot(pool.voices[size_t(slot)].busId) < 0)
            endVoice(slot, VoiceEndReason::BusDestroyed, block.frameCursor);
    }
    for (size_t i = 0; i < pool.activeList.size(); ++i) {
        const int slot = pool.activeList[i];
        if (slot >= 0 && planBusSlot(pool.voices[size_t(slot)].busId) < 0)
            endVoice(slot, VoiceEndReason::BusDestroyed, block.frameCursor);
    }
    pool.compactActive();
}

void Engine::Impl::noteVoiceChange(uint32_t busSlot, int64_t frame, int32_t delta) noexcept {
    // A voice ending at a frame already behind the loop (a frozen voice noticed at a grid point) counts
    // from where the loop is: the same frame at every block size.
    const int64_t offset = std::clamp<int64_t>(std::max(frame, block.segmentCursor) - block.frameCursor, 0,
                                               block.currentBlockFrames);
    if (mixer.voiceChanges.size() < mixer.voiceChanges.capacity())
        mixer.voiceChanges.push_back({int32_t(offset), busSlot, delta});
    else
        mixer.voicesOnBus[busSlot] += delta; // cannot happen (reserved for a block's worth): stays counted
}

float* Engine::Impl::touchBus(uint32_t index, int frames) noexcept {
    BusRuntime& bus = mixer.busState[index];
    if (!bus.touched) {
        for (int c = 0; c < channels; ++c)
            std::memset(bus.buffer.data() + size_t(c) * size_t(config.blockFrames), 0,
                        sizeof(float) * size_t(frames));
        bus.touched = true;
    }
    return bus.buffer.data();
}

void Engine::Impl::renderBlock(float* out, int frames) noexcept {
    block.segmentCursor = block.frameCursor;
    block.currentBlockFrames = frames;
    swapPlan();
    const int64_t blockStart = block.frameCursor;
    const int64_t blockEnd = blockStart + frames;

    // The control side keeps at most the heap's capacity in flight, so this drains the whole queue. A
    // command for "the next block" (-1) is stamped with this block's first frame: it then sorts after
    // commands for earlier frames (a start applied late) and before those for later ones, as sent.
    Command command;
    while (!block.pending.full() && commands.pop(command)) {
        if (command.frame < 0) command.frame = blockStart;
        block.pending.push(command);
    }

    for (const PlanBus& bus : block.plan->order)
        mixer.busState[bus.index].touched = false;
    mixer.blockBusEvents.clear();
    mixer.blockSendEvents.clear();
    mixer.blockNodeEvents.clear();
    block.blockEventsFull = false;
    block.lateThisBlock = 0;
    uint64_t applied = 0;

    int64_t cursor = blockStart;
    virtuals.virtualFramesThisBlock = 0;
    while (cursor < blockEnd) {
        block.segmentCursor = cursor;
        while (!block.blockEventsFull && block.pending.size > 0 && block.pending.top().frame <= cursor) {
            // Taken off the heap before it applies: a StopGroup edits the heap.
            command = block.pending.top();
            block.pending.pop();
            if (command.frame >= 0 && command.frame < blockStart) ++block.lateThisBlock;
            applyCommand(command, blockStart);
            if (block.blockEventsFull) {
                // No room left for its bus events this block: it applies at the next block, late.
                block.pending.push(command);
                if (command.frame >= 0 && command.frame < blockStart) --block.lateThisBlock;
                break;
            }
            ++applied;
        }
        int64_t next = blockEnd;
        if (!block.blockEventsFull && block.pending.size > 0 && block.pending.top().frame < blockEnd)
            next = block.pending.top().frame;
        if (virtuals.virtualEnabled) {
            // Virtual-voice decisions are taken on a grid of absolute frames (block-size independent).
            // A raised gain or mute re-decides every voice at its own frame; the grid re-decides the voices
            // that play (virtual or not); frozen voices wake at grid points after their deadlines.
            if (cursor % kVirtualGridFrames == 0) {
                wakeFrozenVoices(cursor);
                updateVirtualVoices(cursor, virtuals.virtualDirty || virtuals.virtualFullPending);
                virtuals.virtualFullPending = false;
            } else if (virtuals.virtualDirty) {
                updateVirtualVoices(cursor, true);
            }
            virtuals.virtualDirty = false;
            next = std::min(next, (cursor / kVirtualGridFrames + 1) * kVirtualGridFrames);
        }
        renderVoices(cursor, int(cursor - blockStart), int(next - cursor));
        cursor = next;
    }

    processBuses(out, frames, blockStart);
    block.frameCursor = blockEnd;
    if (applied > 0) appliedCommands.fetch_add(applied, std::memory_order_release);
    if (block.lateThisBlock > 0) {
        commandsLate.fetch_add(block.lateThisBlock, std::memory_order_relaxed);
        EngineEvent late{};
        late.type = EngineEventType::CommandsLate;
        late.frame = blockStart;
        late.count = block.lateThisBlock;
        emit(late);
    }
    if (virtuals.virtualEnabled) {
        virtualVoicesNow.store(virtuals.virtualCount, std::memory_order_relaxed);
        virtualVoiceFrames.fetch_add(virtuals.virtualFramesThisBlock, std::memory_order_relaxed);
    }
    activeVoices.store(pool.liveVoiceCount, std::memory_order_relaxed);
    renderedFrames.store(blockEnd, std::memory_order_release);
}

namespace {
template <class... F> struct Overloaded : F... { using F::operator()...; };
template <class... F> Overloaded(F...) -> Overloaded<F...>;
} // namespace

void Engine::Impl::applyCommand(const Command& c, int64_t blockStart) noexcept {
    const int64_t now = std::max(c.frame, blockStart); // commands for past frames apply at once
    const int32_t offset = int32_t(now - blockStart);
    // The voice a command names, thawed to `now` if it was frozen; null when it has ended.
    auto voiceSlot = [&](uint32_t id) -> VoiceSlot* {
        const int slot = pool.voiceIds.find(id);
        if (slot < 0) return nullptr;
        if (pool.voices[size_t(slot)].frozen && !thawVoice(slot, now)) return nullptr; // it ended meanwhile
        return &pool.voices[size_t(slot)];
    };
    auto ramp = [&](int64_t requested) { return requested < 0 ? smoothingFrames : requested; };
    const size_t busEventRoom = mixer.blockBusEvents.capacity() - mixer.blockBusEvents.size();
    std::visit(
        Overloaded{
            [&](const StartVoice& s) { startVoice(s, c.group, now); },
            [&](const StopVoice& s) {
                const int slot = pool.voiceIds.find(s.voiceId);
                if (slot < 0) {
                    // Not started yet: its start is still waiting for its frame, and never happens.
                    uint64_t cancelled = 0;
                    block.pending.removeIf([&](const Command& p) {
                        const auto* start = std::get_if<StartVoice>(&p.body);
                        if (start == nullptr || start->voiceId != s.voiceId) return false;
                        reportEnd(start->voiceId, EngineEventType::VoiceRejected, VoiceEndReason::Cancelled,
                                  now);
                        ++cancelled;
                        return true;
                    });
                    if (cancelled > 0) appliedCommands.fetch_add(cancelled, std::memory_order_release);
                    return;
                }
                if (pool.voices[size_t(slot)].frozen && !thawVoice(slot, now)) return;
                stopVoice(slot, s.fadeFrames, s.curve, now);
            },
            [&](const StopAll& s) { stopVoices(0, s.fadeFrames, s.curve, now); },
            [&](const StopGroup& s) {
                // Starts of the group still waiting for their frame never happen.
                uint64_t cancelled = 0;
                block.pending.removeIf([&](const Command& p) {
                    const auto* start = std::get_if<StartVoice>(&p.body);
                    if (start == nullptr || p.group != s.group) return false;
                    reportEnd(start->voiceId, EngineEventType::VoiceRejected, VoiceEndReason::Cancelled, now);
                    ++cancelled;
                    return true;
                });
                if (cancelled > 0) appliedCommands.fetch_add(cancelled, std::memory_order_release);
                stopVoices(s.group, s.fadeFrames, s.curve, now);
            },
            [&](const VoiceGain& s) {
                if (VoiceSlot* v = voiceSlot(s.voiceId)) {
                    virtuals.virtualDirty =
                        virtuals.virtualDirty || (v->isVirtual && s.gainLinear > v->gainLinear.to);
                    v->gainLinear.retarget(s.gainLinear, ramp(s.rampFrames));
                }
            },
            [&](const VoicePan& s) {
                if (VoiceSlot* v = voiceSlot(s.voiceId)) v->pan.retarget(s.pan, ramp(s.rampFrames));
            },
            [&](const VoicePitch& s) {
                if (VoiceSlot* v = voiceSlot(s.voiceId)) {
                    v->pitchSemitones.retarget(s.semitones, ramp(s.rampFrames));
                    v->stepStale = true;
                    if (v->spatial) {
                        SpatialVoice& sv = spatial.voices[size_t(v - pool.voices.data())];
                        sv.evaluate = sv.pitchStale = true;
                    }
                }
            },
            [&](const VoiceEmitter& s) { applySpatialCommand(s, now); },
            [&](const VoiceOcclusion& s) { applySpatialCommand(s, now); },
            [&](const ListenerMotion& s) { applySpatialCommand(s, now); },
            [&](const ListenerEnable& s) { applySpatialCommand(s, now); },
            [&](const BusGain& s) {
                const int slot = planBusSlot(s.bus);
                if (slot < 0) return; // destroyed: the handle is stale
                if (busEventRoom < 1) {
                    block.blockEventsFull = true;
                    return;
                }
                const int64_t rampFrames = ramp(s.rampFrames);
                mixer.blockBusEvents.push_back(
                    {offset, uint32_t(slot), BusEventKind::Gain, s.gainLinear, rampFrames});
                BusRuntime& b = mixer.busState[size_t(slot)];
                b.gainPreviousTarget =
                    now < b.gainRampEndFrame ? std::max(b.gainPreviousTarget, b.gainTarget) : b.gainTarget;
                virtuals.virtualDirty = virtuals.virtualDirty || s.gainLinear > b.gainTarget;
                b.gainTarget = s.gainLinear;
                b.gainRampEndFrame = now + rampFrames;
            },
            [&](const SendGain& s) {
                const int slot = planBusSlot(s.bus);
                if (slot < 0) return;
                SendRuntime* send = mixer.busState[size_t(slot)].send(s.target);
                if (!send) return; // no such send (any more)
                if (mixer.blockSendEvents.size() >= mixer.blockSendEvents.capacity()) {
                    block.blockEventsFull = true;
                    return;
                }
                const int64_t rampFrames = ramp(s.rampFrames);
                mixer.blockSendEvents.push_back({offset, uint32_t(slot), s.target, s.gainLinear, rampFrames});
                send->previousTarget =
                    now < send->rampEndFrame ? std::max(send->previousTarget, send->target) : send->target;
                virtuals.virtualDirty = virtuals.virtualDirty || s.gainLinear > send->target;
                send->target = s.gainLinear;
                send->rampEndFrame = now + rampFrames;
            },
            [&](const BusMute& s) {
                const int slot = planBusSlot(s.bus);
                if (slot < 0) return;
                if (busEventRoom < block.plan->order.size()) {
                    block.blockEventsFull = true;
                    return;
                }
                mixer.busState[size_t(slot)].muted = s.muted;
                mixer.recomputeSolo(block.plan);
                fanOutMute(offset, now);
            },
            [&](const BusSolo& s) {
                const int slot = planBusSlot(s.bus);
                if (slot < 0) return;
                if (busEventRoom < block.plan->order.size()) {
                    block.blockEventsFull = true;
                    return;
                }
                mixer.busState[size_t(slot)].soloed = s.soloed;
                mixer.recomputeSolo(block.plan);
                fanOutMute(offset, now);
            },
            [&](const InsertEvent& s) {
                const int slot = planBusSlot(s.bus);
                if (slot < 0) return;
                if (mixer.blockNodeEvents.size() == mixer.blockNodeEvents.capacity()) {
                    block.blockEventsFull = true;
                    return;
                }
                BlockNodeEvent e{uint32_t(slot), s.insertIndex, s.event};
                e.event.frameOffset = offset;
                mixer.blockNodeEvents.push_back(e);
            },
        },
        c.body);
}

void Engine::Impl::fanOutMute(int32_t offset, int64_t now) noexcept {
    // Mute and solo change the audible set; every bus whose state flips gets a ramp at this offset (the
    // caller checked there is room for one event per bus).
    for (const PlanBus& pb : block.plan->order) {
        BusRuntime& b = mixer.busState[pb.index];
        const bool silent = b.muted || (mixer.anySolo && !mixer.soloPath[pb.index]);
        const double target = silent ? 0.0 : 1.0;
        if (b.muteTarget == target) continue;
        mixer.blockBusEvents.push_back({offset, pb.index, BusEventKind::Mute, target, smoothingFrames});
        b.mutePreviousTarget =
            now < b.muteRampEndFrame ? std::max(b.mutePreviousTarget, b.muteTarget) : b.muteTarget;
        virtuals.virtualDirty = virtuals.virtualDirty || target > b.muteTarget;
        b.muteTarget = target;
        b.muteRampEndFrame = now + smoothingFrames;
    }
}

} // namespace segue
