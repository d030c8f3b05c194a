#include "segue/core/spatial/Cone.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segue::spatial {

double coneOutside(const Cone& cone, const Vec3& emitterDirection, const Vec3& emitterToListener) noexcept {
    const double a = length(emitterDirection), b = length(emitterToListener);
    if (a == 0.0 || b == 0.0) return 0.0;
    const double cosine = std::clamp(dot(emitterDirection, emitterToListener) / (a * b), -1.0, 1.0);
    const double angleDeg = std::acos(cosine) * 180.0 / std::numbers::pi; // 0..180
    const double inner = cone.innerAngleDeg / 2.0, outer = cone.outerAngleDeg / 2.0;
    if (angleDeg <= inner) return 0.0;
    if (angleDeg >= outer) return 1.0;
    return (angleDeg - inner) / (outer - inner);
}

double coneGain(const Cone& cone, const Vec3& emitterDirection, const Vec3& emitterToListener) noexcept {
    return 1.0 + coneOutside(cone, emitterDirection, emitterToListener) * (cone.outerGain - 1.0);
}

Result<void> validate(const Cone& cone) {
    if (!(cone.innerAngleDeg >= 0.0 && cone.innerAngleDeg <= 360.0))
        return makeError(ErrorCode::InvalidArgument, "inner_angle_deg: expected 0..360");
    if (!(cone.outerAngleDeg >= cone.innerAngleDeg && cone.outerAngleDeg <= 360.0))
        return makeError(ErrorCode::InvalidArgument, "outer_angle_deg: expected inner_angle_deg..360");
    if (!(cone.outerGain >= 0.0 && cone.outerGain <= 1.0))
        return makeError(ErrorCode::InvalidArgument, "outer_gain: expected 0..1 (linear)");
    return {};
}

} // namespace segue::spatial
