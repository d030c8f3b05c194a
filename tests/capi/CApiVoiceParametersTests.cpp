// The C API's voice parameters (capi/src/CApiVoiceParameters.cpp): a voice the game starts of a scene's
// sound gets its own value, its gain follows the curve frame-exact, every refusal with its code and
// message, and the bookkeeping of 10,000 voices started and ended is freed.
#include "segue/segue.h"

#include "CApiEngine.h"
#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using segue::test::makeTempDir;
using segue::test::writeBytes;
using segue::test::writeWav;

namespace {

struct Session {
    std::string dir = makeTempDir("capi-voice-parameters");
    segue_engine* engine = nullptr;
    segue_scene scene{};
    segue_sound dc{}, blip{};
    Session() {
        writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, 48000);
        writeWav(dir + "/blip.wav", std::vector<float>(300, 0.1f), 1, 48000);
        writeBytes(dir + "/level.json", R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "dc", "file": "dc.wav"}, {"id": "blip", "file": "blip.wav"}],
  "parameters": [{"id": "rpm", "scope": "voice", "min": 0, "max": 100, "seek_per_s": 50,
                  "targets": [{"sound": "dc", "property": "gain_db", "curve": [[0, -20], [100, 0]]},
                              {"sound": "blip", "property": "pitch_semitones", "curve": [[0, 0], [100, 12]]}]},
                 {"id": "speed", "min": 0, "max": 1}]})");
        segue_engine_config config = segue_engine_config_default();
        config.sample_rate = 48000;
        config.block_frames = 512;
        REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
        REQUIRE(segue_scene_load(engine, (dir + "/level.json").c_str(), &scene) == SEGUE_OK);
        REQUIRE(segue_sound_find(engine, scene, "dc", &dc) == SEGUE_OK);
        REQUIRE(segue_sound_find(engine, scene, "blip", &blip) == SEGUE_OK);
    }
    ~Session() { segue_engine_destroy(engine); }
    segue_voice play(segue_sound sound, double pan, int64_t startFrame, bool loop) {
        segue_play_params params = segue_play_params_default();
        params.pan = pan;
        params.start_frame = startFrame;
        params.loop = loop ? 1 : 0;
        segue_voice voice{};
        REQUIRE(segue_voice_play(engine, sound, &params, &voice) == SEGUE_OK);
        return voice;
    }
    size_t tracked() const { return engine->scenes.begin()->second->timeline->trackedVoices(); }
};

} // namespace

TEST_CASE("C API voice parameters: each voice's gain follows its own value", "[capi]") {
    Session s;
    const segue_voice left = s.play(s.dc, -1.0, 0, true), right = s.play(s.dc, 1.0, 0, true);
    std::vector<float> out(size_t(60000) * 2);
    REQUIRE(segue_engine_render(s.engine, out.data(), 4800) == SEGUE_OK);
    // Both start at the default's -20 dB.
    CHECK(std::fabs(out[4799 * 2] - 0.25 * 0.1) < 1e-7);
    CHECK(std::fabs(out[4799 * 2 + 1] - 0.25 * 0.1) < 1e-7);
    double value = -1.0;
    REQUIRE(segue_voice_get_parameter(s.engine, left, "rpm", &value) == SEGUE_OK);
    CHECK(value == 0.0);
    // 0 -> 100 at 50 per second from frame 9,600: 96,000 frames; the right voice keeps 0.
    REQUIRE(segue_voice_set_parameter(s.engine, left, "rpm", 100.0, 9600) == SEGUE_OK);
    REQUIRE(segue_voice_get_parameter(s.engine, left, "rpm", &value) == SEGUE_OK);
    CHECK(value == 100.0);
    REQUIRE(segue_voice_get_parameter(s.engine, right, "rpm", &value) == SEGUE_OK);
    CHECK(value == 0.0);
    REQUIRE(segue_engine_render(s.engine, out.data(), 60000) == SEGUE_OK); // frames 4,800 .. 64,800
    const auto at = [&](int64_t frame, int channel) {
        return double(out[size_t(frame - 4800) * 2 + size_t(channel)]);
    };
    CHECK(std::fabs(at(9000, 0) / at(9000, 1) - 1.0) < 1e-6);
    for (int64_t g = 9600; g < 64800; g += 64 * 40) {
        const double rpm = 100.0 * double(g - 9600) / 96000.0;
        INFO("frame " << g);
        CHECK(std::fabs(at(g, 0) / at(g, 1) / std::pow(10.0, 20.0 * rpm / 100.0 / 20.0) - 1.0) < 1e-6);
    }
    CHECK(std::fabs(at(64000, 1) - 0.025) < 1e-7);
}

