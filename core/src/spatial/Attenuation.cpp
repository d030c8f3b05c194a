#include "segue/core/spatial/Attenuation.h"

#include <algorithm>
#include <cmath>

namespace segue::spatial {

double distanceGain(DistanceModel model, double distance, const DistanceParams& p) noexcept {
    const double r = p.referenceDistance, m = p.maxDistance, k = p.rolloff;
    double d = std::isnan(distance) ? 0.0 : std::max(0.0, distance);
    double gain = 1.0;
    switch (model) {
    case DistanceModel::None:
        return 1.0;
    case DistanceModel::InverseClamped:
        d = std::clamp(d, r, std::max(r, m));
        [[fallthrough]];
    case DistanceModel::Inverse: {
        const double denominator = r + k * (d - r);
        gain = denominator > 0.0 ? r / denominator : 1.0; // OpenAL: a zero denominator leaves the gain alone
        break;
    }
    case DistanceModel::LinearClamped:
        d = std::clamp(d, r, std::max(r, m));
        [[fallthrough]];
    case DistanceModel::Linear:
        gain = m > r ? 1.0 - k * (d - r) / (m - r) : (d <= r ? 1.0 : 0.0);
        break;
    case DistanceModel::ExponentClamped:
        d = std::clamp(d, r, std::max(r, m));
        [[fallthrough]];
    case DistanceModel::Exponent:
        gain = d > 0.0 ? std::pow(d / r, -k) : 1.0;
        break;
    }
    return std::clamp(gain, 0.0, 1.0);
}

Result<void> validate(const DistanceParams& p) {
    if (!(std::isfinite(p.referenceDistance) && p.referenceDistance > 0.0))
        return makeError(ErrorCode::InvalidArgument, "reference_distance: expected a finite distance > 0 m");
    if (!(std::isfinite(p.maxDistance) && p.maxDistance >= p.referenceDistance))
        return makeError(ErrorCode::InvalidArgument,
                         "max_distance: expected a finite distance >= reference_distance");
    if (!(std::isfinite(p.rolloff) && p.rolloff >= 0.0))
        return makeError(ErrorCode::InvalidArgument, "rolloff: expected a finite factor >= 0");
    return {};
}

namespace {
struct ModelName {
    DistanceModel model;
    const char* name;
};
constexpr ModelName kModelNames[] = {
    {DistanceModel::None, "none"},
    {DistanceModel::Inverse, "inverse"},
    {DistanceModel::InverseClamped, "inverse_clamped"},
    {DistanceModel::Linear, "linear"},
    {DistanceModel::LinearClamped, "linear_clamped"},
    {DistanceModel::Exponent, "exponent"},
    {DistanceModel::ExponentClamped, "exponent_clamped"},
};
} // namespace

const char* toString(DistanceModel model) noexcept {
    for (const ModelName& n : kModelNames)
        if (n.model == model) return n.name;
    return "unknown";
}

bool parseDistanceModel(const std::string& name, DistanceModel& out) noexcept {
    for (const ModelName& n : kModelNames)
        if (name == n.name) {
            out = n.model;
            return true;
        }
    return false;
}

} // namespace segue::spatial
