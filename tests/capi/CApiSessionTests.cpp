// The C API through a game's life: scenes as instances on one engine, unloads that leave nothing behind,
// asynchronous loads, and every lost command or event reported. Each test failed before its fix.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

using segue::test::makeTempDir;
using segue::test::sine;
using segue::test::writeWav;

namespace {

struct Engine {
    segue_engine* engine = nullptr;
    explicit Engine(segue_output output = SEGUE_OUTPUT_OFFLINE, int32_t eventCapacity = 4096) {
        segue_engine_config config = segue_engine_config_default();
        config.output = output;
        config.sample_rate = 48000;
        config.block_frames = 512;
        config.event_capacity = eventCapacity;
        REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
    }
    ~Engine() { segue_engine_destroy(engine); }
    segue_engine_usage usage() const {
        segue_engine_usage u{};
        u.struct_size = sizeof u;
        REQUIRE(segue_engine_get_usage(engine, &u) == SEGUE_OK);
        return u;
    }
    void render(int64_t frames) const {
        std::vector<float> out(size_t(frames) * 2);
        REQUIRE(segue_engine_render(engine, out.data(), frames) == SEGUE_OK);
    }
};

// A folder with a looped tone, a short click and a scene of `buses` buses (one "music") whose timeline
// starts the loop at 0.1 s on "music".
std::string writeLevel(const std::string& tag, int buses = 2) {
    const std::string dir = makeTempDir(tag);
    writeWav(dir + "/loop.wav", sine(220.0, 48000, 24000), 1, 48000);
    writeWav(dir + "/click.wav", sine(2000.0, 48000, 480), 1, 48000);
    std::string busList = R"({"id": "music", "gain_db": -6.0})";
    for (int i = 1; i < buses; ++i)
        busList += R"(, {"id": "bus)" + std::to_string(i) +
                   R"(", "inserts": [{"type": "gain", "params": {"gain_db": -3.0}}]})";
    std::ofstream(dir + "/level.json") << R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "loop", "file": "loop.wav"}, {"id": "click", "file": "click.wav"}],
  "buses": [)" << busList << R"(],
  "events": [{"time_s": 0.1, "play": "loop", "bus": "music", "loop": true}]})";
    return dir + "/level.json";
}

int count(const std::vector<segue_event>& events, segue_event_type type, segue_end_reason reason = -1) {
    int n = 0;
    for (const segue_event& e : events)
        n += e.type == type && (reason < 0 || e.reason == reason) ? 1 : 0;
    return n;
}

std::vector<segue_event> readAll(segue_engine* engine) {
    std::vector<segue_event> all;
    segue_event events[64];
    for (;;) {
        int32_t n = 0;
        REQUIRE(segue_engine_read_events(engine, events, 64, &n) == SEGUE_OK);
        all.insert(all.end(), events, events + n);
        if (n < 64) return all;
    }
}

} // namespace

TEST_CASE("capi session: an 8-bus scene loads and unloads 200 times on one engine", "[capi][session]") {
    Engine e;
    const std::string level = writeLevel("capi-8bus", 8);
    for (int cycle = 0; cycle < 200; ++cycle) {
        segue_scene scene{};
        INFO("cycle " << cycle << ": " << segue_last_error());
        REQUIRE(segue_scene_load(e.engine, level.c_str(), &scene) == SEGUE_OK); // the 8th load used to fail
        e.render(2400);
        REQUIRE(segue_scene_unload(e.engine, scene, 480) == SEGUE_OK);
        e.render(2400);
        REQUIRE(e.usage().buses == 1);
        REQUIRE(e.usage().voices == 0);
    }
}

