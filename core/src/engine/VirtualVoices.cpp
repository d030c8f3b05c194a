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

double Engine::Impl::busAudibility(uint32_t bus, int64_t frame) const noexcept {
    const BusRuntime& b = busState[bus];
    const double gain = frame < b.gainRampEndFrame ? std::max(b.gainPreviousTarget, b.gainTarget) : b.gainTarget;
    const double mute = frame < b.muteRampEndFrame ? std::max(b.mutePreviousTarget, b.muteTarget) : b.muteTarget;
    return gain * mute;
}

double Engine::Impl::voiceAudibility(const VoiceSlot& v, int64_t) const noexcept {
    double g = v.gainLinear.moving() ? std::max(v.gainLinear.from, v.gainLinear.to) : v.gainLinear.to;
    if (v.fadeInPosition < v.fadeInFrames) // where the fade will be at the next grid point
        g *= fadeGain(v.fadeInCurve, double(std::min(v.fadeInFrames, v.fadeInPosition + kVirtualGridFrames)) /
                                         double(v.fadeInFrames));
    if (v.state == VoiceState::Stopping)
        g *= fadeGain(v.fadeOutCurve, 1.0 - double(v.fadeOutPosition) / double(v.fadeOutFrames));
    return g * double(v.sound->peak) * busAudibilityCache[v.busIndex];
}

void Engine::Impl::insertActive(int slot) noexcept {
    const uint64_t order = voices[size_t(slot)].startOrder;
    const auto at = std::lower_bound(activeList.begin(), activeList.end(), order,
                                     [&](int s, uint64_t o) { return voices[size_t(s)].startOrder < o; });
    const size_t index = size_t(at - activeList.begin());
    activeList.insert(at, slot); // within the capacity reserved at creation: no allocation
    for (size_t i = index; i < activeList.size(); ++i) activeIndex[size_t(activeList[i])] = int(i);
}

void Engine::Impl::removeActive(int slot) noexcept {
    // Keep activeList in start order (it decides the summation order): shift the tail down.
    const int index = activeIndex[size_t(slot)];
    activeList.erase(activeList.begin() + index);
    for (size_t i = size_t(index); i < activeList.size(); ++i) activeIndex[size_t(activeList[i])] = int(i);
    activeIndex[size_t(slot)] = -1;
}

void Engine::Impl::removeFrozen(int slot) noexcept {
    const int index = frozenIndex[size_t(slot)];
    const int last = frozenList.back();
    frozenList[size_t(index)] = last;
    frozenIndex[size_t(last)] = index;
    frozenList.pop_back();
    frozenIndex[size_t(slot)] = -1;
    voices[size_t(slot)].frozen = false;
}

void Engine::Impl::freezeVoice(int slot, int64_t frame) noexcept {
    VoiceSlot& v = voices[size_t(slot)];
    v.frozen = true;
    v.frozenFrame = frame;
    int64_t end = -1;
    if (v.loop == LoopMode::Once) end = frame + framesBefore(v.position, v.step, v.sound->frames);
    if (v.state == VoiceState::Stopping) {
        const int64_t fadeEnd = frame + (v.fadeOutFrames - v.fadeOutPosition);
        end = end < 0 ? fadeEnd : std::min(end, fadeEnd);
    }
    v.frozenEndFrame = end;
    int64_t deadline = end < 0 ? INT64_MAX : end;
    if (v.fadeInPosition < v.fadeInFrames) deadline = std::min(deadline, frame + v.fadeInFrames - v.fadeInPosition);
    if (v.gainLinear.moving()) deadline = std::min(deadline, frame + v.gainLinear.remaining());
    v.frozenDeadline = deadline;
    nextFrozenDeadline = std::min(nextFrozenDeadline, deadline);
    removeActive(slot);
    frozenIndex[size_t(slot)] = int(frozenList.size());
    frozenList.push_back(slot);
}

bool Engine::Impl::thawVoice(int slot, int64_t frame) noexcept {
    VoiceSlot& v = voices[size_t(slot)];
    if (v.frozenEndFrame >= 0 && v.frozenEndFrame <= frame) {
        endVoice(slot, EngineEventType::VoiceEnded, v.frozenEndFrame); // removes it from frozenList
        return false;
    }
    const int64_t elapsed = frame - v.frozenFrame;
    removeFrozen(slot);
    v.position = advanced(v.position, v.step, elapsed);
    if (v.loop == LoopMode::Loop && v.position.frame >= v.loopEnd) {
        v.position.frame = v.loopStart + (v.position.frame - v.loopStart) % (v.loopEnd - v.loopStart);
        v.wrapped = true;
    }
    v.gainLinear.advance(elapsed);
    v.pan.advance(elapsed);
    if (v.fadeInPosition < v.fadeInFrames) v.fadeInPosition += elapsed;
    if (v.state == VoiceState::Stopping) v.fadeOutPosition += elapsed;
    virtualFramesThisBlock += elapsed;
    insertActive(slot);
    return true;
}

