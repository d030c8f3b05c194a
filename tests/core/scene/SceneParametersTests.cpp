// Game parameters (docs/parameters.md): the scene section's checks, the targets' values at the grid
// points against the curve and the seek motion, and bit-identical renders at any block size.
#include "DcSceneFixture.h"
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

using namespace segue;
using Catch::Matchers::Contains;

namespace {

struct Fixture : test::DcSceneFixture {
    Fixture() : DcSceneFixture("scene-parameters") {}
};

// The left channel of `frames` frames of `desc`, rendered in blocks of `block` frames (the engine's own
// block size too), with `script` called before each block's dispatch.
template <class Script>
std::vector<float> render(const SceneDesc& desc, int block, int64_t frames, Script&& script) {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    std::vector<float> out(size_t(frames) * 2), left(static_cast<size_t>(frames));
    for (int64_t frame = 0; frame < frames; frame += block) {
        const int n = int(std::min<int64_t>(block, frames - frame));
        script(timeline, frame);
        timeline.dispatch(**engine, frame + n);
        (*engine)->update();
        (*engine)->render(out.data() + frame * 2, n);
    }
    for (int64_t i = 0; i < frames; ++i)
        left[size_t(i)] = out[size_t(i) * 2];
    return left;
}
std::vector<float> render(const SceneDesc& desc, int block, int64_t frames) {
    return render(desc, block, frames, [](SceneTimeline&, int64_t) {});
}

const char* kSpeedScene = R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "buses": [{"id": "engine"}],
  "parameters": [{"id": "speed", "min": 0, "max": 100, "default": 0, "seek_per_s": 50,
                  "targets": [{"bus": "engine", "property": "gain_db", "curve": [[0, -40], [100, 0]]}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "engine", "loop": true},
             {"frame": 24000, "set": "parameter", "parameter": "speed", "value": 100}]})";

} // namespace

TEST_CASE("Game parameters: a bus gain follows the curve of the seek motion at every grid point",
          "[scene][parameters]") {
    Fixture f;
    auto desc = f.load(kSpeedScene);
    REQUIRE(desc.ok());
    REQUIRE(desc->parameters.size() == 1);
    // speed moves 0 -> 100 at 50 per second: 96,000 frames from frame 24,000.
    const std::vector<float> out = render(*desc, 256, 130000);
    const double reference = out[125000]; // after the motion: speed 100, offset 0 dB
    REQUIRE(reference > 0.1);
    CHECK(std::fabs(out[20000] / reference - std::pow(10.0, -40.0 / 20.0)) <
          1e-6); // before: the default's -40 dB
    for (int64_t g = 24000; g <= 120000; g += 64 * 25) {
        const double speed = 100.0 * double(g - 24000) / 96000.0;
        const double db = -40.0 + 40.0 * speed / 100.0;
        INFO("frame " << g << " speed " << speed);
        CHECK(std::fabs(out[size_t(g)] / reference - std::pow(10.0, db / 20.0)) < 2e-6);
    }
}

