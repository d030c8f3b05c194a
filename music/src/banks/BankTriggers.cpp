// BankPlayer: the two stages of a trigger (quantise, then cooldowns, rate limits and the start), releases
// and scatter spawns.
//
// Threads: [control] only.
#include "banks/BankPlayerImpl.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace segue::music {

void BankPlayer::Impl::push(Pending p) {
    p.sequence = nextSequence++;
    pending.push(p);
}

void BankPlayer::Impl::handle(const Pending& p) {
    switch (p.kind) {
    case PendingKind::Trigger:
        handleTrigger(p);
        break;
    case PendingKind::Release:
        handleRelease(p);
        break;
    case PendingKind::ScatterSpawn:
        handleSpawn(p);
        break;
    }
}

namespace {

constexpr int64_t kNeverAccepted = std::numeric_limits<int64_t>::min();

// Stage 0: a quantised trigger waits for its beat, bar or grid line. True when it was queued again there.
bool quantise(BankPlayer::Impl& m, Pending& p, const BankDesc& desc) {
    if (p.stage != 0) return false;
    int64_t start = p.frame;
    switch (desc.quantize) {
    case BankQuantize::None:
        break;
    case BankQuantize::Beat:
        start = m.clock->nextBeatFrame(p.frame);
        break;
    case BankQuantize::Bar:
        start = m.clock->nextBarFrame(p.frame);
        break;
    case BankQuantize::Grid:
        start = m.clock->nextGridFrame(p.frame);
        break;
    }
    p.stage = 1;
    if (start <= p.frame) return false;
    p.frame = start;
    m.push(p);
    return true;
}

// The same trigger asked again at `frame`, from the queue (stage 0: it is quantised again).
Pending requeued(const Pending& p, int64_t frame) {
    return Pending{.frame = frame,
                   .kind = PendingKind::Trigger,
                   .stage = 0,
                   .fromQueue = true,
                   .bank = p.bank,
                   .emitter = p.emitter,
                   .requestFrame = p.requestFrame};
}

// Cooldowns, to the frame: a trigger exactly `cooldownFrames` after the last accepted one plays.
// A trigger the rate limit queued waits for the cooldown instead of being dropped. True when it passes.
bool passCooldown(BankPlayer::Impl& m, const Pending& p, bool wasQueued, BankRuntime& runtime,
                  const BankEmitterState& emitterState) {
    const BankDesc& desc = *runtime.desc;
    int64_t coolFrame = p.frame;
    if (desc.cooldownFrames > 0 && runtime.lastAcceptFrame != kNeverAccepted)
        coolFrame = std::max(coolFrame, runtime.lastAcceptFrame + desc.cooldownFrames);
    if (desc.emitterCooldownFrames > 0 && emitterState.lastAcceptFrame != kNeverAccepted)
        coolFrame = std::max(coolFrame, emitterState.lastAcceptFrame + desc.emitterCooldownFrames);
    if (coolFrame <= p.frame) return true;
    if (wasQueued) {
        ++runtime.queuedNow;
        m.push(requeued(p, coolFrame));
    } else {
        ++runtime.stats.droppedCooldown;
    }
    return false;
}

// Rate limit: at most maxTriggers accepted in any window of windowFrames. True when it passes.
bool passRateLimit(BankPlayer::Impl& m, const Pending& p, bool wasQueued, BankRuntime& runtime) {
    const RateLimit& rate = runtime.desc->rateLimit;
    if (rate.maxTriggers <= 0) return true;
    const int64_t frame = p.frame;
    while (!runtime.acceptFrames.empty() && frame - runtime.acceptFrames.front() >= rate.windowFrames)
        runtime.acceptFrames.pop_front();
    if (int(runtime.acceptFrames.size()) < rate.maxTriggers) return true;
    if (rate.overflow == RateOverflow::Queue && runtime.queuedNow < rate.queueCapacity) {
        // The frame at which the oldest trigger that counts leaves the window; if another queued
        // trigger takes that place first, this one is queued again then.
        const int64_t when =
            runtime.acceptFrames[runtime.acceptFrames.size() - size_t(rate.maxTriggers)] + rate.windowFrames;
        ++runtime.queuedNow;
        if (!wasQueued) ++runtime.stats.queued; // a trigger counts once, however often it waits
        m.push(requeued(p, std::max(when, frame + 1)));
    } else {
        ++runtime.stats.droppedRate;
    }
    return false;
}

} // namespace

