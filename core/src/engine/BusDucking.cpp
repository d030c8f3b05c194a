// Engine: ducking envelopes and sidechain taps on the audio thread ([audio], noexcept, no allocation: every
// buffer was sized when the engine or the plan was made). The plan puts a rule's source before its target
// and a sidechain's source before the bus reading it, so what a bus needs is ready when it is processed.
//   - voices: starts and ends are stamped with their frame in the block (noteVoiceChange), so a Voices
//     rule sees the count change on the exact frame, at every block size;
//   - a source runs its rules' envelopes over the block once its post-fader signal is final (or silent);
//   - a target multiplies its post-fader signal by 10^(min over its rules of gainDb / 20), per frame.
#include "EngineImpl.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace segue {

using namespace detail;

void Engine::Impl::runDuckSources(const PlanBus& pb, const float* const* post, int frames) noexcept {
    RenderPlan& plan = *block.plan;
    for (const uint32_t index : pb.ducksFrom) {
        const PlanDuck& duck = plan.ducks[index];
        BusMixerState::DuckState& state = mixer.ducks[duck.slot];
        if (state.ruleId != duck.ruleId) { // a new rule in this slot starts at rest
            state.ruleId = duck.ruleId;
            state.envelope.setup(duck.depthDb, duck.attackFrames, duck.holdFrames, duck.releaseFrames);
            state.envelope.reset();
        }
        DuckEnvelope& envelope = state.envelope;
        double* out = plan.duckGainDb[index].data();
        if (duck.trigger == DuckTrigger::Level) {
            if (post == nullptr && envelope.atRest()) {
                std::fill(out, out + frames, 0.0);
                continue;
            }
            for (int k = 0; k < frames; ++k) {
                double level = 0.0;
                if (post != nullptr)
                    for (int c = 0; c < channels; ++c)
                        level = std::max(level, std::fabs(double(post[c][k])));
                out[k] = envelope.step(level >= duck.thresholdLinear);
            }
            continue;
        }
        int64_t count = 0;
        for (const PlanBus& bus : plan.order)
            if (duck.watched[bus.index]) count += mixer.voicesOnBus[bus.index];
        int32_t* delta = mixer.voiceDelta.data();
        std::memset(delta, 0, sizeof(int32_t) * size_t(frames + 1));
        bool changes = false;
        for (const VoiceChange& change : mixer.voiceChanges)
            if (duck.watched[change.busSlot]) {
                delta[change.offset] += change.delta;
                changes = true;
            }
        if (!changes && count == 0 && envelope.atRest()) {
            std::fill(out, out + frames, 0.0);
            continue;
        }
        for (int k = 0; k < frames; ++k) {
            count += delta[k];
            out[k] = envelope.step(count > 0);
        }
    }
}

bool Engine::Impl::duckGainOf(const PlanBus& pb, int frames) noexcept {
    const RenderPlan& plan = *block.plan;
    bool ducked = false;
    for (const uint32_t index : pb.ducksOn) {
        const double* db = plan.duckGainDb[index].data();
        for (int k = 0; k < frames && !ducked; ++k)
            ducked = db[k] != 0.0;
    }
    if (!ducked) return false;
    float* gain = mixer.duckGain.data();
    double previousDb = 0.0;
    float previousGain = 1.0f; // a steady duck (fully engaged, or held) costs one pow per block
    for (int k = 0; k < frames; ++k) {
        double deepest = 0.0; // the deepest rule wins
        for (const uint32_t index : pb.ducksOn)
            deepest = std::min(deepest, plan.duckGainDb[index][size_t(k)]);
        if (deepest != previousDb) {
            previousDb = deepest;
            previousGain = deepest == 0.0 ? 1.0f : float(std::pow(10.0, deepest / 20.0));
        }
        gain[k] = previousGain;
    }
    return true;
}

void Engine::Impl::writeTap(const PlanBus& pb, const float* const* post, int frames) noexcept {
    if (pb.tap < 0) return;
    RenderPlan& plan = *block.plan;
    plan.tapWritten[size_t(pb.tap)] = post != nullptr;
    if (post == nullptr) return;
    float* tap = plan.taps[size_t(pb.tap)].data();
    for (int c = 0; c < channels; ++c)
        std::memcpy(tap + size_t(c) * size_t(config.blockFrames), post[c], sizeof(float) * size_t(frames));
}

bool Engine::Impl::sidechainLive(const PlanBus& pb) const noexcept {
    for (const PlanSidechain& sc : pb.sidechains)
        if (block.plan->tapWritten[sc.tap] || (sc.delay && sc.delay->holdsSignal())) return true;
    return false;
}

const float* const* Engine::Impl::sidechainFor(const PlanBus& pb, int insert, int frames,
                                               bool& silent) noexcept {
    silent = true;
    const PlanSidechain* sc = nullptr;
    for (const PlanSidechain& s : pb.sidechains)
        if (s.insert == insert) sc = &s;
    if (sc == nullptr) return nullptr;
    RenderPlan& plan = *block.plan;
    const size_t stride = size_t(config.blockFrames);
    const bool written = plan.tapWritten[sc->tap] != 0;
    const float* tap = plan.taps[sc->tap].data();
    for (int c = 0; c < channels; ++c)
        mixer.sidechainInputs[c] = mixer.silence.data();
    if (!sc->delay) {
        if (written)
            for (int c = 0; c < channels; ++c)
                mixer.sidechainInputs[c] = tap + size_t(c) * stride;
        silent = !written;
        return mixer.sidechainInputs;
    }
    if (!written && !sc->delay->holdsSignal()) return mixer.sidechainInputs; // zeros in, zeros out
    float* scratch[kMaxBusChannels];
    planarChannels(mixer.sidechainScratch.data(), stride, channels, scratch);
    for (int c = 0; c < channels; ++c) {
        if (written)
            std::memcpy(scratch[c], tap + size_t(c) * stride, sizeof(float) * size_t(frames));
        else
            std::memset(scratch[c], 0, sizeof(float) * size_t(frames));
    }
    sc->delay->process(scratch, frames);
    for (int c = 0; c < channels; ++c)
        mixer.sidechainInputs[c] = scratch[c];
    silent = false;
    return mixer.sidechainInputs;
}

void Engine::Impl::foldVoiceChanges() noexcept {
    for (const VoiceChange& change : mixer.voiceChanges)
        mixer.voicesOnBus[change.busSlot] += change.delta;
    mixer.voiceChanges.clear();
}

} // namespace segue
