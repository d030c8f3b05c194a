// The C API's 3D voices and listeners (capi/src/CApiSpatial.cpp): a 3D play at a distance and its level
// against the distance model, a move, occlusion and a listener moved and disabled at exact frames, and
// every bad argument with its code and message.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

using Catch::Matchers::Contains;
using segue::test::makeTempDir;
using segue::test::writeWav;

namespace {

constexpr int kRate = 48000;

struct Session {
    segue_engine* engine = nullptr;
    segue_sound dc{};
    Session() {
        segue_engine_config config = segue_engine_config_default();
        config.output = SEGUE_OUTPUT_OFFLINE;
        config.sample_rate = kRate;
        config.block_frames = 256;
        REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
        const std::string dir = makeTempDir("capi-spatial");
        writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, kRate);
        REQUIRE(segue_sound_load(engine, (dir + "/dc.wav").c_str(), &dc) == SEGUE_OK);
    }
    ~Session() { segue_engine_destroy(engine); }
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;
    std::vector<float> render(int64_t frames) {
        std::vector<float> out(size_t(frames) * 2);
        REQUIRE(segue_engine_render(engine, out.data(), frames) == SEGUE_OK);
        return out;
    }
};

std::string lastError() {
    return segue_last_error();
}

} // namespace

TEST_CASE("C API 3D: a voice 8 m ahead, moved, occluded, and its listener turned and disabled", "[capi]") {
    Session s;
    segue_play_params p = segue_play_params_default();
    p.loop = 1;
    p.start_frame = 0;
    segue_voice_3d spatial = segue_voice_3d_default();
    CHECK(spatial.distance_model == SEGUE_DISTANCE_INVERSE_CLAMPED);
    CHECK(spatial.doppler_factor == 1.0);
    spatial.position = {0.0, 0.0, -8.0};
    spatial.doppler_factor = 0.0; // levels without the travel delay
    segue_voice voice{};
    REQUIRE(segue_voice_play_3d(s.engine, s.dc, &p, &spatial, &voice) == SEGUE_OK);
    std::vector<float> out = s.render(4800);
    // inverse_clamped, r 1, k 1: 1 / 8; straight ahead on stereo: sqrt(1/2) each side.
    const double ahead = 0.25 / 8.0 * std::sqrt(0.5);
    CHECK(std::fabs(out[4000 * 2] - ahead) < 1e-6);
    CHECK(std::fabs(out[4000 * 2 + 1] - ahead) < 1e-6);
    // Moved to 4 m at frame 4,800, standing still: it glides there over one update interval (the 4,800
    // frames since its play), then stays: 1 / 4 from frame 9,600.
    REQUIRE(segue_voice_set_3d(s.engine, voice, {0.0, 0.0, -4.0}, {0, 0, 0}, {0, 0, 0}, 4800) == SEGUE_OK);
    out = s.render(7200);                                     // to 12,000
    const double glide = 8.0 + (4.0 - 8.0) * 2400.0 / 4800.0; // half-way at frame 7,200
    CHECK(std::fabs(out[2400 * 2] - 0.25 / glide * std::sqrt(0.5)) < 1e-5);
    CHECK(std::fabs(out[7000 * 2] - 0.25 / 4.0 * std::sqrt(0.5)) < 1e-6);
    // Occluded fully at frame 12,000 over 480 frames: the default -18 dB (the 1000 Hz low-pass passes DC).
    REQUIRE(segue_voice_set_occlusion(s.engine, voice, 1.0, 0.0, 12000, 480) == SEGUE_OK);
    out = s.render(4800); // to 16,800
    CHECK(std::fabs(out[4700 * 2] - 0.25 / 4.0 * std::sqrt(0.5) * std::pow(10.0, -18.0 / 20.0)) < 1e-5);
    // The listener turns to face +x at 16,800: the voice is then 90 degrees to its left, all in the left
    // speaker (stereo holds a source beyond +30 degrees at that speaker).
    REQUIRE(segue_voice_set_occlusion(s.engine, voice, 0.0, 0.0, 16800, 0) == SEGUE_OK);
    REQUIRE(segue_listener_set(s.engine, 0, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 16800) == SEGUE_OK);
    out = s.render(4800); // to 21,600
    CHECK(std::fabs(out[4700 * 2] - 0.25 / 4.0) < 1e-5);
    CHECK(std::fabs(out[4700 * 2 + 1]) < 1e-6);
    // No listener: silent.
    REQUIRE(segue_listener_enable(s.engine, 0, 0, 21600) == SEGUE_OK);
    out = s.render(4800);
    CHECK(out[4700 * 2] == 0.0f);
    CHECK(out[4700 * 2 + 1] == 0.0f);
}

