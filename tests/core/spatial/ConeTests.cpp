// Directivity cones with OpenAL semantics at 10 angles.
#include "segue/core/spatial/Cone.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace segue::spatial;

TEST_CASE("Cone gains at 10 angles follow the OpenAL rule", "[spatial]") {
    const Cone cone{60.0, 180.0, 0.25}; // full gain within 30 degrees, 0.25 beyond 90
    const Vec3 forward{0.0, 0.0, -1.0};
    for (int i = 0; i < 10; ++i) {
        const double angleDeg = 20.0 * i; // 0 .. 180
        const double a = angleDeg * std::numbers::pi / 180.0;
        const Vec3 toListener{std::sin(a) * 3.0, 0.0, -std::cos(a) * 3.0}; // 3 m away, at that angle
        double expected = 1.0;
        if (angleDeg >= 90.0)
            expected = 0.25;
        else if (angleDeg > 30.0)
            expected = 1.0 + (angleDeg - 30.0) / 60.0 * (0.25 - 1.0);
        INFO("angle " << angleDeg);
        CHECK(std::fabs(coneGain(cone, forward, toListener) - expected) < 1e-9);
    }
    CHECK(coneGain(cone, Vec3{}, {1.0, 0.0, 0.0}) == 1.0);     // no direction: omnidirectional
    CHECK(coneGain(Cone{}, forward, {0.0, 0.0, 5.0}) == 1.0);  // the default cone is a sphere
    CHECK(coneOutside(cone, forward, {0.0, 0.0, 2.0}) == 1.0); // straight behind
    CHECK(validate(cone).ok());
    CHECK(!validate(Cone{90.0, 60.0, 0.5}).ok());
    CHECK(!validate(Cone{90.0, 120.0, 1.5}).ok());
}
