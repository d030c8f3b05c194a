// The C API (segue.h) against the C++ API it wraps: bit-identical renders, error codes and messages,
// events with exact frames, handles.
#include "segue/segue.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Drivers.h"
#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"
#include "segue/plugins/PluginScene.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

const std::string kSource = SEGUE_SOURCE_DIR;
const std::string kScratch = std::string(SEGUE_BINARY_DIR) + "/tests/capi-scratch";

std::string scratchPath(const std::string& name) {
    std::filesystem::create_directories(kScratch);
    return kScratch + "/" + name;
}

// The C++ render of a scene, the way `segue render` does it (SceneSetup.cpp + renderOffline), as floats.
std::vector<float> renderWithCpp(const std::string& scenePath, double seconds, int sampleRate) {
    segue::music::registerSceneExtensions();
    segue::music::registerBankSceneExtension();
    segue::plugins::registerSceneTypes();
    auto desc = segue::loadSceneFile(scenePath, sampleRate);
    REQUIRE(desc.ok());
    segue::EngineConfig config;
    config.sampleRate = desc->sampleRate;
    config.outputChannels = desc->outputChannels;
    config.blockFrames = 512;
    config.interpolation = desc->interpolation;
    config.renderMode = segue::RenderMode::Offline;
    config.voiceCapacity = 256;
    auto engine = segue::Engine::create(config);
    REQUIRE(engine.ok());
    auto instance = segue::applyScene(**engine, *desc);
    REQUIRE(instance.ok());
    segue::SceneTimeline timeline(*desc, *instance);
    segue::OfflineRenderOptions options;
    options.outputPath = scratchPath(std::filesystem::path(scenePath).stem().string() + ".cpp.wav");
    options.writer.format = segue::FileFormat::Wav;
    options.writer.sampleFormat = segue::SampleFormat::Float32;
    options.seconds = seconds;
    auto summary = segue::renderOffline(**engine, &timeline, options);
    REQUIRE(summary.ok());
    auto decoded = segue::decodeAudioFile(options.outputPath);
    REQUIRE(decoded.ok());
    return decoded->samples;
}

struct CEngine {
    segue_engine* engine = nullptr;
    explicit CEngine(int sampleRate, int blockFrames = 512) {
        segue_engine_config config = segue_engine_config_default();
        config.sample_rate = sampleRate;
        config.block_frames = blockFrames;
        REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
    }
    ~CEngine() { segue_engine_destroy(engine); }
};

// Renders `frames` through the C API in calls of `chunk` frames.
std::vector<float> renderWithC(segue_engine* engine, int64_t frames, int64_t chunk) {
    std::vector<float> out(size_t(frames) * 2);
    for (int64_t done = 0; done < frames; done += chunk) {
        const int64_t n = std::min(chunk, frames - done);
        REQUIRE(segue_engine_render(engine, out.data() + done * 2, n) == SEGUE_OK);
    }
    return out;
}

std::vector<segue_event> readAll(segue_engine* engine) {
    std::vector<segue_event> all;
    segue_event events[64];
    for (;;) {
        int32_t count = 0;
        REQUIRE(segue_engine_read_events(engine, events, 64, &count) == SEGUE_OK);
        all.insert(all.end(), events, events + count);
        if (count < 64) return all;
    }
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path) << text;
}

} // namespace

