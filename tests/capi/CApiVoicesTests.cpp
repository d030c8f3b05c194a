// The C API's voices (capi/src/CApiVoices.cpp): stops at an exact frame with their fade, pitch and pan
// ramps, and every bad argument. The frames asserted are the ones the engine reports in its events.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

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
        const std::string dir = makeTempDir("capi-voices");
        writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, kRate); // 0.1 s
        REQUIRE(segue_sound_load(engine, (dir + "/dc.wav").c_str(), &dc) == SEGUE_OK);
    }
    ~Session() { segue_engine_destroy(engine); }
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    segue_voice play(int64_t startFrame, int32_t loop = 0) {
        segue_play_params p = segue_play_params_default();
        p.start_frame = startFrame;
        p.loop = loop;
        segue_voice v{};
        REQUIRE(segue_voice_play(engine, dc, &p, &v) == SEGUE_OK);
        return v;
    }
    std::vector<float> render(int64_t frames) {
        std::vector<float> out(size_t(frames) * 2);
        REQUIRE(segue_engine_render(engine, out.data(), frames) == SEGUE_OK);
        return out;
    }
    // The frame of the voice's end event (-1 when none arrived).
    int64_t endFrame(segue_voice voice) {
        segue_event events[64];
        int32_t n = 0;
        int64_t frame = -1;
        do {
            REQUIRE(segue_engine_read_events(engine, events, 64, &n) == SEGUE_OK);
            for (int32_t i = 0; i < n; ++i)
                if (events[i].type == SEGUE_EVENT_VOICE_ENDED && events[i].voice.id == voice.id)
                    frame = events[i].frame;
        } while (n == 64);
        return frame;
    }
};

} // namespace

TEST_CASE("C API voices: stop takes at_frame, then fade_frames", "[capi]") {
    // The order of every timed call: the value, at_frame, then the duration. Before it, segue_voice_stop
    // took (fade_frames, at_frame), and this stop ended at frame 480 + 1000.
    Session s;
    const segue_voice v = s.play(0, 1);
    REQUIRE(segue_voice_stop(s.engine, v, 1000, 480) == SEGUE_OK);
    s.render(4096);
    CHECK(s.endFrame(v) == 1000 + 480);
}

TEST_CASE("C API voices: a pitch step plays the sound an octave up, twice as fast", "[capi]") {
    Session s;
    const segue_voice v = s.play(0);
    REQUIRE(segue_voice_set_pitch(s.engine, v, 12.0, 0, 0) == SEGUE_OK);
    s.render(8192);
    CHECK(s.endFrame(v) == 2400); // 4800 source frames at a step of 2
    const segue_voice down = s.play(8192);
    REQUIRE(segue_voice_set_pitch(s.engine, down, -12.0, 8192, 0) == SEGUE_OK);
    s.render(16384);
    CHECK(s.endFrame(down) == 8192 + 9600);
}

TEST_CASE("C API voices: a pan ramp ends hard left with the right channel silent", "[capi]") {
    Session s;
    const segue_voice v = s.play(0, 1);
    const std::vector<float> centred = s.render(1024);
    REQUIRE(segue_voice_set_pan(s.engine, v, -1.0, 1024, 2048) == SEGUE_OK);
    const std::vector<float> out = s.render(4096);
    // Half-way through the ramp the right channel is between its centred level and 0; after it, exactly 0.
    const float rightCentred = centred[1023 * 2 + 1];
    const float rightMid = out[1024 * 2 + 1];
    CHECK(rightMid > 0.0f);
    CHECK(rightMid < rightCentred);
    CHECK(out[(4096 - 1) * 2 + 1] == 0.0f);
    CHECK(out[(4096 - 1) * 2] > rightCentred); // the power moved to the left
}

TEST_CASE("C API voices: bad arguments of the ramps, with their messages", "[capi]") {
    Session s;
    const segue_voice v = s.play(-1, 1);
    CHECK(segue_voice_set_pitch(s.engine, v, 49.0, -1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) == "segue_voice_set_pitch: semitones: expected -48..48, found 49");
    CHECK(segue_voice_set_pitch(s.engine, v, std::nan(""), -1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_set_pan(s.engine, v, 1.5, -1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) == "segue_voice_set_pan: pan: expected -1..1, found 1.5");
    CHECK(segue_voice_set_pan(s.engine, v, 0.5, -2, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_set_pan(s.engine, v, 0.5, -1, -2) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) == "segue_voice_set_pan: ramp_frames: expected >= -1, found -2");
    CHECK(segue_voice_stop(s.engine, v, -1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) == "segue_voice_stop: fade_frames: expected >= 0, found -1");
    CHECK(segue_voice_set_pitch(s.engine, segue_voice{0}, 0.0, -1, -1) == SEGUE_ERROR_INVALID_HANDLE);
    CHECK(segue_voice_set_pan(s.engine, segue_voice{v.id + 100}, 0.0, -1, -1) == SEGUE_ERROR_INVALID_HANDLE);
    REQUIRE(segue_voice_stop(s.engine, v, -1, 0) == SEGUE_OK);
    s.render(1024);
    CHECK(segue_voice_set_pitch(s.engine, v, 0.0, -1, -1) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_voice_set_pan(s.engine, v, 0.0, -1, -1) == SEGUE_ERROR_STALE_HANDLE);
}
