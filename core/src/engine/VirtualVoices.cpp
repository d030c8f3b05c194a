// Engine: virtual voices, [audio]. A voice whose audibility estimate is below the threshold, or that
// the real-voice budget leaves out, is not mixed; once nothing about it changes with time except its
// position it is frozen: taken out of the list the block loop visits, so ten thousand inaudible voices
// cost nothing per block. A frozen voice's position, ramps and fades are advanced in closed form when it
// wakes, which is exact: 32.32 fixed-point advances compose without rounding.
//
// Decisions are taken at exact frames only (the 128-frame grid of absolute frames, and the frames of
// commands that raise a gain or lift a mute), so the render does not depend on the block size.
#include "EngineImpl.h"

#include <algorithm>
#include <cmath>

namespace segue {

using namespace detail;

VirtualVoiceState::VirtualVoiceState(const EngineConfig& cfg, int physicalVoices)
    : virtualEnabled(std::isfinite(cfg.virtualThresholdDb) || cfg.realVoiceBudget > 0),
      virtualThresholdLinear(std::isfinite(cfg.virtualThresholdDb) ? float(dbToLinear(cfg.virtualThresholdDb))
                                                                   : 0.0f),
      busAudibilityCache(size_t(cfg.busCapacity), 1.0) {
    budgetRanking.reserve(size_t(physicalVoices));
}

namespace {
// The audibility estimate of a voice whose gain ramp and fade positions are `gain`, `fadeIn`, `fadeOut`.
double audibilityOf(const VoiceSlot& v, const Ramp& gain, int64_t fadeIn, int64_t fadeOut,
                    double busAudibility) noexcept {
    double g = gain.moving() ? std::max(gain.from, gain.to) : gain.to;
    if (fadeIn < v.fadeInFrames) // where the fade will be at the next grid point
        g *= fadeGain(v.fadeInCurve,
                      double(std::min(v.fadeInFrames, fadeIn + kVirtualGridFrames)) / double(v.fadeInFrames));
    if (v.state == VoiceState::Stopping)
        g *= fadeGain(v.fadeOutCurve, 1.0 - double(fadeOut) / double(v.fadeOutFrames));
    return g * double(v.sound->peak) * busAudibility;
}
} // namespace

double Engine::Impl::voiceAudibility(const VoiceSlot& v, int64_t frame) const noexcept {
    if (v.spatial) // 3D voices never freeze; their distance, cone and occlusion count too
        return audibilityOf(v, v.gainLinear, v.fadeInPosition, v.fadeOutPosition,
                            virtuals.busAudibilityCache[v.busIndex]) *
               spatialAudibility(v, int(&v - pool.voices.data()), frame);
    if (!v.frozen)
        return audibilityOf(v, v.gainLinear, v.fadeInPosition, v.fadeOutPosition,
                            virtuals.busAudibilityCache[v.busIndex]);
    // A frozen voice as it would be at `frame` (what thawing it would give), without thawing it.
    const int64_t elapsed = std::max<int64_t>(0, frame - v.frozenFrame);
    Ramp gain = v.gainLinear;
    gain.advance(elapsed);
    const int64_t fadeIn = v.fadeInPosition < v.fadeInFrames ? v.fadeInPosition + elapsed : v.fadeInPosition;
    const int64_t fadeOut = v.state == VoiceState::Stopping ? v.fadeOutPosition + elapsed : v.fadeOutPosition;
    return audibilityOf(v, gain, fadeIn, fadeOut, virtuals.busAudibilityCache[v.busIndex]);
}

void Engine::Impl::freezeVoice(int slot, int64_t frame) noexcept {
    VoiceSlot& v = pool.voices[size_t(slot)];
    v.frozen = true;
    v.frozenFrame = frame;
    // `frames` after `frame`, saturated: a fade or ramp may be as long as INT64_MAX frames (found by the capi
    // fuzz target: frame + INT64_MAX overflowed).
    const auto after = [frame](int64_t frames) {
        return frames > INT64_MAX - frame ? INT64_MAX : frame + frames;
    };
    int64_t end = -1;
    if (v.loop == LoopMode::Once) end = after(framesBefore(v.position, v.step, v.sound->frames));
    if (v.state == VoiceState::Stopping) {
        const int64_t fadeEnd = after(v.fadeOutFrames - v.fadeOutPosition);
        end = end < 0 ? fadeEnd : std::min(end, fadeEnd);
    }
    v.frozenEndFrame = end;
    int64_t deadline = end < 0 ? INT64_MAX : end;
    if (v.fadeInPosition < v.fadeInFrames)
        deadline = std::min(deadline, after(v.fadeInFrames - v.fadeInPosition));
    if (v.gainLinear.moving()) deadline = std::min(deadline, after(v.gainLinear.remaining()));
    v.frozenDeadline = deadline;
    virtuals.nextFrozenDeadline = std::min(virtuals.nextFrozenDeadline, deadline);
    pool.removeActive(slot); // a hole, closed by the caller's compactActive()
    pool.frozenIndex[size_t(slot)] = int(pool.frozenList.size());
    pool.frozenList.push_back(slot);
}

bool Engine::Impl::advanceFrozen(int slot, int64_t frame) noexcept {
    VoiceSlot& v = pool.voices[size_t(slot)];
    if (v.frozenEndFrame >= 0 && v.frozenEndFrame <= frame) {
        const VoiceEndReason why = v.state == VoiceState::Stopping ? v.stopReason : VoiceEndReason::Finished;
        endVoice(slot, why, v.frozenEndFrame); // removes it from frozenList
        return false;
    }
    // Thawing is always forward in time: a command's frame is never before the grid point the voice froze
    // at. A negative advance would make ramps extrapolate (0 x -inf = NaN gains): never let it through.
    assert(frame >= v.frozenFrame && "a frozen voice thaws forward in time");
    const int64_t elapsed = std::max<int64_t>(0, frame - v.frozenFrame);
    pool.removeFrozen(slot);
    v.position = advanced(v.position, v.step, elapsed);
    if (v.loop == LoopMode::Loop && v.position.frame >= v.loopEnd) {
        v.position.frame = v.loopStart + (v.position.frame - v.loopStart) % (v.loopEnd - v.loopStart);
        v.wrapped = true;
    }
    v.gainLinear.advance(elapsed);
    v.pan.advance(elapsed);
    if (v.fadeInPosition < v.fadeInFrames) v.fadeInPosition += elapsed;
    if (v.state == VoiceState::Stopping) v.fadeOutPosition += elapsed;
    virtuals.virtualFramesThisBlock += elapsed;
    return true;
}

bool Engine::Impl::thawVoice(int slot, int64_t frame) noexcept {
    if (!advanceFrozen(slot, frame)) return false;
    pool.insertActive(slot);
    return true;
}

void Engine::Impl::thawVoices(int count, int64_t frame) noexcept {
    if (count == 0) return;
    int kept = 0;
    for (int k = 0; k < count; ++k) {
        const int slot = pool.thawScratch[size_t(k)];
        if (advanceFrozen(slot, frame)) pool.thawScratch[size_t(kept++)] = slot;
    }
    if (kept == 0) return;
    const auto byStart = [&](int a, int b) {
        return pool.voices[size_t(a)].startOrder < pool.voices[size_t(b)].startOrder;
    };
    std::sort(pool.thawScratch.begin(), pool.thawScratch.begin() + kept, byStart);
    // One merge of two lists sorted by start order, instead of one insertion (and shift) per voice.
    pool.compactActive();
    const size_t total = pool.activeList.size() + size_t(kept);
    std::merge(pool.activeList.begin(), pool.activeList.end(), pool.thawScratch.begin(),
               pool.thawScratch.begin() + kept, pool.mergeScratch.begin(), byStart);
    pool.activeList.resize(total); // within the capacity reserved at creation
    std::copy(pool.mergeScratch.begin(), pool.mergeScratch.begin() + std::ptrdiff_t(total),
              pool.activeList.begin());
    for (size_t i = 0; i < total; ++i)
        pool.activeIndex[size_t(pool.activeList[i])] = int(i);
}

void Engine::Impl::wakeFrozenVoices(int64_t frame) noexcept {
    if (virtuals.nextFrozenDeadline > frame) return;
    virtuals.nextFrozenDeadline = INT64_MAX;
    int count = 0;
    for (const int slot : pool.frozenList) {
        const VoiceSlot& v = pool.voices[size_t(slot)];
        if (v.frozenDeadline <= frame)
            pool.thawScratch[size_t(count++)] = slot;
        else
            virtuals.nextFrozenDeadline = std::min(virtuals.nextFrozenDeadline, v.frozenDeadline);
    }
    thawVoices(count, frame);
}

void Engine::Impl::updateVirtualVoices(int64_t frame, bool all) noexcept {
    // Bus audibility: its own gain and mute times the loudest way out (parent, or a send). Plan order
    // has every bus before the buses it feeds, so walk it backwards.
    for (size_t i = block.plan->order.size(); i-- > 0;) {
        const PlanBus& pb = block.plan->order[i];
        const BusRuntime& b = mixer.busState[pb.index];
        const double mute =
            frame < b.muteRampEndFrame ? std::max(b.mutePreviousTarget, b.muteTarget) : b.muteTarget;
        const double own = mixer.busAudibility(pb.index, frame);
        double out = pb.parent == kNoBus ? own : own * virtuals.busAudibilityCache[pb.parent];
        for (const PlanSend& send : pb.sends)
            out = std::max(out, (send.tap == SendTap::PreFader ? mute : own) *
                                    mixer.sendAudibility(pb.index, block.plan->busIds[send.target],
                                                         send.gainLinear, frame) *
                                    virtuals.busAudibilityCache[send.target]);
        // Its post-fader signal is read (a sidechain, a level ducking rule): it is heard there too.
        if (pb.listened) out = std::max(out, own);
        virtuals.busAudibilityCache[pb.index] = out;
    }
    // A full decision also weighs the frozen voices, in place: only those that come back are thawed
    // (in one merge), so a raised bus gain over ten thousand frozen voices costs O(N), not O(N^2).
    if (all)
        for (size_t i = pool.frozenList.size(); i-- > 0;) {
            const int slot = pool.frozenList[i];
            const VoiceSlot& v = pool.voices[size_t(slot)];
            if (v.frozenEndFrame >= 0 && v.frozenEndFrame <= frame)
                endVoice(slot, v.state == VoiceState::Stopping ? v.stopReason : VoiceEndReason::Finished,
                         v.frozenEndFrame);
        }
    virtuals.budgetRanking.clear();
    const auto rank = [&](int slot) {
        VoiceSlot& v = pool.voices[size_t(slot)];
        const double a = voiceAudibility(v, frame);
        v.audibility = float(a);
        v.wantReal = 0;
        if (a >= double(virtuals.virtualThresholdLinear)) virtuals.budgetRanking.push_back(slot);
    };
    for (const int slot : pool.activeList)
        if (slot >= 0) rank(slot);
    if (all)
        for (const int slot : pool.frozenList)
            rank(slot);
    // The budget keeps the highest priorities, then the loudest, then the earliest started (a strict
    // order: the kept set does not depend on the order of the candidates).
    size_t keep = virtuals.budgetRanking.size();
    if (config.realVoiceBudget > 0 && virtuals.budgetRanking.size() > size_t(config.realVoiceBudget)) {
        keep = size_t(config.realVoiceBudget);
        std::nth_element(virtuals.budgetRanking.begin(),
                         virtuals.budgetRanking.begin() + std::ptrdiff_t(keep), virtuals.budgetRanking.end(),
                         [&](int x, int y) {
                             const VoiceSlot& a = pool.voices[size_t(x)];
                             const VoiceSlot& b = pool.voices[size_t(y)];
                             if (a.priority != b.priority) return a.priority > b.priority;
                             if (a.audibility != b.audibility) return a.audibility > b.audibility;
                             return a.startOrder < b.startOrder;
                         });
    }
    // Mark: 1 = real, 2 = over budget, 0 = below the threshold.
    for (size_t i = 0; i < virtuals.budgetRanking.size(); ++i)
        pool.voices[size_t(virtuals.budgetRanking[i])].wantReal = i < keep ? 1 : 2;
    if (all) {
        int count = 0;
        for (const int slot : pool.frozenList)
            if (pool.voices[size_t(slot)].wantReal == 1) pool.thawScratch[size_t(count++)] = slot;
        thawVoices(count, frame); // they join activeList, marked real, for the pass below
    }
    for (size_t i = 0; i < pool.activeList.size(); ++i) {
        const int slot = pool.activeList[i];
        if (slot < 0) continue;
        VoiceSlot& v = pool.voices[size_t(slot)];
        if (v.wantReal == 1) {
            if (v.isVirtual || v.goingVirtual) {
                const bool restart = v.isVirtual && v.whenVirtual == VirtualMode::Restart;
                if (restart) {
                    v.position = SourcePosition{v.startOffsetFrames, 0};
                    v.wrapped = false;
                }
                if (v.isVirtual && v.spatial) spatialBackFromVirtual(slot, restart);
                // Back from the budget: fade in. Back from inaudible: the gain or mute ramp that made it
                // audible again starts at this frame and is the fade.
                if (v.virtualByBudget || v.goingVirtual)
                    v.virtualGain.retarget(1.0, kVirtualFadeFrames);
                else
                    v.virtualGain = Ramp::settled(1.0);
                v.isVirtual = false;
                v.goingVirtual = false;
                v.virtualByBudget = false;
            }
        } else if (!v.isVirtual) {
            if (v.wantReal == 0) { // inaudible already: no fade needed
                v.isVirtual = true;
                v.goingVirtual = false;
                v.virtualByBudget = false;
                v.virtualGain = Ramp::settled(0.0);
                if (v.spatial) spatialTurnedVirtual(v, slot);
            } else if (!v.goingVirtual) { // audible but over budget: fade out first
                v.goingVirtual = true;
                v.virtualByBudget = true;
                v.virtualGain.retarget(0.0, kVirtualFadeFrames);
            }
            if (v.isVirtual && v.whenVirtual == VirtualMode::Stop) {
                endVoice(slot, VoiceEndReason::Virtual, frame);
                continue;
            }
        }
        // A virtual voice whose step is steady and that reads no stream leaves the block loop. A 3D voice
        // stays: its distance is weighed at every grid point.
        if (v.isVirtual && !v.goingVirtual && v.streamSlot < 0 && !v.stepStale && !v.spatial &&
            !v.pitchSemitones.moving() && !v.virtualGain.moving() && v.whenVirtual != VirtualMode::Restart)
            freezeVoice(slot, frame); // leaves a hole at activeList[i]
    }
    pool.compactActive();
    virtuals.virtualCount = int(pool.frozenList.size());
    for (const int slot : pool.activeList)
        virtuals.virtualCount += pool.voices[size_t(slot)].isVirtual ? 1 : 0;
}

} // namespace segue