TEST_CASE("Game parameters: bit-identical at block sizes 1, 64, 479 and 4096", "[scene][parameters]") {
    Fixture f;
    auto desc = f.load(R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "buses": [{"id": "car", "gain_db": -3, "inserts": [{"type": "gain"}, {"type": "filter", "params": {"cutoff_hz": 2000}}]},
            {"id": "radio"}],
  "parameters": [
    {"id": "speed", "min": 0, "max": 200, "seek_per_s": 150,
     "targets": [{"bus": "car", "property": "gain_db", "curve": [[0, -24], {"x": 120, "y": -6, "shape": "s_curve"}, [200, 0]]},
                 {"bus": "car", "insert": 1, "param": "cutoff_hz", "curve": [{"x": 0, "y": 300, "shape": "exponential"}, [200, 12000]]}]},
    {"id": "health", "min": 0, "max": 1, "default": 1, "seek_per_s": 0.5,
     "targets": [{"bus": "car", "property": "gain_db", "curve": [{"x": 0, "y": -12, "shape": "logarithmic", "base": 10}, [1, 0]]},
                 {"bus": "car", "insert": 0, "param": "gain_db", "curve": [[0, -6], [1, 0]]}]},
    {"id": "paused", "min": 0, "max": 1,
     "targets": [{"bus": "radio", "property": "mute", "curve": [[0, 0], [1, 1]]}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "car", "loop": true},
             {"frame": 0, "play": "dc", "bus": "radio", "loop": true},
             {"frame": 1000, "set": "parameter", "parameter": "speed", "value": 180},
             {"frame": 9000, "set": "parameter", "parameter": "health", "value": 0.2},
             {"frame": 15000, "set": "parameter", "parameter": "paused", "value": 1},
             {"frame": 20011, "set": "parameter", "parameter": "speed", "value": 40},
             {"frame": 26000, "set": "parameter", "parameter": "paused", "value": 0}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    // The game sets health again from code mid-way, in the block that holds frame 12,288 and at that frame
    // (an explicit frame, not "now", so that it is the same at every block size; the calls come in time
    // order, as a game's do: a later call replaces the motions from its frame on).
    const auto script = [](SceneTimeline& timeline, int64_t frame) {
        if (frame <= 12288 && frame + 4096 > 12288) REQUIRE(timeline.setParameter("health", 1.0, 12288).ok());
    };
    const std::vector<float> reference = render(*desc, 4096, 40000, script);
    for (const int block : {1, 64, 479}) {
        INFO("block " << block);
        const auto scriptAt = [&](SceneTimeline& timeline, int64_t frame) {
            if (frame <= 12288 && frame + block > 12288)
                REQUIRE(timeline.setParameter("health", 1.0, 12288).ok());
        };
        const std::vector<float> out = render(*desc, block, 40000, scriptAt);
        size_t first = 0;
        while (first < out.size() && out[first] == reference[first])
            ++first;
        INFO("first difference at frame " << first);
        CHECK(first == out.size());
    }
    // And the render moved: the car's level changes over the script; health turns back up at 12,288.
    CHECK(reference[500] != reference[8000]);
    CHECK(reference[20000] != reference[30000]);
    const std::vector<float> later = render(*desc, 4096, 40000, [](SceneTimeline& timeline, int64_t frame) {
        if (frame == 16384) REQUIRE(timeline.setParameter("health", 1.0, 16384).ok());
    });
    CHECK(later[14000] < reference[14000]); // health still falling there without the earlier call
}

TEST_CASE("Game parameters: setParameter's errors and the value it keeps", "[scene][parameters]") {
    Fixture f;
    auto desc = f.load(kSpeedScene);
    REQUIRE(desc.ok());
    auto engine = Engine::create(EngineConfig{.sampleRate = 48000, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(*desc, *instance);
    CHECK(*timeline.parameter("speed") == 0.0);
    REQUIRE(timeline.setParameter("speed", 64.0).ok());
    CHECK(*timeline.parameter("speed") == 64.0);
    auto unknown = timeline.setParameter("sped", 1.0);
    REQUIRE(!unknown.ok());
    CHECK(unknown.error().code == ErrorCode::NotFound);
    CHECK(unknown.error().message == "no game parameter 'sped' (the scene has: speed)");
    auto range = timeline.setParameter("speed", 101.0);
    REQUIRE(!range.ok());
    CHECK(range.error().code == ErrorCode::InvalidArgument);
    CHECK(range.error().message == "game parameter 'speed': expected 0 to 100, found 101");
    CHECK(!timeline.setParameter("speed", std::nan("")).ok());
}

TEST_CASE("Game parameters: the section's checks name the place", "[scene][parameters]") {
    Fixture f;
    const std::string head = R"({"segue_scene": 1, "sounds": [{"id": "dc", "file": "dc.wav"}],
      "buses": [{"id": "car", "inserts": [{"type": "filter"}]}], )";
    const auto message = [&](const std::string& rest) {
        auto desc = f.load(head + rest + "}");
        REQUIRE(!desc.ok());
        return desc.error().message;
    };
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a", "targets": [{"bus": "cart", "property": "gain_db", "curve": [[0, 0]]}]}])"),
        Contains("/parameters/0/targets/0/bus: expected the id of a bus in /buses or \"master\", found "
                 "string \"cart\" (did you mean 'car'?)"));
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a", "targets": [{"bus": "car", "property": "pan", "curve": [[0, 0]]}]}])"),
        Contains("/parameters/0/targets/0/property: expected a bus property (\"gain_db\" or \"mute\"), found "
                 "string \"pan\""));
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a", "targets": [{"bus": "car", "insert": 0, "param": "cutof_hz", "curve": [[0, 100]]}]}])"),
        Contains("/parameters/0/targets/0/param: unknown parameter 'cutof_hz' of 'filter'"));
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a", "targets": [{"bus": "car", "insert": 0, "param": "cutoff_hz", "curve": [[0, 100], [1, 99999]]}]}])"),
        Contains("/parameters/0/targets/0/curve/1: expected values of 'cutoff_hz'"));
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a", "targets": [{"bus": "car", "insert": 0, "param": "cutoff_hz", "curve": [[0, 100]]}]},
                                         {"id": "b", "targets": [{"bus": "car", "insert": 0, "param": "cutoff_hz", "curve": [[0, 200]]}]}])"),
        Contains("/parameters/1/targets/0: expected a property no other parameter drives, found a second "
                 "driver of car/0/cutoff_hz (first at /parameters/0/targets/0)"));
    CHECK_THAT(message(R"("parameters": [{"id": "a", "min": 1, "max": 1}])"),
               Contains("/parameters/0/max: expected a number greater than min"));
    CHECK_THAT(message(R"("parameters": [{"id": "a"}, {"id": "a"}])"),
               Contains("/parameters/1/id: expected a unique parameter id"));
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a"}], "events": [{"frame": 0, "set": "parameter", "parameter": "b", "value": 0}])"),
        Contains("/events/0/parameter: expected the id of a parameter in /parameters, found string \"b\""));
    CHECK_THAT(
        message(
            R"("parameters": [{"id": "a"}], "events": [{"frame": 0, "set": "parameter", "parameter": "a", "value": 2}])"),
        Contains("/events/0/value: expected"));
    CHECK_THAT(message(R"("parameters": [{"id": "a", "seek": 3}])"),
               Contains("/parameters/0/seek: unknown key 'seek'; expected one of id, min, max, default, "
                        "seek_per_s, targets"));
}

