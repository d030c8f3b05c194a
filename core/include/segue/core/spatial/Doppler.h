#pragma once
// Doppler. Two models:
//  - OpenAL 1.1's pitch factor, computed from the velocities at one instant (what OpenAL, FMOD and
//    Wwise apply, stepped once per update): with SL = listener - source, vls = dot(SL, v_listener) / |SL|,
//    vss = dot(SL, v_source) / |SL|, each clamped below c / DF,  f'/f = (c - DF vls) / (c - DF vss).
//  - Propagation delay (what Segue renders): the listener hears the source as it was when the sound
//    left it, at emission time te with t - te = |x_listener(t) - x_source(te)| / c. The pitch is then
//    d te / d t, exact for any motion, and the sound arrives late by the travel time. With doppler
//    factor DF the delay is scaled by DF (0: no delay and no pitch change, bit-identical to no doppler).

#include "Vec3.h"

namespace segue::spatial {

constexpr double kSpeedOfSoundMetresPerSecond = 343.3; // OpenAL's default

// [any] OpenAL 1.1's doppler pitch factor (1 when DF is 0 or the two coincide).
double openAlDopplerFactor(const Vec3& listenerPosition, const Vec3& listenerVelocity,
                           const Vec3& sourcePosition, const Vec3& sourceVelocity, double dopplerFactor = 1.0,
                           double speedOfSound = kSpeedOfSoundMetresPerSecond) noexcept;

// [any] For a source moving at constant velocity (position p0 + v t) and a listener at rest at the
// origin-relative position `listener`: the emission time of the sound heard at time t (seconds), the
// root of t - te = |listener - p(te)| / c with te <= t. Closed form (a quadratic); requires |v| < c.
double emissionTimeConstantVelocity(const Vec3& listener, const Vec3& p0, const Vec3& v, double t,
                                    double speedOfSound = kSpeedOfSoundMetresPerSecond) noexcept;

} // namespace segue::spatial