void BankPlayer::Impl::handleTrigger(Pending p) {
    BankRuntime& runtime = banks[size_t(p.bank)];
    const BankDesc& desc = *runtime.desc;
    const bool wasQueued = p.fromQueue;
    if (p.fromQueue) {
        --runtime.queuedNow;
        p.fromQueue = false;
    }
    if (quantise(*this, p, desc)) return;
    const int64_t frame = p.frame;
    BankEmitterState& emitterState = runtime.emitters[p.emitter];
    if (!passCooldown(*this, p, wasQueued, runtime, emitterState)) return;
    // A running spin or scatterer is not started twice.
    if ((desc.kind == BankKind::MultiPart && emitterState.spin.active) ||
        (desc.kind == BankKind::Scatter && emitterState.scatter.active)) {
        ++runtime.stats.ignored;
        return;
    }
    if (!passRateLimit(*this, p, wasQueued, runtime)) return;
    if (!makeRoom(p.bank, frame)) {
        ++runtime.stats.rejected;
        return;
    }
    if (desc.kind == BankKind::OneShot) {
        if (!playOneShot(p.bank, p.emitter, frame, p.requestFrame)) return;
    } else if (desc.kind == BankKind::MultiPart) {
        startSpin(p.bank, p.emitter, frame, p.requestFrame);
    } else {
        emitterState.scatter.active = true;
        emitterState.scatter.spawned = 0;
        ++emitterState.scatter.generation;
        ++activeScatters;
        push(Pending{.frame = frame,
                     .kind = PendingKind::ScatterSpawn,
                     .bank = p.bank,
                     .emitter = p.emitter,
                     .requestFrame = p.requestFrame,
                     .generation = emitterState.scatter.generation});
    }
    runtime.lastAcceptFrame = frame;
    emitterState.lastAcceptFrame = frame;
    if (desc.rateLimit.maxTriggers > 0) runtime.acceptFrames.push_back(frame);
}

void BankPlayer::Impl::handleRelease(const Pending& p) {
    BankRuntime& runtime = banks[size_t(p.bank)];
    const BankDesc& desc = *runtime.desc;
    auto found = runtime.emitters.find(p.emitter);
    if (found == runtime.emitters.end()) {
        ++runtime.stats.ignored;
        return;
    }
    BankEmitterState& state = found->second;
    if (desc.kind == BankKind::Scatter) {
        if (!state.scatter.active) {
            ++runtime.stats.ignored;
            return;
        }
        state.scatter.active = false;
        --activeScatters;
        return;
    }
    if (desc.kind != BankKind::MultiPart || !state.spin.active) {
        ++runtime.stats.ignored;
        return;
    }
    Spin& spin = state.spin;
    // The loop's next wrap at or after the release: the loop stops on the frame its cycle ends and the
    // stop part starts on that frame.
    int64_t wrap = spin.loopStartFrame;
    if (p.frame > spin.loopStartFrame) {
        const int64_t cycles = (p.frame - spin.loopStartFrame + spin.periodFrames - 1) / spin.periodFrames;
        wrap = spin.loopStartFrame + cycles * spin.periodFrames;
    }
    output->stop(spin.loop, Fade{}, wrap);
    ActiveVoice* voice = nullptr;
    for (auto& v : voices)
        if (v.order == spin.voiceOrder) voice = &v;
    if (desc.parts.stop.handle.valid()) {
        PlayParams params = spin.params;
        params.loop = LoopMode::Once;
        params.startFrame = wrap;
        spin.stop = output->play(desc.parts.stop.handle, params);
        log(BankPlay{.bank = p.bank,
                     .emitter = p.emitter,
                     .part = BankPart::Stop,
                     .requestFrame = p.requestFrame,
                     .startFrame = wrap,
                     .endFrame = wrap + spin.stopFrames,
                     .pitchSemitones = params.pitchSemitones,
                     .gainDb = params.gainDb,
                     .pan = params.pan,
                     .voice = spin.stop});
        if (voice && voice->voiceCount < 3) {
            voice->voiceStartFrames[voice->voiceCount] = wrap;
            voice->voices[voice->voiceCount++] = spin.stop;
        }
    }
    for (auto& play : plays)
        if (play.voice == spin.loop && play.part == BankPart::Loop) play.endFrame = wrap;
    if (voice) voice->endFrame = wrap + (desc.parts.stop.handle.valid() ? spin.stopFrames : 0);
    spin.active = false;
    --activeSpins;
}

void BankPlayer::Impl::handleSpawn(const Pending& p) {
    BankRuntime& runtime = banks[size_t(p.bank)];
    const ScatterDesc& scatter = runtime.desc->scatter;
    BankEmitterState& state = runtime.emitters[p.emitter];
    if (!state.scatter.active || state.scatter.generation != p.generation) return;
    if (random.nextUnit() < scatter.density) {
        if (makeRoom(p.bank, p.frame))
            playOneShot(p.bank, p.emitter, p.frame, p.requestFrame);
        else
            ++runtime.stats.rejected;
        ++state.scatter.spawned;
    }
    if (scatter.count > 0 && state.scatter.spawned >= scatter.count) {
        state.scatter.active = false;
        --activeScatters;
        return;
    }
    const int64_t span = std::max<int64_t>(0, scatter.maxIntervalFrames - scatter.minIntervalFrames);
    const int64_t interval = std::max<int64_t>(
        1, scatter.minIntervalFrames + std::min(span, int64_t(random.nextUnit() * double(span + 1))));
    push(Pending{.frame = p.frame + interval,
                 .kind = PendingKind::ScatterSpawn,
                 .bank = p.bank,
                 .emitter = p.emitter,
                 .requestFrame = p.frame + interval,
                 .generation = p.generation});
}

} // namespace segue::music