TEST_CASE("C API voice parameters: every refusal with its code and message", "[capi]") {
    Session s;
    const segue_voice car = s.play(s.dc, 0.0, -1, true);
    const std::string file = s.dir + "/level.json";
    CHECK(segue_voice_set_parameter(s.engine, car, "rmp", 1.0, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()) == "segue_voice_set_parameter: " + file +
                                                 ": no voice parameter 'rmp' on voice " +
                                                 std::to_string(car.id) + " (sound 'dc' has: rpm)");
    CHECK(segue_voice_set_parameter(s.engine, car, "rpm", 150.0, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) ==
          "segue_voice_set_parameter: " + file + ": voice parameter 'rpm': expected 0 to 100, found 150");
    CHECK(segue_voice_set_parameter(s.engine, car, "speed", 0.5, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(segue_last_error(), Contains("game parameter 'speed' is global"));
    CHECK(segue_parameter_set(s.engine, s.scene, "rpm", 1.0, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(segue_last_error(), Contains("'rpm' has \"scope\": \"voice\": set it on a voice"));
    CHECK(segue_voice_set_parameter(s.engine, car, "rpm", 1.0, -2) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_set_parameter(s.engine, car, nullptr, 1.0, -1) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_voice_get_parameter(s.engine, car, "rpm", nullptr) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_voice_set_parameter(s.engine, segue_voice{0}, "rpm", 1.0, -1) == SEGUE_ERROR_INVALID_HANDLE);
    CHECK(segue_voice_set_parameter(s.engine, segue_voice{9999}, "rpm", 1.0, -1) ==
          SEGUE_ERROR_INVALID_HANDLE);
    // A voice of a sound loaded by the game has none; a global name says it is global.
    segue_sound own{};
    REQUIRE(segue_sound_load(s.engine, (s.dir + "/blip.wav").c_str(), &own) == SEGUE_OK);
    const segue_voice other = s.play(own, 0.0, -1, true);
    CHECK(segue_voice_set_parameter(s.engine, other, "rpm", 1.0, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK_THAT(segue_last_error(),
               Contains("voice " + std::to_string(other.id) + " has no voice parameters"));
    CHECK(segue_voice_set_parameter(s.engine, other, "speed", 1.0, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(segue_last_error(), Contains("'speed' is global"));
    // An ended voice.
    REQUIRE(segue_voice_stop(s.engine, car, -1, 0) == SEGUE_OK);
    std::vector<float> out(size_t(2048) * 2);
    REQUIRE(segue_engine_render(s.engine, out.data(), 2048) == SEGUE_OK);
    REQUIRE(segue_engine_update(s.engine) == SEGUE_OK);
    CHECK(segue_voice_set_parameter(s.engine, car, "rpm", 1.0, -1) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(std::string(segue_last_error()) ==
          "segue_voice_set_parameter: voice " + std::to_string(car.id) + " has ended already");
    double value = 0.0;
    CHECK(segue_voice_get_parameter(s.engine, car, "rpm", &value) == SEGUE_ERROR_STALE_HANDLE);
}

TEST_CASE("C API voice parameters: 10,000 voices started and ended leave no bookkeeping", "[capi][soak]") {
    Session s;
    const size_t before = s.tracked();
    std::vector<float> out(size_t(1024) * 2);
    int64_t frame = 0;
    size_t peak = 0;
    for (int round = 0; round < 200; ++round) {
        for (int i = 0; i < 50; ++i) {
            const segue_voice v = s.play(s.blip, 0.0, frame, false);
            if (i % 2 == 0) REQUIRE(segue_voice_set_parameter(s.engine, v, "rpm", 100.0, frame) == SEGUE_OK);
        }
        peak = std::max(peak, s.tracked());
        REQUIRE(segue_engine_render(s.engine, out.data(), 1024) == SEGUE_OK); // each 300-frame voice ends
        frame += 1024;
    }
    REQUIRE(segue_engine_render(s.engine, out.data(), 1024) == SEGUE_OK);
    segue_engine_stats stats{};
    REQUIRE(segue_engine_get_stats(s.engine, &stats) == SEGUE_OK);
    CHECK(stats.voices_started == 10000);
    CHECK(peak <= 100);
    CHECK(s.tracked() == before);
}
