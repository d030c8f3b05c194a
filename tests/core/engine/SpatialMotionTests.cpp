// The 3D room's pure parts (core/src/engine/SpatialMotion.cpp, SpatialGeometry.cpp) against independent
// formulas: a path's pieces, the emission time on them, and the gains of every output layout.
#include "engine/SpatialState.h"

#include "segue/core/spatial/Doppler.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <vector>

using namespace segue;
using namespace segue::detail;
using spatial::Vec3;

namespace {

constexpr double kRate = 48000.0;
constexpr double kC = spatial::kSpeedOfSoundMetresPerSecond;

// The emission time (seconds) of the sound heard at t by a listener at L from a path `at`, by bisection on
// (t - te) c - |L - at(te)|, which falls as te grows when the path is slower than sound.
template <class Path> double bisectEmission(const Path& at, const Vec3& listener, double t) {
    double lo = t - 10.0, hi = t;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        const double h = (t - mid) * kC - length(listener - at(mid));
        (h > 0.0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

} // namespace

TEST_CASE("The emission time on one straight piece is the closed form of Doppler.h", "[engine][spatial]") {
    MotionTrack track;
    const Vec3 p0{-100.0, 0.0, -5.0}, v{40.0, 0.0, 0.0}, listener{0.0, 1.5, 0.0};
    track.reset(0, p0, v, {});
    double worst = 0.0;
    for (int k = 0; k < 50; ++k) {
        const int64_t frame = int64_t(k) * 4801;
        const double t = double(frame) / kRate;
        const Emission e = track.emission(frame, listener, kC, kRate);
        const double expected = spatial::emissionTimeConstantVelocity(listener, p0, v, t);
        worst = std::max(worst, std::fabs((t - e.delaySeconds) - expected));
        // The delay equation itself holds: the sound travelled c x delay from where the source was.
        REQUIRE(e.delaySeconds * kC == Approx(length(listener - e.position)).epsilon(1e-12));
    }
    INFO("worst emission-time error " << worst << " s");
    REQUIRE(worst < 1e-9);
}

TEST_CASE("An update with the velocity that leads to it adds one piece, positions alone a straight move",
          "[engine][spatial]") {
    MotionTrack track;
    track.reset(0, {0.0, 0.0, 0.0}, {2.0, 0.0, 0.0}, {});
    // At 4800 frames (0.1 s) the path is at x = 0.2; an update that agrees adds one piece, no blend.
    track.update(4800, {0.2, 0.0, 0.0}, {0.0, 0.0, 3.0}, {}, kRate);
    REQUIRE(track.pieces() == 2);
    const Vec3 later = track.positionAt(4800 + 480, kRate);
    REQUIRE(later.x == Approx(0.2));
    REQUIRE(later.z == Approx(0.03));

    // Positions only (velocity 0): from where the path is at the update to the new position, over the frames
    // since the previous update (2400), then still.
    track.update(7200, {1.0, 0.0, 0.0}, {}, {}, kRate);
    REQUIRE(track.pieces() == 4);
    const Vec3 before = track.positionAt(7199, kRate), at = track.positionAt(7200, kRate);
    REQUIRE(length(at - before) < 1e-4);    // continuous: no jump at the update (3 m/s moves 6e-5 m a frame)
    const Vec3 start{0.2, 0.0, 0.03 * 5.0}; // where the old path was at 7200 (z: 0.15 m after 0.05 s)
    const Vec3 middle = track.positionAt(7200 + 1200, kRate);
    REQUIRE(middle.x == Approx(0.5 * (start.x + 1.0)));
    REQUIRE(middle.z == Approx(0.5 * start.z));
    const Vec3 end = track.positionAt(7200 + 2400, kRate), after = track.positionAt(20000, kRate);
    REQUIRE(end.x == Approx(1.0));
    REQUIRE(after.x == Approx(1.0));
    REQUIRE(after.z == Approx(0.0).margin(1e-12));

    // A second update at the same frame replaces the first; one before the blend ends cuts it.
    track.update(8000, {2.0, 0.0, 0.0}, {}, {}, kRate);
    track.update(8000, {3.0, 0.0, 0.0}, {}, {}, kRate);
    REQUIRE(track.positionAt(8000 + 800, kRate).x == Approx(3.0)); // blend over 800 frames (since 7200)
}

TEST_CASE("The emission time on a path of many pieces matches a bisection of the delay equation",
          "[engine][spatial]") {
    // A path that turns every 1000 frames, the updates carrying the velocities that lead to the next one
    // (so the engine's pieces are this path exactly), heard from a listener 3 m off it.
    struct Update {
        int64_t frame;
        Vec3 position, velocity;
    };
    std::vector<Update> updates;
    Vec3 p{-30.0, 0.0, -3.0};
    for (int k = 0; k < 12; ++k) {
        const double angle = 0.4 * k;
        const Vec3 v{25.0 * std::cos(angle), 2.0 * std::sin(3.0 * angle), 25.0 * std::sin(angle)};
        updates.push_back({int64_t(k) * 1000, p, v});
        p = p + v * (1000.0 / kRate);
    }
    MotionTrack track;
    track.reset(updates[0].frame, updates[0].position, updates[0].velocity, {});
    for (size_t k = 1; k < updates.size(); ++k)
        track.update(updates[k].frame, updates[k].position, updates[k].velocity, {}, kRate);
    const auto path = [&](double te) {
        size_t k = 0;
        while (k + 1 < updates.size() && double(updates[k + 1].frame) / kRate <= te)
            ++k;
        return updates[k].position + updates[k].velocity * (te - double(updates[k].frame) / kRate);
    };
    const Vec3 listener{0.0, 0.0, 0.0};
    double worst = 0.0;
    for (int64_t frame = 3000; frame < 12000; frame += 137) {
        const double t = double(frame) / kRate;
        const Emission e = track.emission(frame, listener, kC, kRate);
        worst = std::max(worst, std::fabs((t - e.delaySeconds) - bisectEmission(path, listener, t)));
    }
    INFO("worst " << worst << " s");
    REQUIRE(worst < 1e-9);
}

TEST_CASE("An emitter faster than sound still has a bounded emission", "[engine][spatial]") {
    MotionTrack track;
    track.reset(0, {-50.0, 0.0, -2.0}, {500.0, 0.0, 0.0}, {});
    for (int64_t frame = 0; frame < 48000; frame += 997) {
        const Emission e = track.emission(frame, {}, kC, kRate);
        REQUIRE(std::isfinite(e.delaySeconds));
        REQUIRE(e.delaySeconds >= 0.0);
        REQUIRE(e.delaySeconds <= MotionTrack::kMaxDelaySeconds);
    }
}

TEST_CASE("Every layout's channel gains are the attenuation times panGainsDouble", "[engine][spatial]") {
    for (const spatial::Layout layout :
         {spatial::Layout::Mono, spatial::Layout::Stereo, spatial::Layout::Quad, spatial::Layout::Surround51,
          spatial::Layout::Surround71}) {
        const spatial::SpeakerLayout& speakers = spatial::speakerLayout(layout);
        EngineConfig config;
        config.outputChannels = speakers.channels;
        config.outputLayout = layout;
        SpatialState state(config, 1);
        SpatialVoice voice;
        voice.distanceModel = spatial::DistanceModel::Inverse;
        voice.distance = {2.0, 100.0, 1.0};
        voice.spread = 0.25;
        for (int k = 0; k < 24; ++k) {
            const double azimuth = (-180.0 + 15.0 * k + 2.0) * std::numbers::pi / 180.0; // positive left
            const double d = 6.0;
            // Left is -X; the default listener looks down -Z. Height is projected away.
            voice.emitter.reset(0, {-d * std::sin(azimuth), 1.0, -d * std::cos(azimuth)}, {}, {});
            const SpatialPoint p = evaluatePoint(state, voice, state.listeners[0], 0);
            const double attenuation = 2.0 / (2.0 + (std::sqrt(d * d + 1.0) - 2.0));
            REQUIRE(p.attenuation == Approx(attenuation).epsilon(1e-12));
            double pan[spatial::kMaxSpeakers];
            spatial::panGainsDouble(speakers, azimuth, 0.25, pan);
            for (int c = 0; c < speakers.channels; ++c) {
                INFO(spatial::toString(layout)
                     << " azimuth " << azimuth << " channel " << speakers.names[size_t(c)]);
                REQUIRE(p.gains[c] == Approx(attenuation * pan[c]).margin(1e-12));
            }
            if (speakers.lfeChannel >= 0) REQUIRE(p.gains[speakers.lfeChannel] == 0.0);
        }
    }
}
