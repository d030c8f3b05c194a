// Distance models against the OpenAL 1.1 formulas, written out again here, at 20 distances each.
#include "segue/core/spatial/Attenuation.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace segue::spatial;

namespace {
// The specification's formulas, term by term (REFERENCE: OpenAL 1.1, section 3.4).
double reference(DistanceModel model, double d, double r, double m, double k) {
    const bool clamped = model == DistanceModel::InverseClamped || model == DistanceModel::LinearClamped ||
                         model == DistanceModel::ExponentClamped;
    if (clamped) d = std::max(d, r), d = std::min(d, m);
    double g = 1.0;
    if (model == DistanceModel::Inverse || model == DistanceModel::InverseClamped) g = r / (r + k * (d - r));
    if (model == DistanceModel::Linear || model == DistanceModel::LinearClamped)
        g = 1.0 - k * (d - r) / (m - r);
    if (model == DistanceModel::Exponent || model == DistanceModel::ExponentClamped) g = std::pow(d / r, -k);
    return std::min(1.0, std::max(0.0, g));
}
} // namespace

TEST_CASE("Distance models match the OpenAL 1.1 formulas at 20 distances", "[spatial]") {
    const DistanceModel models[] = {DistanceModel::Inverse,  DistanceModel::InverseClamped,
                                    DistanceModel::Linear,   DistanceModel::LinearClamped,
                                    DistanceModel::Exponent, DistanceModel::ExponentClamped};
    const DistanceParams sets[] = {{1.0, 100.0, 1.0}, {2.5, 40.0, 0.5}, {0.5, 20.0, 2.0}};
    for (const DistanceModel model : models)
        for (const DistanceParams& p : sets)
            for (int i = 0; i < 20; ++i) {
                const double d = 0.25 + 6.0 * i; // inside r, between, beyond m
                INFO(toString(model) << " r " << p.referenceDistance << " m " << p.maxDistance << " k "
                                     << p.rolloff << " d " << d);
                CHECK(std::fabs(distanceGain(model, d, p) -
                                reference(model, d, p.referenceDistance, p.maxDistance, p.rolloff)) < 1e-12);
            }
}

TEST_CASE("Distance models: fixed points and edge cases", "[spatial]") {
    const DistanceParams p{2.0, 50.0, 1.0};
    for (const DistanceModel model :
         {DistanceModel::Inverse, DistanceModel::InverseClamped, DistanceModel::Linear,
          DistanceModel::LinearClamped, DistanceModel::Exponent, DistanceModel::ExponentClamped})
        CHECK(distanceGain(model, 2.0, p) == 1.0);                // exactly 1 at the reference distance
    CHECK(distanceGain(DistanceModel::Inverse, 4.0, p) == 0.5);   // r / (r + (4 - r))
    CHECK(distanceGain(DistanceModel::Exponent, 8.0, p) == 0.25); // (8 / 2)^-1
    CHECK(distanceGain(DistanceModel::LinearClamped, 1000.0, p) == 0.0); // beyond m
    CHECK(distanceGain(DistanceModel::InverseClamped, 1000.0, p) == 2.0 / 50.0);
    CHECK(distanceGain(DistanceModel::InverseClamped, 0.1, p) == 1.0); // inside r: never louder
    CHECK(distanceGain(DistanceModel::None, 1e9, p) == 1.0);
    CHECK(distanceGain(DistanceModel::Inverse, std::nan(""), p) == 1.0); // NaN reads as 0 m: clamped to 1
    CHECK(distanceGain(DistanceModel::Inverse, 10.0, {2.0, 50.0, 0.0}) == 1.0); // rolloff 0: no attenuation

    CHECK(validate(p).ok());
    CHECK(!validate({0.0, 10.0, 1.0}).ok());
    CHECK(!validate({2.0, 1.0, 1.0}).ok());
    CHECK(!validate({1.0, 10.0, -1.0}).ok());
    CHECK(validate({1.0, 10.0, -1.0}).error().message == "rolloff: expected a finite factor >= 0");

    DistanceModel parsed{};
    REQUIRE(parseDistanceModel("exponent_clamped", parsed));
    CHECK(parsed == DistanceModel::ExponentClamped);
    CHECK(!parseDistanceModel("inverse-clamped", parsed));
}
