// Game parameters (docs/parameters.md): the scene section's checks, the targets' values at the grid
// points against the curve and the seek motion, and bit-identical renders at any block size.
#include "DcSceneFixture.h"
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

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
