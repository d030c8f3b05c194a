// Curve (core/src/mix/Curve.cpp): every shape against its formula at 100 points, multi-segment curves,
// clamping, and bad points refused with the point named.
#include "segue/core/mix/Curve.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

using namespace segue;
using namespace segue::mix;

namespace {

// The documented formulas, written again independently (long double, other but equal expressions).
long double reference(CurveShape shape, long double t, long double b) {
    const long double pi = 3.141592653589793238462643383279502884L;
    switch (shape) {
    case CurveShape::Linear:
        return t;
    case CurveShape::SCurve:
        return std::sin(pi * t / 2) * std::sin(pi * t / 2); // = (1 - cos(pi t)) / 2
    case CurveShape::Exponential:
        return (std::pow(b, t) - 1) / (b - 1);
    case CurveShape::Logarithmic:
        return std::log(1 + (b - 1) * t) / std::log(b);
    case CurveShape::Constant:
        return t < 1 ? 0 : 1;
    }
    return t;
}

Curve twoPoints(double x0, double y0, double x1, double y1, CurveShape shape, double base = 3.0) {
    auto curve = Curve::make({{x0, y0, shape, base}, {x1, y1}});
    REQUIRE(curve.ok());
    return *curve;
}

} // namespace

TEST_CASE("curve: every shape matches its formula at 100 points", "[mix][curve]") {
    struct Case {
        CurveShape shape;
        double base;
    };
    const Case cases[] = {
        {CurveShape::Linear, 3},         {CurveShape::SCurve, 3},        {CurveShape::Exponential, 3},
        {CurveShape::Exponential, 1.41}, {CurveShape::Exponential, 100}, {CurveShape::Logarithmic, 3},
        {CurveShape::Logarithmic, 1.41}, {CurveShape::Logarithmic, 100}, {CurveShape::Constant, 3}};
    for (const Case& c : cases) {
        // A falling segment over an offset range: -2 .. 3 maps 6 .. -60 (dB, say).
        const double x0 = -2.0, x1 = 3.0, y0 = 6.0, y1 = -60.0;
        const Curve curve = twoPoints(x0, y0, x1, y1, c.shape, c.base);
        double worst = 0.0;
        for (int k = 0; k < 100; ++k) {
            const long double t = (long double)k / 99;
            const double x = x0 + double(t) * (x1 - x0);
            const long double tx = ((long double)x - x0) / (x1 - x0); // t as the curve sees x
            const long double expected = y0 + (long double)(y1 - y0) * reference(c.shape, tx, c.base);
            worst = std::max(worst, double(std::fabs((long double)curve.evaluate(x) - expected)));
            CHECK(curveShapeValue(c.shape, double(tx), c.base) ==
                  Approx(double(reference(c.shape, tx, c.base))).margin(1e-15));
        }
        INFO(toString(c.shape) << " base " << c.base << ": worst error " << worst);
        CHECK(worst < 1e-12);            // of a 66-unit range: double rounding only
        CHECK(curve.evaluate(x0) == y0); // through its points, exactly
        CHECK(curve.evaluate(x1) == y1);
    }
    // The shapes bend the way their names say (a rising 0..1 segment at t = 0.25).
    CHECK(curveShapeValue(CurveShape::Exponential, 0.25) < 0.25);
    CHECK(curveShapeValue(CurveShape::Logarithmic, 0.25) > 0.25);
    CHECK(curveShapeValue(CurveShape::SCurve, 0.25) < 0.25);
    CHECK(curveShapeValue(CurveShape::SCurve, 0.75) > 0.75);
    // Logarithmic is the inverse of Exponential with the same base.
    for (double t : {0.1, 0.5, 0.9})
        CHECK(curveShapeValue(CurveShape::Logarithmic, curveShapeValue(CurveShape::Exponential, t, 7), 7) ==
              Approx(t).epsilon(1e-14));
}

TEST_CASE("curve: each segment has the shape of the point it starts at, and outside, the ends hold",
          "[mix][curve]") {
    auto made = Curve::make({{0.0, -80.0, CurveShape::Logarithmic},
                             {0.25, -20.0, CurveShape::SCurve},
                             {0.5, -6.0, CurveShape::Constant},
                             {0.75, -3.0, CurveShape::Exponential, 10.0},
                             {1.0, 0.0}});
    REQUIRE(made.ok());
    const Curve& c = *made;
    CHECK(c.evaluate(0.125) ==
          Approx(-80.0 + 60.0 * std::log(2.0) / std::log(3.0)).epsilon(1e-14)); // t = 1/2
    CHECK(c.evaluate(0.375) == Approx(-13.0).epsilon(1e-14));                   // s(1/2) = 1/2
    CHECK(c.evaluate(0.6) == -6.0);                                             // held
    CHECK(c.evaluate(0.749999) == -6.0);
    CHECK(c.evaluate(0.75) == -3.0); // the next point takes over on its x
    CHECK(c.evaluate(0.875) == Approx(-3.0 + 3.0 * (std::sqrt(10.0) - 1.0) / 9.0).epsilon(1e-14));
    for (const CurvePoint& p : c.points())
        CHECK(c.evaluate(p.x) == p.y);
    CHECK(c.evaluate(-5.0) == -80.0);
    CHECK(c.evaluate(7.0) == 0.0);
    CHECK(c.evaluate(std::numeric_limits<double>::quiet_NaN()) == -80.0);
    CHECK(c.evaluate(-std::numeric_limits<double>::infinity()) == -80.0);
    CHECK(c.evaluate(std::numeric_limits<double>::infinity()) == 0.0);
    auto single = Curve::make({{0.3, 4.0}});
    REQUIRE(single.ok());
    CHECK(single->evaluate(-1.0) == 4.0);
    CHECK(single->evaluate(9.0) == 4.0);
    CHECK(Curve().evaluate(0.5) == 0.0);
}

TEST_CASE("curve: unsorted, repeated, NaN and infinite points and bad bases are refused by name",
          "[mix][curve]") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    auto error = [](std::vector<CurvePoint> points) {
        auto curve = Curve::make(std::move(points));
        REQUIRE_FALSE(curve.ok());
        CHECK(curve.error().code == ErrorCode::InvalidArgument);
        return curve.error().message;
    };
    CHECK(error({}) == "curve: expected at least one point, found none");
    CHECK(error({{0, 0}, {0.7, 1}, {0.5, 2}}) ==
          "curve: point 2: x 0.5 is not after point 1's x 0.7 (points must be sorted by x, each x once)");
    CHECK(error({{0, 0}, {0, 1}}) ==
          "curve: point 1: x 0 is not after point 0's x 0 (points must be sorted by x, each x once)");
    CHECK(error({{0, 0}, {nan, 1}}) == "curve: point 1: expected a finite x, found nan");
    CHECK(error({{0, inf}}) == "curve: point 0: expected a finite y, found inf");
    CHECK(error({{0, 0, CurveShape::Exponential, 1.0}, {1, 1}}) ==
          "curve: point 0: expected a base in (1, 1e6] for the exponential segment, found 1");
    CHECK(error({{0, 0, CurveShape::Logarithmic, nan}, {1, 1}}) ==
          "curve: point 0: expected a base in (1, 1e6] for the logarithmic segment, found nan");
    // A base is only read on the segments that use one.
    CHECK(Curve::make({{0, 0, CurveShape::Linear, nan}, {1, 1}}).ok());
}
