#pragma once
// Curve: how a game parameter drives a target (issue 14, docs/parameters.md): points (x, y) with x strictly
// increasing, each point carrying the shape of the segment that starts at it, as in Wwise's RTPC curves and
// FMOD's automation curves. Evaluated in double, in closed form, the same value for the same x on every
// thread and every run (no state, no table).
//
// On the segment from point i to point i + 1, with t = (x - x_i) / (x_{i+1} - x_i) in [0, 1]:
//
//   y = y_i + (y_{i+1} - y_i) * s(t)
//
//   Linear       s(t) = t
//   SCurve       s(t) = (1 - cos(pi t)) / 2          slow at both ends (a raised cosine)
//   Exponential  s(t) = (b^t - 1) / (b - 1)          slow start, fast end (b = the point's base, default 3)
//   Logarithmic  s(t) = log_b(1 + (b - 1) t)         fast start, slow end: the inverse of Exponential
//   Constant     s(t) = 0 for t < 1                  holds y_i up to the next point, which then takes over
//
// Every s has s(0) = 0 and s(1) = 1, so the curve is continuous (Constant aside) and passes through its
// points. Below the first point the curve is the first point's y, above the last the last's; a single
// point is a constant; a NaN x gives the first point's y (a bad game value never becomes a bad gain).
//
// Threads: [any]. A Curve is an immutable value once made (make() checks it); evaluate() is noexcept, does
// not allocate, and may run on the audio thread.
#include "segue/core/Error.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace segue::mix {

enum class CurveShape : uint8_t { Linear, SCurve, Exponential, Logarithmic, Constant };

// "linear", "s_curve", "exponential", "logarithmic", "constant" (the scene format's names).
const char* toString(CurveShape shape) noexcept;

struct CurvePoint {
    double x = 0.0;
    double y = 0.0;
    CurveShape shape = CurveShape::Linear; // of the segment from this point to the next (unused on the last)
    double base = 3.0;                     // Exponential and Logarithmic: b, in (1, 1e6]
};

// [any] s(t) of `shape` with base `base`, t clamped to [0, 1].
double curveShapeValue(CurveShape shape, double t, double base = 3.0) noexcept;

class Curve {
public:
    Curve() = default; // one point (0, 0): the constant 0

    // [any] Checks the points: at least one; x and y finite; x strictly increasing; a base in (1, 1e6] on
    // exponential and logarithmic segments. The error names the point ("curve: point 2: x 0.5 is not after
    // point 1's x 0.7"); InvalidArgument.
    static Result<Curve> make(std::vector<CurvePoint> points);

    // [any] The curve at `x` (clamped to the first and last points' y outside them).
    double evaluate(double x) const noexcept;

    const std::vector<CurvePoint>& points() const noexcept { return m_points; }
    double minX() const noexcept { return m_points.front().x; }
    double maxX() const noexcept { return m_points.back().x; }

private:
    explicit Curve(std::vector<CurvePoint> points) : m_points(std::move(points)) {}
    std::vector<CurvePoint> m_points{CurvePoint{}};
};

} // namespace segue::mix
