// Engine: 3D voices on the audio thread ([audio], noexcept, no allocation): their start, the commands
// that move emitters and listeners, and the evaluation on the grid of absolute frames that sets the
// per-sample gain and low-pass ramps and, with doppler, the step that makes the read position meet the
// emission time at every grid point (SpatialState.h, docs/spatial.md).
#include "EngineImpl.h"

#include <algorithm>
#include <cmath>

namespace segue {

using namespace detail;

namespace {

__extension__ using SignedWide = __int128;

// `pos` moved by `units` (2^-32 source frames, either sign).
SourcePosition shifted(SourcePosition pos, int64_t units) noexcept {
    const SignedWide total = SignedWide(pos.frame) * SignedWide(kFixedOne) + SignedWide(pos.frac) + units;
    const SignedWide frame = total >= 0 ? total / SignedWide(kFixedOne)
                                        : -((-total + SignedWide(kFixedOne) - 1) / SignedWide(kFixedOne));
    pos.frame = int64_t(frame);
    pos.frac = uint32_t(uint64_t(total - frame * SignedWide(kFixedOne)));
    return pos;
}

// A gain this small (-100 dB) may jump: a listener change from silence needs no dip.
constexpr float kSilentGain = 1e-5f;

} // namespace

void Engine::Impl::startSpatial(VoiceSlot& v, int slot, const Voice3D& d, int64_t frame) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    s = SpatialVoice{};
    s.distanceModel = d.distanceModel;
    s.distance = d.distance;
    s.cone = d.cone;
    s.coneLowpass = onePoleCoefficient(d.coneOuterLowpassHz, spatial.sampleRate);
    s.occludedGainDb = d.occlusionResponse.occludedGainDb;
    s.obstructedGainDb = d.occlusionResponse.obstructedGainDb;
    s.occludedLowpass = onePoleCoefficient(d.occlusionResponse.occludedLowpassHz, spatial.sampleRate);
    s.obstructedLowpass = onePoleCoefficient(d.occlusionResponse.obstructedLowpassHz, spatial.sampleRate);
    s.dopplerFactor = d.dopplerFactor;
    s.spread = d.spread;
    s.emitter.reset(frame, d.position, d.velocity, spatial::normalized(d.direction));
    s.occlusion = FrameRamp{d.occlusion, d.occlusion, frame, 0};
    s.obstruction = FrameRamp{d.obstruction, d.obstruction, frame, 0};
    s.arrivalFrame = v.position.frame;
    v.spatial = true;
}

int64_t Engine::Impl::prepareSpatial(VoiceSlot& v, int slot, int64_t now) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    if (s.evaluate || s.reinit || now >= s.toFrame) evaluateSpatial(v, slot, now);
    return s.toFrame - now;
}