TEST_CASE("Game parameters: shared curves, jumps, sets by handle and sets that change nothing",
          "[scene][parameters]") {
    // "speed" drives two buses through equal curves (one cached evaluation per grid point) and "boost"
    // jumps (seek 0) on one of them: every grid point must still match the curve of each.
    Fixture f;
    auto desc = f.load(R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "buses": [{"id": "a"}, {"id": "b", "gain_db": -6}],
  "parameters": [
    {"id": "speed", "min": 0, "max": 1, "seek_per_s": 4,
     "targets": [{"bus": "a", "property": "gain_db", "curve": [[0, -20], {"x": 0.5, "y": -8, "shape": "s_curve"}, [1, 0]]},
                 {"bus": "b", "property": "gain_db", "curve": [[0, -20], {"x": 0.5, "y": -8, "shape": "s_curve"}, [1, 0]]}]},
    {"id": "boost", "min": 0, "max": 1,
     "targets": [{"bus": "b", "property": "gain_db", "curve": [[0, 0], [1, 6]]}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "a", "loop": true, "pan": -1},
             {"frame": 0, "play": "dc", "bus": "b", "loop": true, "pan": 1}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    const auto sCurve = [](double x) {
        // A point's shape is that of the segment after it: linear to 0.5, then the S-curve.
        if (x <= 0.5) return -20.0 + 12.0 * x / 0.5;
        return -8.0 + 8.0 * (1.0 - std::cos(std::numbers::pi * (x - 0.5) / 0.5)) / 2.0;
    };
    // Both channels: the left holds bus a only (pan -1), the right bus b only (pan 1).
    const auto renderBoth = [&](int block, bool byHandle, bool chatty) {
        auto engine = Engine::create(
            EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
        REQUIRE(engine.ok());
        auto instance = applyScene(**engine, *desc);
        REQUIRE(instance.ok());
        SceneTimeline timeline(*desc, *instance);
        const auto speed = timeline.findParameter("speed");
        const auto boost = timeline.findParameter("boost");
        REQUIRE(speed.ok());
        REQUIRE(boost.ok());
        std::vector<float> out(size_t(30000) * 2);
        for (int64_t frame = 0; frame < 30000; frame += block) {
            const int n = int(std::min<int64_t>(block, 30000 - frame));
            const auto set = [&](GameParameterHandle h, const char* id, double value, int64_t at) {
                if (frame <= at && frame + n > at)
                    REQUIRE((byHandle ? timeline.setParameter(h, value, at) : timeline.setParameter(id, value, at))
                                .ok());
            };
            set(*speed, "speed", 1.0, 1000);  // 12,000 frames of motion
            set(*boost, "boost", 1.0, 6400);  // a jump on the grid, mid-motion
            set(*boost, "boost", 0.5, 20000); // and another after it
            if (chatty) { // the game sets each parameter every block to where it rests
                const auto rest = [&](GameParameterHandle h, double value, int64_t from, int64_t until) {
                    if (frame >= from && frame + n <= until) REQUIRE(timeline.setParameter(h, value, frame).ok());
                };
                rest(*speed, 0.0, 0, 1000);
                rest(*speed, 1.0, 13100, INT64_MAX);
                rest(*boost, 0.0, 0, 6400);
                rest(*boost, 1.0, 6464, 20000);
                rest(*boost, 0.5, 20100, INT64_MAX);
            }
            timeline.dispatch(**engine, frame + n);
            (*engine)->update();
            (*engine)->render(out.data() + frame * 2, n);
        }
        return out;
    };
    const std::vector<float> reference = renderBoth(4096, false, false);
    const double left0 = 0.25;                                    // dc 0.25, panned hard left
    const double right0 = 0.25 * std::pow(10.0, -6.0 / 20.0);     // bus b's own -6 dB, pan 1
    for (int64_t g = 1024; g <= 13248; g += 64 * 9) {
        const double x = std::min(1.0, double(g - 1024) / 12000.0);
        const double boostDb = g >= 20032 ? 3.0 : g >= 6400 ? 6.0 : 0.0;
        INFO("frame " << g);
        CHECK(std::fabs(reference[size_t(g) * 2] / left0 - std::pow(10.0, sCurve(x) / 20.0)) < 2e-6);
        CHECK(std::fabs(reference[size_t(g) * 2 + 1] / right0 - std::pow(10.0, (sCurve(x) + boostDb) / 20.0)) <
              2e-6);
    }
    CHECK(std::fabs(reference[size_t(25000) * 2 + 1] / right0 - std::pow(10.0, 3.0 / 20.0)) < 2e-6);
    // By handle, by name, and with a set of every parameter every block: the same bits at any block size.
    for (const int block : {1, 64, 479, 4096})
        for (const bool chatty : {false, true}) {
            INFO("block " << block << (chatty ? ", sets every block" : ""));
            CHECK(renderBoth(block, true, chatty) == reference);
        }
    // Handles: a voice parameter or an unknown id has none; a handle from elsewhere is refused.
    auto engine = Engine::create(EngineConfig{.sampleRate = 48000, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(*desc, *instance);
    const auto unknown = timeline.findParameter("sped");
    REQUIRE(!unknown.ok());
    CHECK(unknown.error().message == "no game parameter 'sped' (the scene has: speed, boost)");
    const auto stale = timeline.setParameter(GameParameterHandle{7}, 0.5);
    REQUIRE(!stale.ok());
    CHECK(stale.error().code == ErrorCode::NotFound);
    CHECK(stale.error().message == "no global game parameter with handle 7 in this scene");
    const auto range = timeline.setParameter(*timeline.findParameter("boost"), 2.0);
    REQUIRE(!range.ok());
    CHECK(range.error().message == "game parameter 'boost': expected 0 to 1, found 2");
}
