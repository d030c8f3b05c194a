// Curve: points joined by shaped segments, evaluated in closed form (segue/core/mix/Curve.h).
#include "segue/core/mix/Curve.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

namespace segue::mix {

namespace {

constexpr double kMaxBase = 1e6;

bool usesBase(CurveShape shape) {
    return shape == CurveShape::Exponential || shape == CurveShape::Logarithmic;
}

// The shortest of %.15g .. %.17g that reads back as `x` (0.7, not 0.69999999999999996).
std::string number(double x) {
    char text[32];
    for (int digits = 15; digits <= 17; ++digits) {
        std::snprintf(text, sizeof text, "%.*g", digits, x);
        if (!std::isfinite(x) || std::strtod(text, nullptr) == x) break;
    }
    return text;
}

Error pointError(size_t index, const std::string& what) {
    return makeError(ErrorCode::InvalidArgument, "curve: point " + std::to_string(index) + ": " + what);
}

} // namespace

const char* toString(CurveShape shape) noexcept {
    switch (shape) {
    case CurveShape::Linear:
        return "linear";
    case CurveShape::SCurve:
        return "s_curve";
    case CurveShape::Exponential:
        return "exponential";
    case CurveShape::Logarithmic:
        return "logarithmic";
    case CurveShape::Constant:
        return "constant";
    }
    return "linear";
}

double curveShapeValue(CurveShape shape, double t, double base) noexcept {
    if (!(t > 0.0)) return 0.0; // NaN too
    if (t >= 1.0) return 1.0;
    switch (shape) {
    case CurveShape::Linear:
        return t;
    case CurveShape::SCurve:
        return (1.0 - std::cos(std::numbers::pi * t)) / 2.0;
    case CurveShape::Exponential:
        return std::expm1(t * std::log(base)) / (base - 1.0);
    case CurveShape::Logarithmic:
        return std::log1p((base - 1.0) * t) / std::log(base);
    case CurveShape::Constant:
        return 0.0;
    }
    return t;
}

Result<Curve> Curve::make(std::vector<CurvePoint> points) {
    if (points.empty())
        return makeError(ErrorCode::InvalidArgument, "curve: expected at least one point, found none");
    for (size_t i = 0; i < points.size(); ++i) {
        const CurvePoint& p = points[i];
        if (!std::isfinite(p.x)) return pointError(i, "expected a finite x, found " + number(p.x));
        if (!std::isfinite(p.y)) return pointError(i, "expected a finite y, found " + number(p.y));
        if (i > 0 && !(p.x > points[i - 1].x))
            return pointError(i, "x " + number(p.x) + " is not after point " + std::to_string(i - 1) +
                                     "'s x " + number(points[i - 1].x) +
                                     " (points must be sorted by x, each x once)");
        if (usesBase(p.shape) && !(p.base > 1.0 && p.base <= kMaxBase))
            return pointError(i, std::string("expected a base in (1, 1e6] for the ") + toString(p.shape) +
                                     " segment, found " + number(p.base));
    }
    return Curve(std::move(points));
}

double Curve::evaluate(double x) const noexcept {
    const CurvePoint& first = m_points.front();
    const CurvePoint& last = m_points.back();
    if (!(x > first.x)) return first.y; // below, at the first point, or NaN
    if (x >= last.x) return last.y;
    // The segment [i, i + 1] with x_i <= x < x_{i+1}.
    const auto next = std::upper_bound(m_points.begin(), m_points.end(), x,
                                       [](double v, const CurvePoint& p) { return v < p.x; });
    const CurvePoint& a = *(next - 1);
    const CurvePoint& b = *next;
    const double t = (x - a.x) / (b.x - a.x);
    return a.y + (b.y - a.y) * curveShapeValue(a.shape, t, a.base);
}

} // namespace segue::mix