void Engine::Impl::evaluateSpatial(VoiceSlot& v, int slot, int64_t now) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    const int channelCount = spatial.layout->channels;
    const int64_t next = (now / kSpatialGridFrames + 1) * kSpatialGridFrames;
    s.evaluate = false;
    bool jump = s.reinit; // the lag is set at once rather than ramped to
    if (s.switchTo >= 0 && !s.reinit) {
        // A change of listener: the gains dip to 0 until toFrame, then the new listener takes over. What
        // moved meanwhile is evaluated then.
        if (now < s.toFrame) return;
        s.listener = s.switchTo;
        s.switchTo = -1;
        jump = true;
    }
    // Where the ramps are now.
    float gains[spatial::kMaxSpeakers];
    float lowpass = 1.0f;
    double attenuation = 0.0;
    if (s.reinit) {
        s.switchTo = -1;
        s.listener = chooseListener(spatial, s, now, -1);
        SpatialPoint p;
        if (s.listener >= 0) p = evaluatePoint(spatial, s, spatial.listeners[size_t(s.listener)], now);
        if (spatial.binaural) {
            // A new start (or back from virtual): no history, and the direction of now at once.
            spatial::BinauralRenderer& renderer = spatial.renderers[size_t(slot)];
            renderer.reset();
            if (s.listener >= 0) renderer.setTarget(p.direction, p.distanceMetres, 1);
        }
        for (int c = 0; c < channelCount; ++c)
            gains[c] = s.fromSilence ? 0.0f : float(p.gains[c]);
        lowpass = float(p.lowpass);
        attenuation = s.fromSilence ? 0.0 : p.attenuation;
        s.fromSilence = false;
    } else if (now >= s.toFrame) {
        std::copy(s.gainTo, s.gainTo + channelCount, gains);
        lowpass = s.lowpassTo;
        attenuation = s.attenuationTo;
    } else {
        const float k = float(now - s.fromFrame);
        for (int c = 0; c < channelCount; ++c)
            gains[c] = s.gainFrom[c] + s.gainSlope[c] * k;
        lowpass = s.lowpassFrom + s.lowpassSlope * k;
        attenuation = s.attenuationFrom + (s.attenuationTo - s.attenuationFrom) * double(now - s.fromFrame) /
                                              double(s.toFrame - s.fromFrame);
    }
    // Who hears it at the next grid point.
    const int heard = chooseListener(spatial, s, next, s.listener);
    bool dip = false;
    if (heard != s.listener) {
        const bool silentNow =
            std::all_of(gains, gains + channelCount, [](float g) { return std::fabs(g) <= kSilentGain; });
        if (heard < 0) {
            s.listener = -1; // none enabled: fade out, the lag stays
        } else if (s.listener < 0 || silentNow) {
            s.listener = heard; // nothing to hear yet: change at once
            jump = true;
        } else {
            s.switchTo = heard;
            dip = true;
        }
    }
    SpatialPoint target;
    target.lowpass = lowpass;
    if (!dip && s.listener >= 0)
        target = evaluatePoint(spatial, s, spatial.listeners[size_t(s.listener)], next);
    const int64_t frames = next - now;
    // Binaural: at each grid point (and at a start) the filters crossfade to those of the next one over
    // the segment, as the gains do. An evaluation between grid points (a command) leaves the crossfade
    // running: the renderer counts frames, so its targets are given at absolute grid frames only.
    if (spatial.binaural && !dip && s.listener >= 0 && (s.reinit || now % kSpatialGridFrames == 0))
        spatial.renderers[size_t(slot)].setTarget(target.direction, target.distanceMetres, frames);
    if (s.dopplerFactor > 0.0) {
        if (s.pitchStale || s.reinit || v.pitchSemitones.moving()) {
            s.pitchStep = voiceStep(v);
            s.pitchStale = v.pitchSemitones.moving(); // once more after the ramp has settled
        }
        const uint64_t pitch = s.pitchStep;
        if (jump && s.listener >= 0) {
            const SpatialPoint here = evaluatePoint(spatial, s, spatial.listeners[size_t(s.listener)], now);
            const int64_t lag = std::llround(here.delayFrames * double(pitch));
            v.position = shifted(v.position, s.lagUnits - lag);
            s.lagUnits = lag;
        }
        const int64_t lagTarget =
            dip || s.listener < 0 ? s.lagUnits : std::llround(target.delayFrames * double(pitch));
        // Over `frames` the read position advances by pitch x frames less the lag's growth.
        const int64_t advance = int64_t(pitch) * frames - (lagTarget - s.lagUnits);
        const uint64_t maxStep = v.streamSlot >= 0 ? kMaxStreamStep : kMaxStep;
        v.step = std::clamp<uint64_t>(advance > 0 ? uint64_t(advance / frames) : 1, 1, maxStep);
        s.dopplerActive = true;
    }
    s.fromFrame = now;
    s.toFrame = next;
    const float length = float(frames);
    for (int c = 0; c < channelCount; ++c) {
        s.gainFrom[c] = gains[c];
        s.gainTo[c] = float(target.gains[c]);
        s.gainSlope[c] = (s.gainTo[c] - gains[c]) / length;
    }
    s.lowpassFrom = lowpass;
    s.lowpassTo = float(target.lowpass);
    s.lowpassSlope = (s.lowpassTo - lowpass) / length;
    s.attenuationFrom = attenuation;
    s.attenuationTo = target.attenuation;
    s.reinit = false;
}

