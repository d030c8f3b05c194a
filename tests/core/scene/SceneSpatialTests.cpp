// The 3D parts of scene files (docs/spatial.md#scene-files): the listeners and attenuations sections, a
// play's "spatial", the move / listener / occlude events, the velocities derived from the moves, the
// errors with their pointers, and renders against the distance model, bit-identical at any block size.
#include "DcSceneFixture.h"
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace segue;
using Catch::Matchers::Contains;

namespace {

struct Fixture : test::DcSceneFixture {
    Fixture() : DcSceneFixture("scene-spatial") {}
};

// A car passes the listener 5 m in front, from x = -40 to x = +40 in 2 s, keyframed every half second;
// a radio sits behind a wall at (0, 0, 10) and is occluded from 1 s.
const char* kPassScene = R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "listeners": [{"position": [0, 0, 0]}],
  "attenuations": [{"id": "car", "model": "inverse_clamped", "reference_m": 2, "max_m": 200, "rolloff": 1,
                    "doppler": 0},
                   {"id": "room", "model": "linear_clamped", "reference_m": 1, "max_m": 50, "doppler": 0,
                    "occlusion_response": {"occluded_gain_db": -12, "occluded_lowpass_hz": 0}}],
  "events": [
    {"frame": 0, "play": "dc", "voice": "car", "loop": true, "spatial": {"attenuation": "car", "position": [-40, 0, -5]}},
    {"frame": 0, "play": "dc", "voice": "radio", "loop": true, "spatial": {"attenuation": "room", "position": [0, 0, 10], "spread": 0.5}},
    {"frame": 24000, "move": "car", "position": [-20, 0, -5]},
    {"frame": 48000, "move": "car", "position": [0, 0, -5]},
    {"frame": 72000, "move": "car", "position": [20, 0, -5]},
    {"frame": 96000, "move": "car", "position": [40, 0, -5]},
    {"frame": 48000, "occlude": "radio", "occlusion": 1, "ramp_frames": 4800},
    {"frame": 100000, "listener": 0, "position": [0, 0, 0], "forward": [1, 0, 0]}]})";

template <class Script>
std::vector<float> render(const SceneDesc& desc, int block, int64_t frames, Script&& script) {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    std::vector<float> out(size_t(frames) * 2);
    for (int64_t frame = 0; frame < frames; frame += block) {
        const int n = int(std::min<int64_t>(block, frames - frame));
        script(**engine, frame);
        timeline.dispatch(**engine, frame + n);
        (*engine)->update();
        (*engine)->render(out.data() + frame * 2, n);
    }
    return out;
}

std::string errorOf(const Fixture& f, const std::string& text) {
    const auto desc = f.load(text);
    REQUIRE(!desc.ok());
    return desc.error().message;
}

} // namespace

TEST_CASE("Scene 3D: presets, overrides and the velocities the moves imply", "[scene][spatial]") {
    Fixture f;
    const auto desc = f.load(kPassScene);
    if (!desc.ok()) FAIL(desc.error().message);
    REQUIRE(desc->listeners.size() == 1);
    REQUIRE(desc->attenuations.size() == 2);
    const SceneEvent* car = nullptr;
    const SceneEvent* radio = nullptr;
    std::vector<const SceneEvent*> moves;
    for (const SceneEvent& e : desc->events) {
        if (e.action == SceneAction::Play) (e.voice == "car" ? car : radio) = &e;
        if (e.action == SceneAction::MoveEmitter) moves.push_back(&e);
    }
    REQUIRE(car);
    REQUIRE(radio);
    REQUIRE(car->play.spatial);
    CHECK(car->play.spatial->distanceModel == spatial::DistanceModel::InverseClamped);
    CHECK(car->play.spatial->distance.referenceDistance == 2.0);
    CHECK(car->play.spatial->distance.maxDistance == 200.0);
    CHECK(car->play.spatial->dopplerFactor == 0.0);
    // 20 m every half second: 40 m/s along +x, from the play to each move; the last move stands still.
    CHECK(car->play.spatial->velocity == spatial::Vec3{40.0, 0.0, 0.0});
    REQUIRE(moves.size() == 4);
    for (size_t i = 0; i + 1 < moves.size(); ++i)
        CHECK(moves[i]->spatial.velocity == spatial::Vec3{40.0, 0.0, 0.0});
    CHECK(moves[3]->spatial.velocity == spatial::Vec3{});
    CHECK(radio->play.spatial->spread == 0.5);
    CHECK(radio->play.spatial->distanceModel == spatial::DistanceModel::LinearClamped);
    CHECK(radio->play.spatial->occlusionResponse.occludedGainDb == -12.0);
    CHECK(radio->play.spatial->occlusionResponse.obstructedGainDb == -9.0); // the default kept
}

