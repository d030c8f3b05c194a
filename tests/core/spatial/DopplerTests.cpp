// Doppler: OpenAL's stepped factor, and the propagation-delay model's emission time against its defining
// equation and against the analytic pitch of a constant-velocity fly-by.
#include "segue/core/spatial/Doppler.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace segue::spatial;

TEST_CASE("OpenAL doppler factor: approaching and receding sources", "[spatial]") {
    const double c = kSpeedOfSoundMetresPerSecond;
    // A source 10 m in front, coming at 20 m/s: f'/f = c / (c - 20).
    CHECK(std::fabs(openAlDopplerFactor({}, {}, {0, 0, -10}, {0, 0, 20}) - c / (c - 20.0)) < 1e-12);
    CHECK(std::fabs(openAlDopplerFactor({}, {}, {0, 0, -10}, {0, 0, -20}) - c / (c + 20.0)) < 1e-12);
    // A listener moving towards a source at rest: (c + 15) / c.
    CHECK(std::fabs(openAlDopplerFactor({}, {0, 0, -15}, {0, 0, -10}, {}) - (c + 15.0) / c) < 1e-12);
    // Doppler factor 0 and crossing velocities give exactly 1.
    CHECK(openAlDopplerFactor({}, {}, {0, 0, -10}, {0, 0, 20}, 0.0) == 1.0);
    CHECK(openAlDopplerFactor({}, {}, {0, 0, -10}, {20, 0, 0}) == 1.0);
    // Double the factor, double the effect on the velocities.
    CHECK(std::fabs(openAlDopplerFactor({}, {}, {0, 0, -10}, {0, 0, 20}, 2.0) - c / (c - 40.0)) < 1e-12);
}

TEST_CASE("Emission time of a constant-velocity fly-by solves the delay equation", "[spatial]") {
    const double c = kSpeedOfSoundMetresPerSecond;
    const Vec3 listener{0.0, 0.0, 0.0};
    const Vec3 p0{-100.0, 0.0, -5.0}; // passes 5 m in front, along +X, at 40 m/s
    const Vec3 v{40.0, 0.0, 0.0};
    for (int i = 0; i <= 500; ++i) {
        const double t = 0.01 * i; // every 10 ms over 5 s
        const double te = emissionTimeConstantVelocity(listener, p0, v, t);
        const double distance = length(listener - (p0 + v * te));
        CHECK(te <= t);
        CHECK(std::fabs((t - te) * c - distance) < 1e-9); // the sound travelled exactly that far
        // The pitch heard, dte/dt, against the classic formula c / (c - v_r), v_r the source's speed
        // towards the listener at emission.
        const double h = 1e-6;
        const double pitch = (emissionTimeConstantVelocity(listener, p0, v, t + h) -
                              emissionTimeConstantVelocity(listener, p0, v, t - h)) /
                             (2.0 * h);
        const Vec3 towards = normalized(listener - (p0 + v * te));
        const double analytic = c / (c - dot(v, towards));
        const double cents = 1200.0 * std::log2(pitch / analytic);
        CHECK(std::fabs(cents) < 0.1);
    }
}
