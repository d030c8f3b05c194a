// Engine: the bus mixer, [audio] and noexcept. Each block walks the plan in order (every bus before
// the buses it feeds): a bus's gain and mute automation split at its events, its insert chain (asleep
// inserts skipped), its pre- and post-fader sends and its parent edge (each through its latency line),
// and its meter. A bus that nothing reaches costs nothing but keeps its ramps in time.
#include "EngineImpl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace segue {

using namespace detail;

BusMixerState::BusMixerState(const EngineConfig& cfg, int channels, int voiceChangeCapacity)
    : busState(size_t(cfg.busCapacity)) {
    for (auto& bus : busState) {
        bus.buffer.assign(size_t(cfg.blockFrames) * size_t(channels), 0.0f);
        bus.insertAwake.assign(kMaxInsertsPerBus, 1);
    }
    blockBusEvents.reserve(size_t(kBlockEventCapacity + cfg.busCapacity));
    blockSendEvents.reserve(kBlockEventCapacity);
    blockNodeEvents.reserve(kBlockEventCapacity);
    nodeEventScratch.resize(kBlockEventCapacity);
    scratchLeft.assign(size_t(cfg.blockFrames), 0.0f);
    scratchRight.assign(size_t(cfg.blockFrames), 0.0f);
    envelope.assign(size_t(cfg.blockFrames) * 2, 0.0f);
    sendEnvelope.assign(size_t(cfg.blockFrames), 0.0f);
    edgeScratch.assign(size_t(cfg.blockFrames) * size_t(channels), 0.0f);
    windowFrames = 4096 + 2 * (kMaxKernelExtent + 2);
    window.assign(size_t(windowFrames) * 2, 0.0f);
    soloPath.assign(size_t(cfg.busCapacity), 1);
    underSolo.assign(size_t(cfg.busCapacity), 0);
    soloBelow.assign(size_t(cfg.busCapacity), 0);
    planParent.assign(size_t(cfg.busCapacity), kNoBus);
    meterWindowFrames = std::max<int64_t>(1, cfg.sampleRate / 20);
    ducks.resize(size_t(kMaxDuckRules));
    voicesOnBus.assign(size_t(cfg.busCapacity), 0);
    voiceChanges.reserve(size_t(voiceChangeCapacity));
    voiceDelta.assign(size_t(cfg.blockFrames) + 1, 0); // + the frame after the block
    duckGain.assign(size_t(cfg.blockFrames), 1.0f);
    sidechainScratch.assign(size_t(cfg.blockFrames) * size_t(channels), 0.0f);
    silence.assign(size_t(cfg.blockFrames), 0.0f);
}

double BusMixerState::busAudibility(uint32_t bus, int64_t frame) const noexcept {
    const BusRuntime& b = busState[bus];
    const double gain =
        frame < b.gainRampEndFrame ? std::max(b.gainPreviousTarget, b.gainTarget) : b.gainTarget;
    const double mute =
        frame < b.muteRampEndFrame ? std::max(b.mutePreviousTarget, b.muteTarget) : b.muteTarget;
    return gain * mute;
}

double BusMixerState::sendAudibility(uint32_t bus, uint32_t targetId, float planGain,
                                     int64_t frame) noexcept {
    const SendRuntime* s = busState[bus].send(targetId);
    if (!s) return double(planGain);
    return frame < s->rampEndFrame ? std::max(s->previousTarget, s->target) : s->target;
}

void BusMixerState::syncSends(const PlanBus& pb, const RenderPlan& plan) noexcept {
    BusRuntime& bus = busState[pb.index];
    for (SendRuntime& s : bus.sends) {
        if (s.targetId == 0) continue;
        const bool kept = std::any_of(pb.sends.begin(), pb.sends.end(),
                                      [&](const PlanSend& p) { return plan.busIds[p.target] == s.targetId; });
        if (!kept) s = SendRuntime{};
    }
    for (const PlanSend& p : pb.sends) {
        const uint32_t id = plan.busIds[p.target];
        if (bus.send(id)) continue;
        for (SendRuntime& s : bus.sends)
            if (s.targetId == 0) {
                s.targetId = id;
                s.gainLinear = Ramp::settled(double(p.gainLinear));
                s.target = s.previousTarget = double(p.gainLinear);
                s.rampEndFrame = 0;
                break;
            }
    }
}