TEST_CASE("capi session: an unload right after load leaves no voice, even with plays sent ahead",
          "[capi][session]") {
    // Real time: the null output renders on its own thread and the timeline is sent 200 ms ahead.
    Engine e(SEGUE_OUTPUT_NULL);
    const std::string level = writeLevel("capi-unload");
    segue_scene scene{};
    REQUIRE(segue_scene_load(e.engine, level.c_str(), &scene) == SEGUE_OK);
    REQUIRE(segue_engine_update(e.engine) == SEGUE_OK); // sends the play at 0.1 s ahead
    REQUIRE(segue_scene_unload(e.engine, scene, 240) == SEGUE_OK);
    int64_t unloadedAt = 0;
    REQUIRE(segue_engine_rendered_frames(e.engine, &unloadedAt) == SEGUE_OK);
    // Until half a second more has been heard (the old engine still played the loop 2 s later).
    for (int64_t frames = unloadedAt; frames < unloadedAt + 24000;) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        REQUIRE(segue_engine_update(e.engine) == SEGUE_OK);
        REQUIRE(segue_engine_rendered_frames(e.engine, &frames) == SEGUE_OK);
    }
    REQUIRE(segue_engine_update(e.engine) == SEGUE_OK);
    CHECK(e.usage().voices == 0);
    CHECK(e.usage().buses == 1);
    CHECK(e.usage().scenes_unloading == 0);
    segue_engine_stats stats{};
    REQUIRE(segue_engine_get_stats(e.engine, &stats) == SEGUE_OK);
    CHECK(stats.voices_started == 0); // cancelled before it started
}

TEST_CASE("capi session: two instances of one scene side by side, and unloading one leaves the other playing",
          "[capi][session]") {
    Engine e;
    const std::string level = writeLevel("capi-instances");
    segue_scene first{}, second{};
    REQUIRE(segue_scene_load(e.engine, level.c_str(), &first) == SEGUE_OK);
    REQUIRE(segue_scene_load(e.engine, level.c_str(), &second) == SEGUE_OK); // both have a bus "music"
    e.render(9600);
    CHECK(e.usage().voices == 2);
    segue_bus bus{};
    CHECK(segue_bus_find(e.engine, "music", &bus) == SEGUE_ERROR_INVALID_ARGUMENT); // ambiguous
    segue_bus firstMusic{}, secondMusic{};
    REQUIRE(segue_scene_bus_find(e.engine, first, "music", &firstMusic) == SEGUE_OK);
    REQUIRE(segue_scene_bus_find(e.engine, second, "music", &secondMusic) == SEGUE_OK);
    CHECK(firstMusic.id != secondMusic.id);

    REQUIRE(segue_scene_unload(e.engine, first, 4800) == SEGUE_OK);
    segue_scene again{};
    REQUIRE(segue_scene_load(e.engine, level.c_str(), &again) == SEGUE_OK); // while the first still fades
    e.render(24000);
    const auto events = readAll(e.engine);
    CHECK(count(events, SEGUE_EVENT_VOICE_ENDED, SEGUE_END_SCENE_UNLOADED) == 1);
    CHECK(count(events, SEGUE_EVENT_VOICE_ENDED) == 1); // the second instance's voice plays on
    CHECK(e.usage().voices == 2);
    CHECK(e.usage().buses == 1 + 2 * 2);
    CHECK(segue_bus_set_gain(e.engine, firstMusic, -3.0, -1, -1) == SEGUE_ERROR_STALE_HANDLE);
}

TEST_CASE("capi session: voice arguments out of range are refused", "[capi][session]") {
    Engine e;
    const std::string dir = makeTempDir("capi-args");
    writeWav(dir + "/tone.wav", sine(440.0, 48000, 4800), 1, 48000);
    segue_sound sound{};
    REQUIRE(segue_sound_load(e.engine, (dir + "/tone.wav").c_str(), &sound) == SEGUE_OK);
    segue_play_params params = segue_play_params_default();
    segue_voice voice{};
    params.gain_db = 1000.0; // used to play at +inf
    CHECK(segue_voice_play(e.engine, sound, &params, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()).find("gain_db: expected -300..24, found 1000") !=
          std::string::npos);
    params.gain_db = 0.0;
    params.pitch_semitones = 100.0;
    CHECK(segue_voice_play(e.engine, sound, &params, &voice) == SEGUE_ERROR_INVALID_ARGUMENT);
}