int64_t Engine::Impl::spatialSilence(const VoiceSlot& v, int slot, uint64_t step) const noexcept {
    const SpatialVoice& s = spatial.voices[size_t(slot)];
    // Before its first sound arrives (the lag puts the read position before where the voice started)
    // the voice is silent; a looped voice that has wrapped reads its loop instead.
    if (!s.dopplerActive || v.wrapped || v.position.frame >= s.arrivalFrame) return 0;
    return framesBefore(v.position, step, s.arrivalFrame);
}

void Engine::Impl::advanceSpatial(int slot, uint64_t step, int64_t frames) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    if (s.dopplerActive) s.lagUnits += frames * (int64_t(s.pitchStep) - int64_t(step));
}

void Engine::Impl::spatialTurnedVirtual(VoiceSlot& v, int slot) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    if (!s.dopplerActive) return;
    // While virtual the voice advances as one without delay would (the lag is kept) and is not evaluated;
    // it is set afresh when the voice returns.
    s.dopplerActive = false;
    v.step = voiceStep(v);
    v.stepStale = true;
}

void Engine::Impl::spatialBackFromVirtual(int slot, bool restarted) noexcept {
    SpatialVoice& s = spatial.voices[size_t(slot)];
    // It was inaudible (or had no listener): it fades in over one grid interval from the values of now.
    s.reinit = true;
    s.fromSilence = true;
    if (restarted) s.lagUnits = 0; // the read position went back to the start: nothing lags yet
}

double Engine::Impl::spatialAudibility(const VoiceSlot& v, int slot, int64_t frame) const noexcept {
    if (!v.spatial) return 1.0;
    const SpatialVoice& s = spatial.voices[size_t(slot)];
    const double now = audibleAttenuation(spatial, s, frame);
    // A voice that plays stays until its ramps have faded out what it plays (a listener switched off
    // must not cut it mid-ramp).
    if (v.isVirtual || s.toFrame < frame) return now;
    return std::max({now, s.attenuationFrom, s.attenuationTo});
}

// ---- commands -------------------------------------------------------------------------------------

void Engine::Impl::applySpatialCommand(const VoiceEmitter& c, int64_t now) noexcept {
    const int slot = pool.voiceIds.find(c.voiceId);
    if (slot < 0 || !pool.voices[size_t(slot)].spatial) return; // ended (3D voices never freeze)
    SpatialVoice& s = spatial.voices[size_t(slot)];
    s.emitter.update(now, c.position, c.velocity, c.direction, spatial.sampleRate);
    s.evaluate = true;
}

void Engine::Impl::applySpatialCommand(const VoiceOcclusion& c, int64_t now) noexcept {
    const int slot = pool.voiceIds.find(c.voiceId);
    if (slot < 0 || !pool.voices[size_t(slot)].spatial) return;
    SpatialVoice& s = spatial.voices[size_t(slot)];
    const int64_t frames = c.rampFrames < 0 ? smoothingFrames : c.rampFrames;
    s.occlusion.retarget(c.occlusion, now, frames);
    s.obstruction.retarget(c.obstruction, now, frames);
    s.evaluate = true;
}

void Engine::Impl::applySpatialCommand(const ListenerMotion& c, int64_t now) noexcept {
    SpatialListener& l = spatial.listeners[size_t(c.index)];
    l.track.update(now, c.position, c.velocity, {}, spatial.sampleRate);
    l.forward = c.forward;
    l.right = c.right;
    reevaluateSpatialVoices();
}

void Engine::Impl::applySpatialCommand(const ListenerEnable& c, int64_t) noexcept {
    spatial.listeners[size_t(c.index)].enabled = c.enabled;
    reevaluateSpatialVoices();
}

void Engine::Impl::reevaluateSpatialVoices() noexcept {
    for (const int slot : pool.activeList)
        if (slot >= 0 && pool.voices[size_t(slot)].spatial) spatial.voices[size_t(slot)].evaluate = true;
}

} // namespace segue