TEST_CASE("Scene 3D: the car's level follows the distance model at the keyframes, the radio's its occlusion",
          "[scene][spatial]") {
    Fixture f;
    const auto desc = f.load(kPassScene);
    if (!desc.ok()) FAIL(desc.error().message);
    const std::vector<float> both = render(*desc, 512, 100000, [](Engine&, int64_t) {});
    // The radio alone: the same scene without the car (its level at 10 m of a linear model to 50 m).
    std::string noCar = kPassScene;
    const std::string carPlay =
        R"({"frame": 0, "play": "dc", "voice": "car", "loop": true, "spatial": {"attenuation": "car", "position": [-40, 0, -5]}},)";
    noCar.erase(noCar.find(carPlay), carPlay.size());
    for (const char* move : {R"({"frame": 24000, "move": "car", "position": [-20, 0, -5]},)",
                             R"({"frame": 48000, "move": "car", "position": [0, 0, -5]},)",
                             R"({"frame": 72000, "move": "car", "position": [20, 0, -5]},)",
                             R"({"frame": 96000, "move": "car", "position": [40, 0, -5]},)"})
        noCar.erase(noCar.find(move), std::string(move).size());
    const auto radioDesc = f.load(noCar);
    if (!radioDesc.ok()) FAIL(radioDesc.error().message);
    const std::vector<float> radio = render(*radioDesc, 512, 100000, [](Engine&, int64_t) {});
    // Radio at 10 m behind: linear_clamped 1 - (10 - 1) / (50 - 1); spread 0.5 over two speakers keeps
    // both at sqrt(0.5) (a source straight behind mirrors to the front centre).
    const double radioGain = 1.0 - 9.0 / 49.0;
    CHECK(std::fabs(radio[size_t(24000) * 2] - 0.25 * radioGain * std::sqrt(0.5)) < 1e-5);
    CHECK(std::fabs(radio[size_t(24000) * 2 + 1] - 0.25 * radioGain * std::sqrt(0.5)) < 1e-5);
    // Occluded from 48,000 over 4,800 frames: -12 dB once there.
    CHECK(std::fabs(radio[size_t(60000) * 2] - 0.25 * radioGain * std::sqrt(0.5) * std::pow(10.0, -12.0 / 20.0)) <
          1e-5);
    // The car at each keyframe: x = -40 + 40 t, 5 m in front; inverse_clamped with r = 2.
    for (const int64_t frame : {24000, 48000, 72000, 96000}) {
        const double x = -40.0 + 40.0 * double(frame) / 48000.0;
        const double d = std::hypot(x, 5.0);
        const double gain = 2.0 / (2.0 + (d - 2.0));
        const double azimuth = std::atan2(-x, 5.0); // positive to the left
        // Stereo speakers at +-30 degrees: the tangent law, normalised to unit power (SpeakerLayout.h).
        double gl = 0.0, gr = 0.0;
        const double phi = std::clamp(azimuth, -std::numbers::pi / 6.0, std::numbers::pi / 6.0);
        const double t = std::tan(phi) / std::tan(std::numbers::pi / 6.0);
        gl = (1.0 + t) / std::sqrt(2.0 * (1.0 + t * t));
        gr = (1.0 - t) / std::sqrt(2.0 * (1.0 + t * t));
        const size_t i = size_t(frame) * 2;
        INFO("frame " << frame << " distance " << d);
        CHECK(std::fabs((both[i] - radio[i]) - 0.25 * gain * gl) < 2e-5);
        CHECK(std::fabs((both[i + 1] - radio[i + 1]) - 0.25 * gain * gr) < 2e-5);
    }
}

