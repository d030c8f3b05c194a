// The C API's game parameters and snapshots (capi/src/CApiParameters.cpp): sets at engine frames, the value
// kept, and every refusal with its code and message.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

using segue::test::makeTempDir;
using segue::test::writeBytes;
using segue::test::writeWav;

namespace {

// An offline engine (48 kHz, 512-frame blocks) with the scene at `path` loaded into `scene`.
segue_engine* offlineEngineWith(const std::string& path, segue_scene& scene) {
    segue_engine_config config = segue_engine_config_default();
    config.output = SEGUE_OUTPUT_OFFLINE;
    config.sample_rate = 48000;
    config.block_frames = 512;
    segue_engine* engine = nullptr;
    REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
    REQUIRE(segue_scene_load(engine, path.c_str(), &scene) == SEGUE_OK);
    return engine;
}

} // namespace

TEST_CASE("C API game parameters: a set moves a bus gain along its curve", "[capi]") {
    const std::string dir = makeTempDir("capi-parameters");
    writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, 48000);
    writeBytes(dir + "/level.json", R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "dc", "file": "dc.wav"}], "buses": [{"id": "music"}],
  "parameters": [{"id": "danger", "min": 0, "max": 1, "seek_per_s": 2,
                  "targets": [{"bus": "music", "property": "gain_db", "curve": [[0, -20], [1, 0]]}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "music", "loop": true}]})");
    segue_scene scene{};
    segue_engine* engine = offlineEngineWith(dir + "/level.json", scene);
    std::vector<float> out(size_t(48000) * 2);
    REQUIRE(segue_engine_render(engine, out.data(), 4800) == SEGUE_OK);
    const float quiet = out[4799 * 2]; // the default 0: -20 dB

    double value = -1.0;
    REQUIRE(segue_parameter_get(engine, scene, "danger", &value) == SEGUE_OK);
    CHECK(value == 0.0);
    // 0 -> 1 at 2 per second: 24,000 frames from frame 9,600 (on the 64-frame grid).
    REQUIRE(segue_parameter_set(engine, scene, "danger", 1.0, 9600) == SEGUE_OK);
    REQUIRE(segue_parameter_get(engine, scene, "danger", &value) == SEGUE_OK);
    CHECK(value == 1.0);
    REQUIRE(segue_engine_render(engine, out.data(), 48000) == SEGUE_OK); // frames 4,800 .. 52,800
    const auto at = [&](int64_t frame) { return double(out[size_t(frame - 4800) * 2]); };
    CHECK(std::fabs(at(9000) / quiet - 1.0) < 1e-6); // not yet moving
    // On a grid point half-way (frame 21,632 = 338 x 64): danger (21632 - 9600) / 24000, the curve's dB.
    const double danger = (21632.0 - 9600.0) / 24000.0;
    CHECK(std::fabs(at(21632) / quiet - std::pow(10.0, 20.0 * danger / 20.0)) < 1e-6);
    CHECK(std::fabs(at(40000) / quiet - std::pow(10.0, 20.0 / 20.0)) < 1e-6); // arrived: 0 dB

    // By id: found once, the same set; refusals as by name, and an id the scene did not give.
    segue_parameter_id id{-1};
    REQUIRE(segue_parameter_find(engine, scene, "danger", &id) == SEGUE_OK);
    CHECK(id.index == 0);
    REQUIRE(segue_parameter_set_by_id(engine, scene, id, 1.0, -1) ==
            SEGUE_OK); // where it rests: nothing moves
    REQUIRE(segue_engine_render(engine, out.data(), 512) == SEGUE_OK);
    CHECK(std::fabs(double(out[511 * 2]) / quiet - 10.0) < 1e-5);
    CHECK(segue_parameter_find(engine, scene, "dangr", &id) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()) ==
          "segue_parameter_find: " + dir + "/level.json: no game parameter 'dangr' (the scene has: danger)");
    CHECK(segue_parameter_find(engine, scene, "danger", nullptr) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_parameter_set_by_id(engine, scene, segue_parameter_id{3}, 0.5, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()) ==
          "segue_parameter_set_by_id: " + dir +
              "/level.json: no global game parameter with handle 3 in this scene");
    CHECK(segue_parameter_set_by_id(engine, scene, segue_parameter_id{0}, 1.5, -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_parameter_set_by_id(engine, scene, segue_parameter_id{0}, 0.5, -2) ==
          SEGUE_ERROR_INVALID_ARGUMENT);

    CHECK(segue_parameter_set(engine, scene, "dangr", 1.0, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()) ==
          "segue_parameter_set: " + dir + "/level.json: no game parameter 'dangr' (the scene has: danger)");
    CHECK(segue_parameter_set(engine, scene, "danger", 1.5, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) ==
          "segue_parameter_set: " + dir + "/level.json: game parameter 'danger': expected 0 to 1, found 1.5");
    CHECK(segue_parameter_set(engine, scene, "danger", 0.5, -2) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_parameter_set(engine, scene, nullptr, 0.5, -1) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_parameter_get(engine, scene, "danger", nullptr) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_parameter_set(engine, segue_scene{99}, "danger", 0.5, -1) == SEGUE_ERROR_INVALID_HANDLE);
    REQUIRE(segue_scene_unload(engine, scene, 0) == SEGUE_OK);
    CHECK(segue_parameter_set(engine, scene, "danger", 0.5, -1) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_parameter_set_by_id(engine, scene, segue_parameter_id{0}, 0.5, -1) ==
          SEGUE_ERROR_STALE_HANDLE);
    segue_engine_destroy(engine);
}

