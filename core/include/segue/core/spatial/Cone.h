#pragma once
// Directivity cones, with OpenAL 1.1 semantics. The angle is the one between the emitter's direction and
// the vector from the emitter to the listener. Inside innerAngle/2 the gain is 1, beyond outerAngle/2 it
// is outerGain, and in between it moves linearly in angle. The same interpolation weight drives the
// outer low-pass (docs/spatial.md): outerLowpassHz applies fully outside the outer cone.

#include "Vec3.h"

#include "segue/core/Error.h"

namespace segue::spatial {

struct Cone {
    double innerAngleDeg = 360.0; // full angle of the cone of full gain, 0..360
    double outerAngleDeg = 360.0; // full angle, innerAngleDeg..360
    double outerGain = 0.0;       // linear gain outside the outer cone, 0..1
};

// [any] How far outside the inner cone the listener is: 0 inside the inner cone, 1 outside the outer
// one, linear in angle between. A zero direction means an omnidirectional emitter (0).
double coneOutside(const Cone& cone, const Vec3& emitterDirection, const Vec3& emitterToListener) noexcept;
// [any] The cone's gain: 1 + coneOutside * (outerGain - 1).
double coneGain(const Cone& cone, const Vec3& emitterDirection, const Vec3& emitterToListener) noexcept;

Result<void> validate(const Cone& cone);

} // namespace segue::spatial
