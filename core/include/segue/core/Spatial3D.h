#pragma once
// Spatial3D: what makes a voice a 3D voice, and the listeners that hear it (docs/spatial.md).
//
// Aims:
//   - A voice played with PlayParams::spatial set is an emitter: it has a position, a velocity and a
//     direction in Segue's 3D space (spatial/Vec3.h: metres, right-handed, +X right, +Y up, -Z forward).
//     Without it a voice is the 2D voice it always was, bit for bit.
//   - The engine renders each emitter for the nearest of up to kMaxListeners enabled listeners: distance
//     attenuation x cone x occlusion and obstruction, one direct-path low-pass, panning over the output
//     layout's speakers (spatial::panGains), and doppler as a propagation delay (the sound heard at t left
//     the emitter at the emission time te, with t - te = dopplerFactor |x_listener(t) - x_emitter(te)| / c).
//   - Everything is evaluated on a grid of absolute engine frames (kSpatialGridFrames) and ramped per
//     sample between grid points, so a moving emitter renders bit-identically at any block size.
//
// Threads: the descriptions here are plain values filled on [control] and copied into the engine's
// commands (Engine::play, Engine::setVoiceEmitter, Engine::setListener ...). The audio thread never sees
// these structs, only its own copy in preallocated voice-slot state.

#include "segue/core/Error.h"
#include "segue/core/spatial/Attenuation.h"
#include "segue/core/spatial/Cone.h"
#include "segue/core/spatial/Vec3.h"

#include <cstdint>

namespace segue {

// Listeners 0 .. kMaxListeners - 1 (split screen). Listener 0 starts enabled at the origin looking down
// -Z with +Y up; the others start disabled there.
constexpr int kMaxListeners = 4;

// Distances, directions, gains and the doppler read position of every 3D voice are evaluated every
// kSpatialGridFrames absolute engine frames (and at the frame of every command that moves something);
// between grid points each channel gain and the low-pass coefficient move linearly per sample.
constexpr int64_t kSpatialGridFrames = 64;

// How occlusion and obstruction (each 0..1, set by the game) turn into a gain and a low-pass on the
// voice. At value x the gain is x * gainDb (linear in dB) and the one-pole low-pass coefficient moves
// linearly from 1 (open) to the coefficient of lowpassHz at x = 1. Occlusion (a wall between) takes the
// whole sound; obstruction (something in the direct path, the room's reflections get through) takes the
// direct path: a voice has one output today, so both apply to it.
struct OcclusionResponse {
    double occludedGainDb = -18.0;     // at occlusion 1, -120 .. 0
    double occludedLowpassHz = 1000.0; // at occlusion 1; 0 = no low-pass
    double obstructedGainDb = -9.0;    // at obstruction 1, -120 .. 0
    double obstructedLowpassHz = 3000.0;
};

// A 3D voice: PlayParams::spatial. Positions and directions are those at the voice's start frame; the
// game moves it with Engine::setVoiceEmitter.
struct Voice3D {
    spatial::Vec3 position{};  // metres
    spatial::Vec3 velocity{};  // metres per second: the emitter moves in a straight line between updates
    spatial::Vec3 direction{}; // where its cone points (any length); zero = omnidirectional
    spatial::DistanceModel distanceModel = spatial::DistanceModel::InverseClamped;
    spatial::DistanceParams distance{};
    spatial::Cone cone{}; // OpenAL semantics; the default (360, 360) is omnidirectional
    double coneOuterLowpassHz =
        0.0; // the low-pass outside the outer cone (linear in angle between); 0 = none
    // Scales the propagation delay: 1 = physical, 0 = no delay and no pitch change (the read position is a
    // 2D voice's, bit for bit), above 1 exaggerates. 0 .. 10.
    double dopplerFactor = 1.0;
    double spread = 0.0;      // 0 = a point source, 1 = every speaker at equal level (spatial::panGains)
    double occlusion = 0.0;   // 0 .. 1, see OcclusionResponse; Engine::setVoiceOcclusion changes it
    double obstruction = 0.0; // 0 .. 1
    OcclusionResponse occlusionResponse{};
};

// [any] Checks a description: finite vectors, the distance parameters, the cone, the ranges above. The
// message names the field ("spatial.velocity: expected finite components, found (nan, 0, 0)"). play()
// refuses an invalid description (an empty handle, counted in voicesRejected); check it here first.
Result<void> validate(const Voice3D& voice);

} // namespace segue
