#pragma once
// Vec3: a position, velocity or direction in Segue's 3D space, in metres (and metres per second).
//
// The coordinate system is OpenAL's: right-handed, +X right, +Y up, -Z forward (a listener with the
// default orientation looks down -Z). Azimuths (SpeakerLayout) are measured in the horizontal plane
// from straight ahead, positive to the left (counter-clockwise seen from above), in radians.

#include <cmath>

namespace segue::spatial {

struct Vec3 {
    double x = 0.0, y = 0.0, z = 0.0;

    constexpr Vec3 operator+(const Vec3& o) const noexcept { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3 operator-(const Vec3& o) const noexcept { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3 operator*(double s) const noexcept { return {x * s, y * s, z * s}; }
    constexpr bool operator==(const Vec3&) const noexcept = default;
};

constexpr double dot(const Vec3& a, const Vec3& b) noexcept {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& v) noexcept {
    return std::sqrt(dot(v, v));
}
// The unit vector along v, or {0, 0, 0} for a zero vector.
inline Vec3 normalized(const Vec3& v) noexcept {
    const double n = length(v);
    return n > 0.0 ? v * (1.0 / n) : Vec3{};
}

} // namespace segue::spatial