TEST_CASE("C API snapshots: start and stop at engine frames, the state kept, and every refusal", "[capi]") {
    const std::string dir = makeTempDir("capi-snapshots");
    writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, 48000);
    writeBytes(dir + "/level.json", R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "dc", "file": "dc.wav"}], "buses": [{"id": "music"}],
  "snapshots": [{"id": "pause", "fade_in_s": 0.5, "fade_out_s": 0.25,
                 "targets": [{"bus": "music", "property": "gain_db", "value": -20}]}],
  "events": [{"frame": 0, "play": "dc", "bus": "music", "loop": true}]})");
    segue_scene scene{};
    segue_engine* engine = offlineEngineWith(dir + "/level.json", scene);
    std::vector<float> out(size_t(48000) * 2);
    REQUIRE(segue_engine_render(engine, out.data(), 4800) == SEGUE_OK);
    const float full = out[4799 * 2]; // no snapshot: 0 dB

    int32_t active = -1;
    double weight = -1.0;
    REQUIRE(segue_snapshot_get_state(engine, scene, "pause", -1, &active, &weight) == SEGUE_OK);
    CHECK(active == 0);
    CHECK(weight == 0.0);
    // In from frame 9,600 over 0.5 s (24,000 frames): half-way at 21,600, -10 dB there (override, in dB).
    REQUIRE(segue_snapshot_start(engine, scene, "pause", 9600) == SEGUE_OK);
    REQUIRE(segue_snapshot_get_state(engine, scene, "pause", 21600, &active, &weight) == SEGUE_OK);
    CHECK(active == 1);
    CHECK(weight == Approx(0.5).margin(1e-12));
    REQUIRE(segue_engine_render(engine, out.data(), 48000) == SEGUE_OK); // frames 4,800 .. 52,800
    const auto at = [&](int64_t frame) { return double(out[size_t(frame - 4800) * 2]); };
    CHECK(std::fabs(at(9000) / full - 1.0) < 1e-6);
    CHECK(std::fabs(at(21632) / full - std::pow(10.0, -20.0 * (21632.0 - 9600.0) / 24000.0 / 20.0)) < 2e-6);
    CHECK(std::fabs(at(40000) / full - std::pow(10.0, -1.0)) < 2e-6); // arrived: -20 dB
    REQUIRE(segue_snapshot_stop(engine, scene, "pause", -1) == SEGUE_OK);
    REQUIRE(segue_snapshot_get_state(engine, scene, "pause", -1, &active, nullptr) == SEGUE_OK);
    CHECK(active == 0);

    CHECK(segue_snapshot_start(engine, scene, "paws", -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()) ==
          "segue_snapshot_start: " + dir + "/level.json: no snapshot 'paws' (the scene has: pause)");
    CHECK(segue_snapshot_stop(engine, scene, "pause", -2) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_snapshot_start(engine, scene, nullptr, -1) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_snapshot_get_state(engine, scene, "paws", -1, nullptr, nullptr) == SEGUE_ERROR_NOT_FOUND);
    CHECK(segue_snapshot_start(engine, segue_scene{99}, "pause", -1) == SEGUE_ERROR_INVALID_HANDLE);
    REQUIRE(segue_scene_unload(engine, scene, 0) == SEGUE_OK);
    CHECK(segue_snapshot_start(engine, scene, "pause", -1) == SEGUE_ERROR_STALE_HANDLE);
    segue_engine_destroy(engine);
}
