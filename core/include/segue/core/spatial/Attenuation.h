#pragma once
// Distance attenuation: the OpenAL 1.1 distance models with their exact formulas (docs/spatial.md).
//
// d is the emitter-listener distance, r the reference distance, m the max distance, k the rolloff
// factor (all in metres but k):
//   inverse    r / (r + k (d - r))
//   linear     1 - k (d - r) / (m - r)
//   exponent   (d / r)^(-k)
// The clamped forms first clamp d to [r, m] (so nothing gets louder inside r or quieter beyond m). Every
// gain is then clamped to [0, 1]. With DistanceModel::None the gain is 1 at any distance.

#include "segue/core/Error.h"

#include <cstdint>
#include <string>

namespace segue::spatial {

enum class DistanceModel : uint8_t {
    None,
    Inverse,
    InverseClamped, // OpenAL's default
    Linear,
    LinearClamped,
    Exponent,
    ExponentClamped,
};

struct DistanceParams {
    double referenceDistance = 1.0; // r > 0: where the gain is 1
    double maxDistance = 100.0;     // m >= r
    double rolloff = 1.0;           // k >= 0
};

// [any] The gain at distance `distance` (>= 0; NaN reads as 0).
double distanceGain(DistanceModel model, double distance, const DistanceParams& params) noexcept;

// [any] Checks a parameter set (finite, r > 0, m >= r, k >= 0); the message names the field.
Result<void> validate(const DistanceParams& params);

// [any] Stable names ("inverse_clamped", ...) and their inverse.
const char* toString(DistanceModel model) noexcept;
bool parseDistanceModel(const std::string& name, DistanceModel& out) noexcept;

} // namespace segue::spatial
