// segue_engine_get_profile: voice counts, bus meters with names, the music's state, and its struct_size
// check. The meters are the engine's own (Engine::busMeter), read without a lock.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace {

segue_engine* offlineEngine() {
    segue_engine_config config = segue_engine_config_default();
    config.output = SEGUE_OUTPUT_OFFLINE;
    config.sample_rate = 48000;
    config.block_frames = 512;
    segue_engine* engine = nullptr;
    REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
    return engine;
}

segue_profile profileOf(segue_engine* engine) {
    segue_profile p{};
    p.struct_size = sizeof p;
    REQUIRE(segue_engine_get_profile(engine, &p) == SEGUE_OK);
    return p;
}

void render(segue_engine* engine, int64_t frames) {
    std::vector<float> out(size_t(frames) * 2);
    REQUIRE(segue_engine_render(engine, out.data(), frames) == SEGUE_OK);
}

const segue_profile_bus* findBus(const segue_profile& p, const char* name) {
    for (int32_t i = 0; i < p.bus_count; ++i)
        if (std::strcmp(p.buses[i].name, name) == 0) return &p.buses[i];
    return nullptr;
}

} // namespace

TEST_CASE("capi profile: meters and voices of a scene, named, before and after its tone starts",
          "[capi][profile]") {
    const std::string dir = segue::test::makeTempDir("capi-profile");
    segue::test::writeWav(dir + "/tone.wav", segue::test::sine(220.0, 48000, 48000), 1, 48000);
    std::ofstream(dir + "/level.json") << R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "tone", "file": "tone.wav"}],
  "buses": [{"id": "music", "gain_db": -6.0}, {"id": "sfx"}],
  "events": [{"time_s": 0.5, "play": "tone", "bus": "music", "loop": true}]})";
    segue_engine* engine = offlineEngine();
    segue_scene scene{};
    REQUIRE(segue_scene_load(engine, (dir + "/level.json").c_str(), &scene) == SEGUE_OK);

    segue_profile wrong{};
    wrong.struct_size = sizeof wrong - 8;
    CHECK(segue_engine_get_profile(engine, &wrong) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_engine_get_profile(engine, nullptr) == SEGUE_ERROR_NULL_POINTER);

    render(engine, 12000); // 0.25 s: nothing plays yet
    segue_profile p = profileOf(engine);
    CHECK(p.rendered_frames == 12000);
    CHECK(p.bus_total == 3);
    REQUIRE(p.bus_count == 3);
    CHECK(std::strcmp(p.buses[0].name, "master") == 0);
    CHECK(p.buses[0].scene.id == 0);
    REQUIRE(findBus(p, "music") != nullptr);
    REQUIRE(findBus(p, "sfx") != nullptr);
    CHECK(findBus(p, "music")->scene.id == scene.id);
    CHECK(p.buses[0].peak == 0.0f);
    CHECK(p.voices_real == 0);
    CHECK(p.music_scene.id == 0); // no "music" section

    render(engine, 24000); // to 0.75 s: the tone plays from 0.5 s
    p = profileOf(engine);
    CHECK(p.voices_real == 1);
    CHECK(p.voices_virtual == 0);
    CHECK(p.voices_started == 1);
    // 0.5 x equal-power centre pan (0.7071) x -6 dB on "music": 0.177 at the master.
    const double expected = 0.5 * std::sqrt(0.5) * std::pow(10.0, -6.0 / 20.0);
    CHECK(p.buses[0].peak == Approx(expected).margin(0.003));
    CHECK(p.buses[0].rms > 0.0f);
    CHECK(findBus(p, "music")->peak > 0.1f);
    CHECK(findBus(p, "sfx")->peak == 0.0f);
    segue_engine_destroy(engine);
}

TEST_CASE("capi profile: the music's category and cue, as segue_music_current gives them",
          "[capi][profile]") {
    segue_engine* engine = offlineEngine();
    segue_scene scene{};
    REQUIRE(segue_scene_load(engine, SEGUE_SOURCE_DIR "/content/score.json", &scene) == SEGUE_OK);
    render(engine, 48000);
    const segue_profile p = profileOf(engine);
    char category[64] = {}, cue[64] = {};
    REQUIRE(segue_music_current(engine, scene, category, 64, cue, 64) == SEGUE_OK);
    CHECK(p.music_scene.id == scene.id);
    CHECK(std::string(p.music_cue) == cue);
    CHECK(std::string(p.music_category) == category);
    CHECK(std::string(p.music_cue).rfind("explore-", 0) == 0);
    CHECK(p.bus_total > 1);
    CHECK(p.buses[0].peak > 0.0f);
    CHECK(p.voices_real >= 1);
    segue_engine_destroy(engine);
}
