#pragma once
// The 3D room, audio thread only (SpatialVoices.cpp, SpatialGeometry.cpp, SpatialMix.cpp): the listeners,
// and one SpatialVoice per voice slot (preallocated; a slot's entry is live while its VoiceSlot::spatial
// is set). docs/spatial.md describes what is computed; this is where it is kept.
//
// A 3D voice is evaluated on the grid of kSpatialGridFrames absolute frames, and at the frame of every
// command that moves something (an emitter, a listener, occlusion, pitch): each evaluation computes the
// values at the next grid point (SpatialPoint) and sets linear per-sample ramps towards them from where
// the ramps are now. With doppler, the same evaluation sets the voice's step so that its read position
// reaches the emission time of the next grid point exactly (the lag below), so nothing drifts.

#include "SpatialMotion.h"
#include "SpatialPanner.h"

#include "segue/core/EngineConfig.h"
#include "segue/core/Interpolation.h"
#include "segue/core/Spatial3D.h"
#include "segue/core/spatial/Attenuation.h"
#include "segue/core/spatial/BinauralRenderer.h"
#include "segue/core/spatial/Cone.h"
#include "segue/core/spatial/Doppler.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <array>
#include <cstdint>
#include <vector>

namespace segue::detail {

// A value that moves linearly from `from` (at startFrame) to `to` over `length` frames: closed form in
// absolute frames, so it does not depend on how blocks are cut.
struct FrameRamp {
    double from = 0.0, to = 0.0;
    int64_t startFrame = 0, length = 0;
    double at(int64_t frame) const noexcept {
        if (frame <= startFrame) return length > 0 ? from : to;
        if (frame - startFrame >= length) return to;
        return from + (to - from) * (double(frame - startFrame) / double(length));
    }
    void retarget(double target, int64_t frame, int64_t frames) noexcept {
        from = at(frame);
        to = target;
        startFrame = frame;
        length = frames > 0 ? frames : 0;
    }
};

struct SpatialListener {
    bool enabled = false;
    MotionTrack track;
    spatial::Vec3 forward{0.0, 0.0, -1.0}; // unit
    spatial::Vec3 right{1.0, 0.0, 0.0};    // unit, forward x up
};

// What one evaluation gives for one frame.
struct SpatialPoint {
    double gains[spatial::kMaxSpeakers] = {}; // per output channel: attenuation x pan gain
    double attenuation = 0.0;                 // distance x cone x occlusion x obstruction
    double lowpass = 1.0;                     // one-pole coefficient of the direct path: 1 = open
    double delayFrames = 0.0;                 // propagation delay (0 without doppler)
    // Binaural: where the sound arrives from, in the listener's frame (Vec3.h axes), and how far it came.
    spatial::Vec3 direction{};
    double distanceMetres = 0.0;
};

// One 3D voice's state (by voice slot).
struct SpatialVoice {
    // ---- the description, fixed at start ----
    spatial::DistanceModel distanceModel = spatial::DistanceModel::InverseClamped;
    spatial::DistanceParams distance{};
    spatial::Cone cone{};
    double coneLowpass = 1.0; // coefficient outside the outer cone (1: none)
    double occludedGainDb = 0.0, obstructedGainDb = 0.0;
    double occludedLowpass = 1.0, obstructedLowpass = 1.0; // coefficients at 1
    double dopplerFactor = 0.0;
    double spread = 0.0;
    // ---- moved by commands ----
    MotionTrack emitter;
    FrameRamp occlusion, obstruction;
    // ---- the listener that hears it ----
    int listener = -1; // -1: none enabled (silent)
    int switchTo = -1; // a change of listener in progress: the gains dip to 0 until toFrame
    // ---- the interval being rendered, [fromFrame, toFrame) ----
    bool evaluate = true; // evaluate at the next frame rendered (a command moved something)
    bool reinit = true; // start from the values of that frame, not from the ramps (start, back from virtual)
    bool fromSilence = false;   // back from virtual: the gains start at 0 and ramp up over one interval
    bool dopplerActive = false; // this interval's step comes from the emission times
    int64_t fromFrame = 0, toFrame = 0;
    float gainFrom[spatial::kMaxSpeakers] = {}, gainSlope[spatial::kMaxSpeakers] = {};
    float gainTo[spatial::kMaxSpeakers] = {};
    float lowpassFrom = 1.0f, lowpassSlope = 0.0f, lowpassTo = 1.0f;
    double attenuationFrom = 0.0, attenuationTo = 0.0;
    float lowpassState = 0.0f;
    // ---- doppler ----
    int64_t arrivalFrame = 0; // the source frame the voice starts at: silence before it (until it wraps)
    // How far (2^-32 source frames) the read position is behind where a voice without delay would be:
    // the target at each evaluation is delayFrames x pitchStep.
    int64_t lagUnits = 0;
    uint64_t pitchStep = kFixedOne; // the step without doppler, for this interval
    bool pitchStale = true;         // pitchStep must be computed again (a start, a pitch command, a ramp)
};

struct SpatialState {
    SpatialState(const EngineConfig& config, int physicalVoices);

    const spatial::SpeakerLayout* layout; // the output's (every bus has it)
    SpatialPanner panner;                 // its speaker pairs, prepared once
    double sampleRate = 48000.0;
    double speedOfSound = spatial::kSpeedOfSoundMetresPerSecond;
    std::array<SpatialListener, kMaxListeners> listeners;
    std::vector<SpatialVoice> voices; // by voice slot
    // Binaural output (EngineConfig::hrtf): one renderer per voice slot, prepared on [control] at create,
    // reset when the slot starts a 3D voice (or one comes back from virtual); empty otherwise. Gains are
    // then the attenuation alone on both channels, the renderer adds the direction.
    bool binaural = false;
    std::vector<spatial::BinauralRenderer> renderers; // by voice slot
};

// [any] The values of `voice` at `frame` as `listener` hears it (SpatialGeometry.cpp).
SpatialPoint evaluatePoint(const SpatialState& state, const SpatialVoice& voice,
                           const SpatialListener& listener, int64_t frame) noexcept;
// [any] The enabled listener nearest to the emitter at `frame`, or -1; `current` stays unless another is
// more than 1% nearer (or `current` is disabled or -1).
int chooseListener(const SpatialState& state, const SpatialVoice& voice, int64_t frame, int current) noexcept;
// [any] For virtual-voice decisions: the attenuation at `frame` from the current positions (no delay),
// with the louder end of an occlusion ramp; 0 when no listener is enabled.
double audibleAttenuation(const SpatialState& state, const SpatialVoice& voice, int64_t frame) noexcept;
// [any] The one-pole coefficient (y += a (x - y)) of a low-pass at `hz` (0: none, 1).
double onePoleCoefficient(double hz, double sampleRate) noexcept;

} // namespace segue::detail