void BusMixerState::recomputeSolo(const RenderPlan* plan) noexcept {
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
    float* scratch[kMaxBusChannels];
    planarChannels(mixer.edgeScratch.data(), stride, channels, scratch);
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

float Engine::Impl::sendGain(const PlanBus& pb, const PlanSend& send, int frames, float*& env) noexcept {
    env = nullptr;
    SendRuntime* s = mixer.busState[pb.index].send(block.plan->busIds[send.target]);
    if (!s) return send.gainLinear;
    bool events = false;
    for (const BlockSendEvent& e : mixer.blockSendEvents)
        events = events || (e.busIndex == pb.index && e.targetId == s->targetId);
    if (!events && !s->gainLinear.moving()) return float(s->gainLinear.value());
    float* out = mixer.sendEnvelope.data();
    int from = 0;
    for (const BlockSendEvent& e : mixer.blockSendEvents) {
        if (e.busIndex != pb.index || e.targetId != s->targetId) continue;
        for (int k = from; k < e.offset; ++k)
            out[k] = float(s->gainLinear.valueAt(k - from));
        s->gainLinear.advance(e.offset - from);
        from = e.offset;
        s->gainLinear.retarget(e.value, e.rampFrames);
    }
    for (int k = from; k < frames; ++k)
        out[k] = float(s->gainLinear.valueAt(k - from));
    s->gainLinear.advance(frames - from);
    env = out;
    return 1.0f;
}

void Engine::Impl::processBuses(float* out, int frames, int64_t blockStart) noexcept {
    const size_t stride = size_t(config.blockFrames);
    float* env = mixer.envelope.data();
    float* muteEnv = mixer.envelope.data() + stride;
    // Latency compensation of the voices' direct input (children and sends add later, already delayed).
    for (const PlanBus& pb : block.plan->order) {
        if (!pb.voiceDelay || (!mixer.busState[pb.index].touched && !pb.voiceDelay->holdsSignal())) continue;
        float* buffer = touchBus(pb.index, frames);
        float* chans[kMaxBusChannels];
        planarChannels(buffer, stride, channels, chans);
        pb.voiceDelay->process(chans, frames);
    }
    for (const PlanBus& pb : block.plan->order) {
        BusRuntime& bus = mixer.busState[pb.index];
        const bool hadInput = bus.touched;
        bool anyAwake = false;
        for (size_t i = 0; i < pb.inserts.size(); ++i)
            anyAwake = anyAwake || bus.insertAwake[i];
        // An event for an insert wakes it (a note for a sleeping instrument), input or not.
        for (const BlockNodeEvent& e : mixer.blockNodeEvents)
            anyAwake = anyAwake || e.busIndex == pb.index;

        // Gain and mute automation of this block, split at its events.
        bool hasEvents = false;
        for (const BlockBusEvent& e : mixer.blockBusEvents)
            hasEvents = hasEvents || e.busIndex == pb.index;
        const bool steady = !hasEvents && !bus.gainLinear.moving() && !bus.muteGain.moving();

        if (!hadInput && !(anyAwake && !pb.inserts.empty()) && !sidechainLive(pb)) {
            // Nothing reaches this bus: it costs nothing, but its ramps keep time.
            if (!steady) {
                int from = 0;
                for (const BlockBusEvent& e : mixer.blockBusEvents) {
                    if (e.busIndex != pb.index) continue;
                    bus.gainLinear.advance(e.offset - from);
                    bus.muteGain.advance(e.offset - from);
                    from = e.offset;
                    if (e.kind == BusEventKind::Gain)
                        bus.gainLinear.retarget(e.value, e.rampFrames);
                    else
                        bus.muteGain.retarget(e.value, e.rampFrames);
                }
                bus.gainLinear.advance(frames - from);
                bus.muteGain.advance(frames - from);
            }
            bus.meterFrames += frames;
            if (bus.meterFrames >= mixer.meterWindowFrames) {
                meters[pb.index].peak.store(0.0f, std::memory_order_relaxed);
                meters[pb.index].rms.store(0.0f, std::memory_order_relaxed);
                bus.meterFrames = 0;
            }
            if (pb.parent == kNoBus) std::memset(out, 0, sizeof(float) * size_t(frames) * size_t(channels));
            for (const PlanSend& send : pb.sends) { // their levels keep time too
                float* unused = nullptr;
                (void)sendGain(pb, send, frames, unused);
            }
            runDuckSources(pb, nullptr, frames); // silent: its rules' envelopes still keep time
            writeTap(pb, nullptr, frames);
            flushEdgeDelays(pb, frames);
            continue;
        }
        float* buffer = touchBus(pb.index, frames);
        float* chans[kMaxBusChannels];
        planarChannels(buffer, stride, channels, chans);

        // Insert chain. `silent`: the chain's signal at this point is exactly zero (no input reached the
        // bus and every insert so far slept), so an instrument or a tail upstream wakes what follows it.
        bool silent = !hadInput;
        for (size_t i = 0; i < pb.inserts.size(); ++i) {
            int count = 0;
            for (const BlockNodeEvent& e : mixer.blockNodeEvents)
                if (e.busIndex == pb.index && e.insertIndex == int32_t(i) &&
                    count < int(mixer.nodeEventScratch.size()))
                    mixer.nodeEventScratch[size_t(count++)] = e.event;
            bool sidechainSilent = true; // its line runs every block, even while the insert sleeps
            const float* const* sidechain = sidechainFor(pb, int(i), frames, sidechainSilent);
            if (silent && !bus.insertAwake[i] && count == 0 && sidechainSilent) continue;
            ProcessContext context;
            context.inputs = chans;
            context.outputs = chans;
            context.channels = channels;
            context.frames = frames;
            context.events = mixer.nodeEventScratch.data();
            context.eventCount = count;
            context.engineFrame = blockStart;
            context.inputSilent = silent;
            context.sidechain = sidechain;
            context.sidechainSilent = sidechainSilent;
            const ProcessStatus status = pb.inserts[i]->process(context);
            bus.insertAwake[i] = !(status == ProcessStatus::Sleep);
            if (status != ProcessStatus::Sleep) silent = false;
            if (status == ProcessStatus::Faulted) {
                faultyNodes.fetch_add(1, std::memory_order_relaxed);
                EngineEvent fault{};
                fault.type = EngineEventType::PluginFault;
                fault.frame = blockStart;
                fault.bus = BusHandle{pb.id};
                fault.insert = int32_t(i);
                emit(fault);
            }
        }

        // Envelopes: gain * mute, and mute alone for pre-fader sends.
        if (!steady) {
            int from = 0;
            for (const BlockBusEvent& e : mixer.blockBusEvents) {
                if (e.busIndex != pb.index) continue;
                for (int k = from; k < e.offset; ++k)
                    muteEnv[k] = float(bus.muteGain.valueAt(k - from));
                fillBusEnvelope(bus.gainLinear, bus.muteGain, env + from, e.offset - from);
                from = e.offset;
                if (e.kind == BusEventKind::Gain)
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
            float* sendEnv = nullptr;
            const float gain = sendGain(pb, send, frames, sendEnv);
            if (sendEnv) { // a moving level: times the mute
                for (int k = 0; k < frames; ++k)
                    sendEnv[k] *= steady ? steadyMute : muteEnv[k];
                addToBus(send.target, chans, frames, 1.0f, sendEnv, send.delay.get());
            } else if (steady) {
                addToBus(send.target, chans, frames, steadyMute * gain, nullptr, send.delay.get());
            } else {
                addToBus(send.target, chans, frames, gain, muteEnv, send.delay.get());
            }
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
        // Ducking: a second fader after the first (post-fader sends and the meter see it).
        if (!pb.ducksOn.empty() && duckGainOf(pb, frames)) {
            const float* duck = mixer.duckGain.data();
            for (int c = 0; c < channels; ++c)
                for (int k = 0; k < frames; ++k)
                    chans[c][k] *= duck[k];
        }
        for (const PlanSend& send : pb.sends)
            if (send.tap == SendTap::PostFader) {
                float* sendEnv = nullptr;
                const float gain = sendGain(pb, send, frames, sendEnv);
                addToBus(send.target, chans, frames, gain, sendEnv, send.delay.get());
            }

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
        if (bus.meterFrames >= mixer.meterWindowFrames) {
            meters[pb.index].peak.store(bus.meterPeak, std::memory_order_relaxed);
            meters[pb.index].rms.store(
                float(std::sqrt(bus.meterSumSquares / double(bus.meterFrames * channels))),
                std::memory_order_relaxed);
            bus.meterPeak = 0.0f;
            bus.meterSumSquares = 0.0;
            bus.meterFrames = 0;
        }

        runDuckSources(pb, chans, frames); // the post-fader signal, before its parent edge's delay
        writeTap(pb, chans, frames);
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
    foldVoiceChanges();
}

} // namespace segue
