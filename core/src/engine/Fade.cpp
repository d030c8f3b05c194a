#include "segue/core/Types.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace segue {

double fadeGain(FadeCurve curve, double x) noexcept {
    x = std::clamp(x, 0.0, 1.0);
    switch (curve) {
    case FadeCurve::Linear: return x;
    case FadeCurve::EqualPower: return std::sin(x * std::numbers::pi / 2.0);
    case FadeCurve::SCurve: return 0.5 - 0.5 * std::cos(x * std::numbers::pi);
    case FadeCurve::Exponential: return x <= 0.0 ? 0.0 : std::pow(10.0, -80.0 * (1.0 - x) / 20.0);
    }
    return x;
}

} // namespace segue