TEST_CASE("Scene 3D: moves, occlusion and listener events render bit-identically at block sizes 1, 64, 479, "
          "4096",
          "[scene][spatial]") {
    Fixture f;
    std::string text = kPassScene;
    // With doppler on for the car: the propagation delay moves with the keyframes too.
    text.replace(text.find(R"("rolloff": 1,
                    "doppler": 0})"),
                 std::string(R"("rolloff": 1,
                    "doppler": 0})").size(),
                 R"("rolloff": 1, "doppler": 1})");
    const auto desc = f.load(text);
    if (!desc.ok()) FAIL(desc.error().message);
    const std::vector<float> reference = render(*desc, 4096, 110000, [](Engine&, int64_t) {});
    double peak = 0.0;
    for (float x : reference)
        peak = std::max(peak, double(std::fabs(x)));
    CHECK(peak > 0.05);
    for (const int block : {1, 64, 479}) {
        INFO("block " << block);
        const std::vector<float> out = render(*desc, block, 110000, [](Engine&, int64_t) {});
        size_t first = 0;
        while (first < out.size() && out[first] == reference[first])
            ++first;
        INFO("first difference at sample " << first);
        CHECK(first == out.size());
    }
}

TEST_CASE("Scene 3D: errors name the place", "[scene][spatial]") {
    Fixture f;
    const std::string head = R"({"segue_scene": 1, "sounds": [{"id": "dc", "file": "dc.wav"}], )";
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "spatial": {"attenuation": "cr"}}]})"),
               Contains("/events/0/spatial/attenuation: expected the id of a preset in /attenuations"));
    CHECK_THAT(errorOf(f, head + R"("attenuations": [{"id": "a", "reference_m": 5, "max_m": 2}]})"),
               Contains("/attenuations/0/max_m: expected max_m >= reference_m (5), found 2"));
    CHECK_THAT(errorOf(f, head + R"("attenuations": [{"id": "a"}, {"id": "a"}]})"),
               Contains("/attenuations/1/id"));
    CHECK_THAT(errorOf(f, head + R"("attenuations": [{"id": "a", "cone": {"inner_deg": 90, "outer_deg": 60}}]})"),
               Contains("/attenuations/0/cone/outer_deg: expected outer_deg >= inner_deg (90), found 60"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "voice": "v"},
                                             {"frame": 10, "move": "v", "position": [1, 0, 0]}]})"),
               Contains("/events/1/move: expected the name of a 3D voice (a play with \"spatial\"), found \"v\""));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "voice": "v", "spatial": {}},
                                             {"frame": 48, "move": "v", "position": [100, 0, 0]}]})"),
               Contains("/events/1/position: expected a position the voice can reach at most 300 m/s"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "move": "ghost", "position": [1, 0, 0]}]})"),
               Contains("/events/0/move: expected the name of a voice started by a play"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "voice": "v", "spatial": {}},
                                             {"frame": 10, "move": "v"}]})"),
               Contains("/events/1/position: expected [x, y, z] (required key 'position'), found nothing"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "spatial": {"position": [1, 2]}}]})"),
               Contains("/events/0/spatial/position: expected [x, y, z] (metres), found array of 2"));
    CHECK_THAT(errorOf(f, head + R"("listeners": [{"forward": [0, 1, 0]}]})"),
               Contains("/listeners/0/forward: expected 'forward' and 'up' that are not parallel"));
    CHECK_THAT(errorOf(f, head + R"("listeners": [{}, {}, {}, {}, {}]})"),
               Contains("/listeners: expected at most 4 listeners, found 5"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "listener": 4}]})"),
               Contains("/events/0/listener"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "spatial": {"spred": 1}}]})"),
               Contains("/events/0/spatial/spred"));
    CHECK_THAT(errorOf(f, head + R"("events": [{"frame": 0, "play": "dc", "voice": "v", "spatial": {}},
                                             {"frame": 10, "occlude": "v", "occlusion": 2}]})"),
               Contains("/events/1/occlusion"));
}
