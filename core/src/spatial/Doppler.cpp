#include "segue/core/spatial/Doppler.h"

#include <algorithm>
#include <cmath>

namespace segue::spatial {

double openAlDopplerFactor(const Vec3& listenerPosition, const Vec3& listenerVelocity,
                           const Vec3& sourcePosition, const Vec3& sourceVelocity, double dopplerFactor,
                           double speedOfSound) noexcept {
    if (dopplerFactor <= 0.0) return 1.0;
    const Vec3 sl = listenerPosition - sourcePosition;
    const double distance = length(sl);
    if (distance == 0.0) return 1.0;
    const double limit = speedOfSound / dopplerFactor;
    // "Clamped below c / DF": the largest value a speed along SL may take.
    const double vls = std::min(dot(sl, listenerVelocity) / distance, std::nextafter(limit, 0.0));
    const double vss = std::min(dot(sl, sourceVelocity) / distance, std::nextafter(limit, 0.0));
    return (speedOfSound - dopplerFactor * vls) / (speedOfSound - dopplerFactor * vss);
}

double emissionTimeConstantVelocity(const Vec3& listener, const Vec3& p0, const Vec3& v, double t,
                                    double c) noexcept {
    // (t - te)^2 c^2 = |L - p0 - v te|^2. With u = t - te >= 0 and w = L - p0 - v t (the offset from where
    // the source is at t): |w + v u|^2 = c^2 u^2, i.e. (c^2 - |v|^2) u^2 - 2 (w.v) u - |w|^2 = 0.
    const Vec3 w = listener - p0 - v * t;
    const double a = c * c - dot(v, v), b = -2.0 * dot(w, v), q = -dot(w, w);
    // The positive root, in the form that does not cancel.
    const double disc = std::sqrt(std::max(0.0, b * b - 4.0 * a * q));
    const double u = b <= 0.0 ? (-b + disc) / (2.0 * a) : (-2.0 * q) / (b + disc);
    return t - u;
}

} // namespace segue::spatial