TEST_CASE("capi: offline render is bit-identical to the C++ render of the same scene", "[capi]") {
    struct Case {
        const char* scene;
        int sampleRate;
        double seconds;
        int64_t chunk;
    };
    // demo: timeline, streams, inserts; score: the music engine; slots: banks. Odd chunk sizes too.
    const Case cases[] = {{"content/demo.json", 48000, 2.0, 48000},
                          {"content/score.json", 44100, 6.0, 997},
                          {"content/slots.json", 44100, 4.0, 4410}};
    for (const Case& c : cases) {
        INFO(c.scene);
        const std::string path = kSource + "/" + c.scene;
        const std::vector<float> expected = renderWithCpp(path, c.seconds, c.sampleRate);
        CEngine e(c.sampleRate);
        segue_scene scene{};
        REQUIRE(segue_scene_load(e.engine, path.c_str(), &scene) == SEGUE_OK);
        const int64_t frames = int64_t(expected.size() / 2);
        REQUIRE(frames == int64_t(std::llround(c.seconds * c.sampleRate)));
        const std::vector<float> actual = renderWithC(e.engine, frames, c.chunk);
        size_t firstDiff = actual.size();
        for (size_t i = 0; i < actual.size(); ++i)
            if (actual[i] != expected[i]) {
                firstDiff = i;
                break;
            }
        CHECK(firstDiff == actual.size()); // every sample equal
        float peak = 0.0f;
        for (float x : actual)
            peak = std::max(peak, std::fabs(x));
        CHECK(peak > 0.01f); // not two silences
    }
}

TEST_CASE("capi: a missing or malformed scene gives an error code and a message naming the file", "[capi]") {
    CEngine e(48000);
    segue_scene scene{};
    const std::string missing = kSource + "/content/not-there.json";
    CHECK(segue_scene_load(e.engine, missing.c_str(), &scene) == SEGUE_ERROR_FILE_NOT_FOUND);
    CHECK(std::string(segue_last_error()).find("not-there.json") != std::string::npos);
    CHECK(scene.id == 0);

    const std::string syntax = scratchPath("broken-syntax.json");
    writeText(syntax, "{\"segue_scene\": 1, \"sounds\": [\n");
    CHECK(segue_scene_load(e.engine, syntax.c_str(), &scene) == SEGUE_ERROR_SCENE_SYNTAX);
    CHECK(std::string(segue_last_error()).find("broken-syntax.json") != std::string::npos);

    const std::string schema = scratchPath("broken-schema.json");
    writeText(
        schema,
        R"({"segue_scene": 1, "sample_rate": 48000, "sounds": [], "buses": [{"id": "sfx", "gain_db": "loud"}]})");
    CHECK(segue_scene_load(e.engine, schema.c_str(), &scene) == SEGUE_ERROR_SCENE_SCHEMA);
    const std::string message = segue_last_error();
    CHECK(message.find("broken-schema.json") != std::string::npos);
    CHECK(message.find("/buses/0/gain_db") != std::string::npos);
    CHECK(scene.id == 0);

    // The engine still works after the failures, and a success clears the message.
    const std::string demo = kSource + "/content/demo.json";
    REQUIRE(segue_scene_load(e.engine, demo.c_str(), &scene) == SEGUE_OK);
    CHECK(std::string(segue_last_error()).empty());
    CHECK(scene.id == 1);
}

