// The geometry of a 3D voice at one frame ([any], pure: no state changes): where the sound heard then was
// emitted, how far it travelled, from which azimuth it arrives, and the gains and low-pass that follow
// (docs/spatial.md). The grid evaluations of SpatialVoices.cpp call it; so do the tests.
#include "SpatialState.h"

#include "segue/core/Types.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segue::detail {

using spatial::Vec3;

SpatialState::SpatialState(const EngineConfig& config, int physicalVoices)
    : layout(&spatial::speakerLayout(outputLayoutOf(config))), panner(*layout),
      sampleRate(double(config.sampleRate)), voices(size_t(physicalVoices)), binaural(config.hrtf != nullptr),
      renderers(binaural ? size_t(physicalVoices) : 0) {
    for (int i = 0; i < kMaxListeners; ++i) {
        listeners[size_t(i)].enabled = i == 0;
        listeners[size_t(i)].track.reset(0, {}, {}, {});
    }
}

double onePoleCoefficient(double hz, double sampleRate) noexcept {
    if (!(hz > 0.0)) return 1.0;
    return 1.0 - std::exp(-2.0 * std::numbers::pi * hz / sampleRate);
}

namespace {

// The coefficient at amount x (0..1) of a low-pass whose coefficient at 1 is `full`: linear from open.
double lowpassAt(double x, double full) noexcept {
    return 1.0 - x * (1.0 - full);
}

double occlusionGain(const SpatialVoice& v, double occlusion, double obstruction) noexcept {
    return (occlusion == 0.0 ? 1.0 : dbToLinear(occlusion * v.occludedGainDb)) *
           (obstruction == 0.0 ? 1.0 : dbToLinear(obstruction * v.obstructedGainDb));
}

// An emitter without a direction, or with a cone of 360 degrees, radiates the same way everywhere.
bool omnidirectional(const SpatialVoice& v, const Vec3& direction) noexcept {
    return direction == Vec3{} || v.cone.innerAngleDeg >= 360.0;
}

} // namespace

SpatialPoint evaluatePoint(const SpatialState& state, const SpatialVoice& v, const SpatialListener& listener,
                           int64_t frame) noexcept {
    const Vec3 at = listener.track.positionAt(frame, state.sampleRate);
    Emission e;
    if (v.dopplerFactor > 0.0) {
        e = v.emitter.emission(frame, at, state.speedOfSound / v.dopplerFactor, state.sampleRate);
    } else {
        e.position = v.emitter.positionAt(frame, state.sampleRate);
        e.direction = v.emitter.pieceAt(frame).direction;
    }
    SpatialPoint point;
    const Vec3 toSource = e.position - at;
    const double outside =
        omnidirectional(v, e.direction) ? 0.0 : spatial::coneOutside(v.cone, e.direction, at - e.position);
    const double occlusion = v.occlusion.at(frame), obstruction = v.obstruction.at(frame);
    point.attenuation = spatial::distanceGain(v.distanceModel, length(toSource), v.distance) *
                        (1.0 + outside * (v.cone.outerGain - 1.0)) * occlusionGain(v, occlusion, obstruction);
    point.lowpass = std::min({lowpassAt(outside, v.coneLowpass), lowpassAt(occlusion, v.occludedLowpass),
                              lowpassAt(obstruction, v.obstructedLowpass)});
    point.delayFrames = e.delaySeconds * state.sampleRate;
    point.distanceMetres = length(toSource);
    if (state.binaural) {
        // The direction in the listener's frame (x right, y up, -z forward); the renderer turns it into
        // both ears' filters and delays, so the gains are the attenuation alone.
        const Vec3 up = cross(listener.right, listener.forward);
        point.direction = {dot(toSource, listener.right), dot(toSource, up),
                           -dot(toSource, listener.forward)};
        for (int c = 0; c < state.layout->channels; ++c)
            point.gains[c] = point.attenuation;
        return point;
    }
    // Elevation is projected away: the source's direction in the listener's horizontal plane (spanned by
    // its forward and right) is panned; straight ahead when it has no extent there.
    double pan[spatial::kMaxSpeakers];
    state.panner.gains(dot(toSource, listener.forward), -dot(toSource, listener.right), v.spread, pan);
    for (int c = 0; c < state.layout->channels; ++c)
        point.gains[c] = point.attenuation * pan[c];
    return point;
}

int chooseListener(const SpatialState& state, const SpatialVoice& v, int64_t frame, int current) noexcept {
    int enabled = 0, only = -1;
    for (int i = 0; i < kMaxListeners; ++i)
        if (state.listeners[size_t(i)].enabled) {
            ++enabled;
            only = i;
        }
    if (enabled <= 1) return only; // the usual case: no distances to compare
    const Vec3 source = v.emitter.positionAt(frame, state.sampleRate);
    int best = -1;
    double bestSquared = 0.0, currentSquared = 0.0;
    for (int i = 0; i < kMaxListeners; ++i) {
        const SpatialListener& l = state.listeners[size_t(i)];
        if (!l.enabled) continue;
        const Vec3 d = l.track.positionAt(frame, state.sampleRate) - source;
        const double squared = dot(d, d);
        if (i == current) currentSquared = squared;
        if (best < 0 || squared < bestSquared) {
            best = i;
            bestSquared = squared;
        }
    }
    // Hysteresis: the current listener stays unless another is more than 1% nearer.
    if (current >= 0 && best != current && state.listeners[size_t(current)].enabled &&
        bestSquared >= currentSquared * (0.99 * 0.99))
        return current;
    return best;
}

double audibleAttenuation(const SpatialState& state, const SpatialVoice& v, int64_t frame) noexcept {
    const int index = chooseListener(state, v, frame, -1);
    if (index < 0) return 0.0;
    const SpatialListener& l = state.listeners[size_t(index)];
    const Vec3 at = l.track.positionAt(frame, state.sampleRate);
    const Vec3 source = v.emitter.positionAt(frame, state.sampleRate);
    const Vec3& direction = v.emitter.pieceAt(frame).direction;
    const double cone =
        omnidirectional(v, direction) ? 1.0 : spatial::coneGain(v.cone, direction, at - source);
    const FrameRamp& o = v.occlusion;
    const FrameRamp& b = v.obstruction;
    const double occlusion = frame - o.startFrame < o.length ? std::min(o.at(frame), o.to) : o.to;
    const double obstruction = frame - b.startFrame < b.length ? std::min(b.at(frame), b.to) : b.to;
    return spatial::distanceGain(v.distanceModel, length(at - source), v.distance) * cone *
           occlusionGain(v, occlusion, obstruction);
}

} // namespace segue::detail