TEST_CASE("capi session: events beyond event_capacity are reported by SEGUE_EVENT_OVERFLOW",
          "[capi][session]") {
    Engine e(SEGUE_OUTPUT_OFFLINE, 8);
    const std::string dir = makeTempDir("capi-overflow");
    writeWav(dir + "/click.wav", sine(2000.0, 48000, 64), 1, 48000);
    segue_sound sound{};
    REQUIRE(segue_sound_load(e.engine, (dir + "/click.wav").c_str(), &sound) == SEGUE_OK);
    for (int i = 0; i < 20; ++i) {
        segue_voice voice{};
        REQUIRE(segue_voice_play(e.engine, sound, nullptr, &voice) == SEGUE_OK);
    }
    e.render(4096); // 20 starts and 20 ends into a queue of 8
    const auto events = readAll(e.engine);
    int64_t reported = 0;
    for (const segue_event& ev : events)
        reported += ev.type == SEGUE_EVENT_OVERFLOW ? ev.count : 0;
    segue_engine_stats stats{};
    REQUIRE(segue_engine_get_stats(e.engine, &stats) == SEGUE_OK);
    CHECK(stats.events_dropped == 40 - 7);
    CHECK(reported == stats.events_dropped); // every drop said
    CHECK(e.usage().voices == 0);            // and the voices are gone all the same
}

TEST_CASE("capi session: a sound loaded asynchronously plays without waiting", "[capi][session]") {
    Engine e;
    const std::string dir = makeTempDir("capi-async");
    writeWav(dir + "/tone.wav", sine(440.0, 48000, 48000), 1, 48000);
    segue_sound sound{};
    REQUIRE(segue_sound_load_async(e.engine, (dir + "/tone.wav").c_str(), &sound) == SEGUE_OK);
    segue_play_params params = segue_play_params_default();
    params.start_frame = 1000;
    segue_voice voice{};
    REQUIRE(segue_voice_play(e.engine, sound, &params, &voice) == SEGUE_OK);
    int32_t playing = 0;
    REQUIRE(segue_voice_playing(e.engine, voice, &playing) == SEGUE_OK);
    CHECK(playing == 1);
    e.render(4096); // offline: the render waits for the sound before the block that needs it
    segue_sound_state state = 0;
    REQUIRE(segue_sound_state_get(e.engine, sound, &state) == SEGUE_OK);
    CHECK(state == SEGUE_SOUND_READY);
    const auto events = readAll(e.engine);
    bool started = false;
    for (const segue_event& ev : events)
        if (ev.type == SEGUE_EVENT_VOICE_STARTED && ev.voice.id == voice.id) started = ev.frame == 1000;
    CHECK(started);

    segue_sound missing{};
    REQUIRE(segue_sound_load_async(e.engine, (dir + "/missing.wav").c_str(), &missing) == SEGUE_OK);
    CHECK(segue_sound_wait(e.engine, missing) == SEGUE_ERROR_FILE_NOT_FOUND);
    CHECK(std::string(segue_last_error()).find("missing.wav") != std::string::npos);
    REQUIRE(segue_sound_state_get(e.engine, missing, &state) == SEGUE_OK);
    CHECK(state == SEGUE_SOUND_FAILED);
}

TEST_CASE("capi session: two engines on two control threads load plug-in scenes at once", "[capi][session]") {
    // The plug-in registry is process-wide: both threads instantiate through it at the same time.
    const std::string dir = makeTempDir("capi-two-threads");
    writeWav(dir + "/loop.wav", sine(220.0, 48000, 24000), 1, 48000);
    std::ofstream(dir + "/fx.json") << R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "loop", "file": "loop.wav"}],
  "buses": [{"id": "fx", "inserts": [{"type": "plugin", "id": "org.segue.filter"}, {"type": "plugin", "id": "org.segue.reverb"}]}],
  "events": [{"time_s": 0.0, "play": "loop", "bus": "fx", "loop": true}]})";
    const auto run = [&](int* loads) {
        Engine e;
        for (int i = 0; i < 20; ++i) {
            segue_scene scene{};
            if (segue_scene_load(e.engine, (dir + "/fx.json").c_str(), &scene) != SEGUE_OK) return;
            e.render(2048);
            if (segue_scene_unload(e.engine, scene, 0) != SEGUE_OK) return;
            ++*loads;
        }
    };
    int a = 0, b = 0;
    std::thread first(run, &a), second(run, &b);
    first.join();
    second.join();
    CHECK(a == 20);
    CHECK(b == 20);
}