TEST_CASE("C API 3D: every refusal names what is wrong", "[capi]") {
    Session s;
    segue_play_params p = segue_play_params_default();
    segue_voice_3d spatial = segue_voice_3d_default();
    segue_voice voice{};
    CHECK(segue_voice_play_3d(s.engine, s.dc, &p, nullptr, &voice) == SEGUE_ERROR_NULL_POINTER);
    CHECK(lastError() == "segue_voice_play_3d: spatial is NULL");
    segue_voice_3d wrong = spatial;
    wrong.struct_size = 8;
    CHECK(segue_voice_play_3d(s.engine, s.dc, &p, &wrong, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(lastError(), Contains("segue_voice_play_3d: spatial.struct_size: expected"));
    wrong = spatial;
    wrong.distance_model = 9;
    CHECK(segue_voice_play_3d(s.engine, s.dc, &p, &wrong, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() ==
          "segue_voice_play_3d: spatial.distance_model: expected 0 .. 6 (SEGUE_DISTANCE_*), found 9");
    wrong = spatial;
    wrong.position.y = std::nan("");
    CHECK(segue_voice_play_3d(s.engine, s.dc, &p, &wrong, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(lastError(), Contains("segue_voice_play_3d: ") && Contains("position"));
    wrong = spatial;
    wrong.max_distance_m = 0.5;
    CHECK(segue_voice_play_3d(s.engine, s.dc, &p, &wrong, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
    wrong = spatial;
    wrong.occluded_gain_db = 3.0;
    CHECK(segue_voice_play_3d(s.engine, s.dc, &p, &wrong, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_voice_play_3d: spatial.occluded_gain_db: expected -120 .. 0, found 3");

    // A 2D voice takes no 3D commands; a 3D one refuses NaN and out-of-range values.
    segue_voice flat{};
    p.loop = 1;
    REQUIRE(segue_voice_play(s.engine, s.dc, &p, &flat) == SEGUE_OK);
    CHECK(segue_voice_set_3d(s.engine, flat, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(lastError(), Contains("segue_voice_set_3d: "));
    REQUIRE(segue_voice_play_3d(s.engine, s.dc, &p, &spatial, &voice) == SEGUE_OK);
    CHECK(segue_voice_set_3d(s.engine, voice, {std::nan(""), 0, 0}, {0, 0, 0}, {0, 0, 0}, -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_set_3d(s.engine, voice, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, -2) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_set_occlusion(s.engine, voice, 1.5, 0.0, -1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(lastError(), Contains("segue_voice_set_occlusion: occlusion"));
    CHECK(segue_voice_set_occlusion(s.engine, voice, 0.5, 0.0, -1, -2) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_set_3d(s.engine, segue_voice{9999}, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, -1) ==
          SEGUE_ERROR_INVALID_HANDLE);
    REQUIRE(segue_voice_stop(s.engine, voice, -1, 0) == SEGUE_OK);
    s.render(1024);
    REQUIRE(segue_engine_update(s.engine) == SEGUE_OK);
    CHECK(segue_voice_set_3d(s.engine, voice, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, -1) ==
          SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_voice_set_occlusion(s.engine, voice, 0.5, 0.0, -1, -1) == SEGUE_ERROR_STALE_HANDLE);

    // Listeners: an index out of range, a zero or parallel orientation.
    CHECK(segue_listener_set(s.engine, 4, {0, 0, 0}, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK_THAT(lastError(), Contains("segue_listener_set: ") && Contains("4"));
    CHECK(segue_listener_set(s.engine, 0, {0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {0, 2, 0}, -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_listener_set(s.engine, 0, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 1, 0}, -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_listener_enable(s.engine, -1, 1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_listener_enable(s.engine, 1, 1, -3) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_listener_enable(s.engine, 1, 1, -1) == SEGUE_OK);
}