void Engine::Impl::wakeFrozenVoices(int64_t frame) noexcept {
    if (nextFrozenDeadline > frame) return;
    nextFrozenDeadline = INT64_MAX;
    for (size_t i = 0; i < frozenList.size();) {
        const int slot = frozenList[i];
        const VoiceSlot& v = voices[size_t(slot)];
        if (v.frozenDeadline <= frame) {
            thawVoice(slot, frame); // swaps the last frozen voice into position i
            continue;
        }
        nextFrozenDeadline = std::min(nextFrozenDeadline, v.frozenDeadline);
        ++i;
    }
}

void Engine::Impl::updateVirtualVoices(int64_t frame, bool all) noexcept {
    if (all)
        while (!frozenList.empty()) thawVoice(frozenList.back(), frame);
    // Bus audibility: its own gain and mute times the loudest way out (parent, or a send). Plan order
    // has every bus before the buses it feeds, so walk it backwards.
    for (size_t i = plan->order.size(); i-- > 0;) {
        const PlanBus& pb = plan->order[i];
        const BusRuntime& b = busState[pb.index];
        const double mute = frame < b.muteRampEndFrame ? std::max(b.mutePreviousTarget, b.muteTarget) : b.muteTarget;
        const double own = busAudibility(pb.index, frame);
        double out = pb.parent == kNoBus ? own : own * busAudibilityCache[pb.parent];
        for (const PlanSend& send : pb.sends)
            out = std::max(out, (send.tap == SendTap::PreFader ? mute : own) * double(send.gainLinear) *
                                    busAudibilityCache[send.target]);
        busAudibilityCache[pb.index] = out;
    }
    budgetRanking.clear();
    for (const int slot : activeList) {
        VoiceSlot& v = voices[size_t(slot)];
        const double a = voiceAudibility(v, frame);
        v.audibility = float(a);
        if (a >= double(virtualThresholdLinear)) budgetRanking.push_back(slot);
    }
    // The budget keeps the highest priorities, then the loudest, then the earliest started.
    size_t keep = budgetRanking.size();
    if (config.realVoiceBudget > 0 && budgetRanking.size() > size_t(config.realVoiceBudget)) {
        keep = size_t(config.realVoiceBudget);
        std::nth_element(budgetRanking.begin(), budgetRanking.begin() + std::ptrdiff_t(keep), budgetRanking.end(),
                         [&](int x, int y) {
                             const VoiceSlot& a = voices[size_t(x)];
                             const VoiceSlot& b = voices[size_t(y)];
                             if (a.priority != b.priority) return a.priority > b.priority;
                             if (a.audibility != b.audibility) return a.audibility > b.audibility;
                             return a.startOrder < b.startOrder;
                         });
    }
    // Mark: 1 = real, 2 = over budget, 0 = below the threshold.
    for (const int slot : activeList) voices[size_t(slot)].wantReal = 0;
    for (size_t i = 0; i < budgetRanking.size(); ++i) voices[size_t(budgetRanking[i])].wantReal = i < keep ? 1 : 2;
    for (size_t i = 0; i < activeList.size();) {
        const int slot = activeList[i];
        VoiceSlot& v = voices[size_t(slot)];
        if (v.wantReal == 1) {
            if (v.isVirtual || v.goingVirtual) {
                if (v.isVirtual && v.whenVirtual == VirtualMode::Restart) {
                    v.position = SourcePosition{v.startOffsetFrames, 0};
                    v.wrapped = false;
                }
                // Back from the budget: fade in. Back from inaudible: the gain or mute ramp that made it
                // audible again starts at this frame and is the fade.
                if (v.virtualByBudget || v.goingVirtual) v.virtualGain.retarget(1.0, kVirtualFadeFrames);
                else v.virtualGain = Ramp::settled(1.0);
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
            } else if (!v.goingVirtual) { // audible but over budget: fade out first
                v.goingVirtual = true;
                v.virtualByBudget = true;
                v.virtualGain.retarget(0.0, kVirtualFadeFrames);
            }
            if (v.isVirtual && v.whenVirtual == VirtualMode::Stop) {
                endVoice(slot, EngineEventType::VoiceEnded, frame);
                continue;
            }
        }
        // A virtual voice whose step is steady and that reads no stream leaves the block loop.
        if (v.isVirtual && !v.goingVirtual && v.streamSlot < 0 && !v.stepStale && !v.pitchSemitones.moving() &&
            !v.virtualGain.moving() && v.whenVirtual != VirtualMode::Restart) {
            freezeVoice(slot, frame); // removes activeList[i]
            continue;
        }
        ++i;
    }
    virtualCount = int(frozenList.size());
    for (const int slot : activeList) virtualCount += voices[size_t(slot)].isVirtual ? 1 : 0;
}

} // namespace segue