TEST_CASE("capi: handles, arguments and threads are checked", "[capi]") {
    CEngine e(44100);
    segue_scene scene{};
    const std::string score = kSource + "/content/score.json";
    REQUIRE(segue_scene_load(e.engine, score.c_str(), &scene) == SEGUE_OK);

    CHECK(segue_music_set_category(e.engine, segue_scene{7}, "battle", -1) == SEGUE_ERROR_INVALID_HANDLE);
    CHECK(segue_music_set_category(e.engine, scene, "boss", -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()).find("battle") != std::string::npos); // lists what exists
    CHECK(segue_music_set_category(e.engine, scene, "battle", -1) == SEGUE_OK);
    CHECK(segue_music_set_intensity(e.engine, scene, 1.5, -1, 0) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_music_trigger_stinger(e.engine, scene, "nope", -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(segue_bank_trigger(e.engine, scene, "coin", nullptr, -1) == SEGUE_ERROR_NOT_AVAILABLE);
    CHECK(segue_engine_render(e.engine, nullptr, 10) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_engine_render(e.engine, nullptr, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_voice_stop(e.engine, segue_voice{0}, -1, 0) == SEGUE_ERROR_INVALID_HANDLE);

    segue_engine_config bad = segue_engine_config_default();
    bad.sample_rate = 1000;
    segue_engine* none = nullptr;
    CHECK(segue_engine_create(&bad, &none) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()).find("sampleRate") != std::string::npos);
    CHECK(none == nullptr);
    bad = segue_engine_config_default();
    bad.struct_size = 8;
    CHECK(segue_engine_create(&bad, &none) == SEGUE_ERROR_INVALID_ARGUMENT);

    // [control] functions belong to the thread that created the engine.
    segue_result other = SEGUE_OK;
    std::thread([&] {
        float buffer[64];
        other = segue_engine_render(e.engine, buffer, 32);
    }).join();
    CHECK(other == SEGUE_ERROR_WRONG_THREAD);

    REQUIRE(segue_scene_unload(e.engine, scene, 0) == SEGUE_OK);
    CHECK(segue_music_set_category(e.engine, scene, "battle", -1) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_engine_render(reinterpret_cast<segue_engine*>(&other), nullptr, 0) ==
          SEGUE_ERROR_INVALID_HANDLE);
}

TEST_CASE("capi: events come back with exact frames", "[capi]") {
    // Music: the C API's beats and bars are the C++ music engine's, frame for frame: 120 bpm at 44.1 kHz
    // puts a beat every 22050 frames and a bar every 88200.
    CEngine e(44100);
    segue_scene scene{};
    const std::string score = kSource + "/content/score.json";
    REQUIRE(segue_scene_load(e.engine, score.c_str(), &scene) == SEGUE_OK);

    // A sound of our own on a frame of our choosing: it ends exactly its length later.
    const std::string kick = kSource + "/content/sounds/kick.wav";
    auto decoded = segue::decodeAudioFile(kick);
    REQUIRE(decoded.ok());
    REQUIRE(decoded->info.sampleRate == 44100);
    segue_sound sound{};
    REQUIRE(segue_sound_load(e.engine, kick.c_str(), &sound) == SEGUE_OK);
    segue_play_params params = segue_play_params_default();
    params.start_frame = 30001;
    segue_voice voice{};
    REQUIRE(segue_voice_play(e.engine, sound, &params, &voice) == SEGUE_OK);
    int32_t playing = 0;
    REQUIRE(segue_voice_playing(e.engine, voice, &playing) == SEGUE_OK);
    CHECK(playing == 1);

    const int64_t frames = 4 * 88200 + 100;
    (void)renderWithC(e.engine, frames, 1000);
    const std::vector<segue_event> events = readAll(e.engine);

    std::vector<int64_t> beats, bars;
    int64_t started = -1, ended = -1;
    for (const segue_event& event : events) {
        CHECK(event.frame < frames); // nothing before it is heard
        if (event.type == SEGUE_EVENT_BEAT) beats.push_back(event.frame);
        if (event.type == SEGUE_EVENT_BAR) bars.push_back(event.frame);
        if (event.voice.id == voice.id && event.type == SEGUE_EVENT_VOICE_STARTED) started = event.frame;
        if (event.voice.id == voice.id && event.type == SEGUE_EVENT_VOICE_ENDED) ended = event.frame;
    }
    CHECK(started == 30001);
    CHECK(ended == 30001 + decoded->info.frames);
    REQUIRE(segue_voice_playing(e.engine, voice, &playing) == SEGUE_OK);
    CHECK(playing == 0);
    CHECK(segue_voice_stop(e.engine, voice, -1, 0) == SEGUE_ERROR_STALE_HANDLE);

    REQUIRE(bars.size() >= 4);
    REQUIRE(beats.size() >= 16);
    for (size_t i = 1; i < bars.size(); ++i)
        CHECK(bars[i] - bars[i - 1] == 88200);
    for (size_t i = 1; i < beats.size(); ++i)
        CHECK(beats[i] - beats[i - 1] == 22050);

    // The same scene through the C++ API: the music engine reports the same bar frames.
    segue::music::registerSceneExtensions();
    auto desc = segue::loadSceneFile(score, 44100);
    REQUIRE(desc.ok());
    segue::EngineConfig config{.sampleRate = 44100, .renderMode = segue::RenderMode::Offline};
    auto engine = segue::Engine::create(config);
    REQUIRE(engine.ok());
    auto instance = segue::applyScene(**engine, *desc);
    REQUIRE(instance.ok());
    segue::SceneTimeline timeline(*desc, *instance);
    timeline.dispatch(**engine, frames);
    std::vector<int64_t> cppBars;
    for (const auto& event : segue::music::findMusicEngine(*instance)->takeEvents())
        if (event.type == segue::music::MusicEventType::Bar) cppBars.push_back(event.frame);
    CHECK(cppBars == bars);
}

TEST_CASE("capi: a state change and a stinger show up as events at their frames", "[capi]") {
    CEngine e(44100);
    segue_scene scene{};
    const std::string score = kSource + "/content/score.json";
    REQUIRE(segue_scene_load(e.engine, score.c_str(), &scene) == SEGUE_OK);
    (void)renderWithC(e.engine, 44100, 44100);
    REQUIRE(segue_music_set_category(e.engine, scene, "battle", -1) == SEGUE_OK);
    REQUIRE(segue_music_trigger_stinger(e.engine, scene, "discover", -1) == SEGUE_OK);
    // The same stinger again at once: it would land on the same sync frame, so the music rejects it and
    // says why in the event's detail.
    REQUIRE(segue_music_trigger_stinger(e.engine, scene, "discover", -1) == SEGUE_OK);
    (void)renderWithC(e.engine, 6 * 44100, 4410);
    bool transition = false, stinger = false;
    int rejected = 0;
    char state[32] = {0}, cue[32] = {0};
    for (const segue_event& event : readAll(e.engine)) {
        if (event.type == SEGUE_EVENT_TRANSITION && std::string(event.name).rfind("battle", 0) == 0) {
            transition = true;
            CHECK(event.frame % 22050 == 0); // on the beat grid
            CHECK(event.frame > 44100);
        }
        if (event.type == SEGUE_EVENT_STINGER_PLAYED) {
            stinger = true;
            CHECK(event.frame >= 44100);
        }
        if (event.type == SEGUE_EVENT_STINGER_REJECTED) {
            ++rejected;
            CHECK(std::string(event.name) == "discover");
            CHECK(std::string(event.detail) == "pending");
        }
        CHECK(event.scene.id ==
              (event.type >= SEGUE_EVENT_BEAT && event.type < SEGUE_EVENT_OVERFLOW ? scene.id : 0u));
    }
    CHECK(transition);
    CHECK(stinger);
    CHECK(rejected == 1);
    REQUIRE(segue_music_current(e.engine, scene, state, sizeof state, cue, sizeof cue) == SEGUE_OK);
    CHECK(std::string(state) == "battle");
    CHECK(std::string(cue).rfind("battle", 0) == 0);
}

TEST_CASE("capi: the output latency of a scene with a lookahead insert", "[capi]") {
    CEngine e(24000);
    int32_t latency = -1;
    REQUIRE(segue_engine_output_latency_frames(e.engine, &latency) == SEGUE_OK);
    CHECK(latency == 0);
    CHECK(segue_engine_output_latency_frames(e.engine, nullptr) == SEGUE_ERROR_NULL_POINTER);
    // Parallel compression with 6 ms of lookahead at 24 kHz: every path arrives 144 frames late.
    const std::string path = kSource + "/tests/golden/scenes/latency-parallel-compression.json";
    segue_scene scene{};
    REQUIRE(segue_scene_load(e.engine, path.c_str(), &scene) == SEGUE_OK);
    REQUIRE(segue_engine_output_latency_frames(e.engine, &latency) == SEGUE_OK);
    CHECK(latency == 144);
}

TEST_CASE("capi: segue_last_error names files in any script and is always valid UTF-8", "[capi][messages]") {
    CEngine e(48000);
    segue_scene scene{};
    const std::string e2 = "\xC3\xA9"; // é
    std::string accents;
    for (int i = 0; i < 62; ++i)
        accents += e2;
    // A folder with spaces, accents, CJK and emoji; a value cut to 60 characters on a character boundary.
    const std::string dir = scratchPath("niveau 1 - forêt 森 🎵");
    std::filesystem::create_directories(dir);
    const std::string path = dir + "/scène.json";
    writeText(path, R"({"segue_scene": 1, "sounds": [{"id": "鼓", "file": "鼓.wav", "stream": "musique )" +
                        accents + "\"}]}");
    CHECK(segue_scene_load(e.engine, path.c_str(), &scene) == SEGUE_ERROR_SCENE_SCHEMA);
    CHECK(std::string(segue_last_error()) ==
          "segue_scene_load: " + path +
              ": /sounds/0/stream: expected one of auto|memory|stream, found string "
              "\"musique " +
              accents.substr(0, 49 * 2) + "...\"");

    // A path that is not UTF-8 (Latin-1 "é"): shown as \xE9.
    const std::string latin1 = scratchPath("caf\xE9.json");
    CHECK(segue_scene_load(e.engine, latin1.c_str(), &scene) == SEGUE_ERROR_FILE_NOT_FOUND);
    const std::string message = segue_last_error();
    CHECK(message.find(scratchPath("caf\\xE9.json")) != std::string::npos);
    CHECK(message.find('\xE9') == std::string::npos);
}

// Found by the capi fuzz target (docs/reliability.md, "Findings"): a stop that reaches the audio thread
// before the voice's start is lost. The pending heap orders by frame, and a stop at -1 ("the next block")
// sorts before a start stamped at any frame >= 0: a start in the past (applied late) or at a later frame.
// It failed before the fix (the heap now stamps -1 with the block's frame, and a stop of a voice whose
// start is still waiting cancels that start).
TEST_CASE("capi: a stop sent before the voice's start has applied still stops it", "[capi]") {
    CEngine e(48000, 256);
    segue_scene scene{};
    REQUIRE(segue_scene_load(e.engine, (kSource + "/content/slots.json").c_str(), &scene) == SEGUE_OK);
    segue_sound loop{};
    REQUIRE(segue_sound_find(e.engine, scene, "spin-loop", &loop) == SEGUE_OK);
    std::vector<float> out(256 * 2);
    for (int i = 0; i < 4; ++i)
        REQUIRE(segue_engine_render(e.engine, out.data(), 256) == SEGUE_OK);
    for (const int64_t start : {int64_t(0), int64_t(2048)}) { // in the past (1024 rendered), in the future
        INFO("start_frame " << start);
        segue_play_params params = segue_play_params_default();
        params.loop = 1;
        params.start_frame = start;
        segue_voice voice{};
        REQUIRE(segue_voice_play(e.engine, loop, &params, &voice) == SEGUE_OK);
        REQUIRE(segue_voice_stop(e.engine, voice, -1, 0) == SEGUE_OK);
        for (int i = 0; i < 16; ++i)
            REQUIRE(segue_engine_render(e.engine, out.data(), 256) == SEGUE_OK);
        segue_event events[64];
        int32_t count = 0;
        while (segue_engine_read_events(e.engine, events, 64, &count) == SEGUE_OK && count == 64) {
        }
        int32_t playing = -1;
        REQUIRE(segue_voice_playing(e.engine, voice, &playing) == SEGUE_OK);
        CHECK(playing == 0);
    }
}
