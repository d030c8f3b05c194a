// Voice parameters (docs/parameters.md#voice-parameters): each voice's own value, its targets' values at
// the grid points, bit-identical renders at any block size, the refusals, and the bookkeeping freed when
// voices end.
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>

using namespace segue;
using Catch::Matchers::Contains;

namespace {

struct Fixture {
    std::string dir = test::makeTempDir("scene-voice-parameters");
    std::string scenePath = dir + "/scene.json";
    Fixture() {
        test::writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, 48000);
        // 100 Hz: 10 whole periods, a seamless loop whose pitch shows in the output.
        std::vector<float> sine(4800);
        for (size_t i = 0; i < sine.size(); ++i)
            sine[i] = float(0.5 * std::sin(2.0 * std::numbers::pi * double(i) / 480.0));
        test::writeWav(dir + "/sine.wav", sine, 1, 48000);
        test::writeWav(dir + "/blip.wav", std::vector<float>(300, 0.1f), 1, 48000);
    }
    Result<SceneDesc> load(const std::string& text) {
        std::ofstream(scenePath) << text;
        return loadSceneFile(scenePath);
    }
    std::string error(const std::string& text) {
        auto desc = load(text);
        REQUIRE_FALSE(desc.ok());
        return desc.error().message;
    }
};

struct Run {
    std::unique_ptr<Engine> engine;
    SceneInstance instance;
    std::unique_ptr<SceneTimeline> timeline;
    Run(const SceneDesc& desc, int block) {
        auto made = Engine::create(
            EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
        REQUIRE(made.ok());
        engine = std::move(*made);
        auto applied = applyScene(*engine, desc);
        REQUIRE(applied.ok());
        instance = std::move(*applied);
        timeline = std::make_unique<SceneTimeline>(desc, instance);
    }
    // A voice the game starts, as the C API does: start parameters, play, track.
    VoiceHandle play(const std::string& sound, PlayParams play) {
        const VoiceHandle v =
            engine->play(instance.sounds.at(sound), timeline->voiceStartParams(sound, play));
        timeline->trackVoice(v, sound, play, play.startFrame);
        return v;
    }
};

// Interleaved stereo, `frames` frames in blocks of `block`, `script` called before each block's dispatch.
template <class Script> std::vector<float> render(Run& run, int block, int64_t frames, Script&& script) {
    std::vector<float> out(size_t(frames) * 2);
    for (int64_t frame = 0; frame < frames; frame += block) {
        const int n = int(std::min<int64_t>(block, frames - frame));
        script(run, frame);
        run.timeline->dispatch(*run.engine, frame + n);
        run.engine->update();
        run.engine->render(out.data() + frame * 2, n);
    }
    return out;
}

const char* kRpmScene = R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "parameters": [{"id": "rpm", "scope": "voice", "min": 0, "max": 100, "default": 0, "seek_per_s": 50,
                  "targets": [{"sound": "dc", "property": "gain_db", "curve": [[0, -40], [100, 0]]}]}],
  "events": [{"frame": 0, "play": "dc", "voice": "a", "pan": -1, "loop": true},
             {"frame": 0, "play": "dc", "voice": "b", "pan": 1, "loop": true},
             {"frame": 24000, "set": "parameter", "parameter": "rpm", "voice": "a", "value": 100}]})";

} // namespace

TEST_CASE(
    "Voice parameters: each voice has its own value, and its gain follows the curve at every grid point",
    "[scene][parameters][voice]") {
    Fixture f;
    auto desc = f.load(kRpmScene);
    if (!desc.ok()) FAIL(desc.error().message);
    REQUIRE(desc->parameters.at(0).scope == ParameterScope::Voice);
    Run run(*desc, 256);
    // Voice a (left) moves 0 -> 100 at 50 per second: 96,000 frames from frame 24,000; voice b (right)
    // keeps the default (-40 dB). Both start at -40 dB: the default, folded into the play.
    const std::vector<float> out = render(run, 256, 130000, [](Run&, int64_t) {});
    const auto left = [&](int64_t frame) { return double(out[size_t(frame) * 2]); };
    const auto right = [&](int64_t frame) { return double(out[size_t(frame) * 2 + 1]); };
    CHECK(std::fabs(right(100) - 0.25 * std::pow(10.0, -40.0 / 20.0)) < 1e-7);
    CHECK(std::fabs(left(100) / right(100) - 1.0) < 1e-6);
    CHECK(std::fabs(left(20000) / right(20000) - 1.0) < 1e-6);
    for (int64_t g = 24000; g <= 120000; g += 64 * 25) {
        const double rpm = 100.0 * double(g - 24000) / 96000.0;
        INFO("frame " << g << " rpm " << rpm);
        CHECK(std::fabs(left(g) / right(g) / std::pow(10.0, (40.0 * rpm / 100.0) / 20.0) - 1.0) < 1e-6);
    }
    CHECK(std::fabs(right(125000) - right(100)) < 1e-9); // b untouched
    CHECK(std::fabs(left(125000) - 0.25) < 1e-6);        // a at 0 dB
    CHECK(run.timeline->trackedVoices() == 2);
}

TEST_CASE("Voice parameters: gain, pitch and pan render bit-identically at block sizes 1, 64, 479 and 4096",
          "[scene][parameters][voice]") {
    Fixture f;
    auto desc = f.load(R"({"segue_scene": 1,
  "sounds": [{"id": "sine", "file": "sine.wav"}, {"id": "dc", "file": "dc.wav"}],
  "parameters": [
    {"id": "rpm", "scope": "voice", "min": 0, "max": 8000, "default": 800, "seek_per_s": 6000,
     "targets": [{"sound": "sine", "property": "pitch_semitones", "curve": [[0, -12], {"x": 3000, "y": 0, "shape": "s_curve"}, [8000, 12]]},
                 {"sound": "sine", "property": "gain_db", "curve": [[0, -12], [8000, 0]]}]},
    {"id": "load", "scope": "voice", "min": 0, "max": 1, "seek_per_s": 0.7,
     "targets": [{"sound": "sine", "property": "gain_db", "curve": [{"x": 0, "y": -6, "shape": "exponential"}, [1, 0]]},
                 {"sound": "sine", "property": "pan", "curve": [[0, -0.5], [1, 0.5]]},
                 {"sound": "dc", "property": "pan", "curve": [[0, 1], [1, -1]]}]},
    {"id": "speed", "min": 0, "max": 1}],
  "events": [{"frame": 0, "play": "sine", "voice": "car", "loop": true},
             {"frame": 333, "play": "dc", "voice": "wind", "loop": true, "gain_db": -6},
             {"frame": 1000, "set": "parameter", "parameter": "rpm", "voice": "car", "value": 7000},
             {"frame": 5000, "set": "parameter", "parameter": "load", "voice": "car", "value": 1},
             {"frame": 9100, "set": "parameter", "parameter": "load", "voice": "wind", "value": 0.8},
             {"frame": 15011, "set": "parameter", "parameter": "rpm", "voice": "car", "value": 0}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    // A voice the game starts at frame 2,000 and sets from code at frame 12,288 (explicit frames, so that
    // the calls are the same at every block size).
    VoiceHandle gameVoice{};
    const auto script = [&](int block) {
        return [&, block](Run& run, int64_t frame) {
            if (frame <= 2000 && frame + block > 2000)
                gameVoice =
                    run.play("sine", PlayParams{.pan = 0.3, .loop = LoopMode::Loop, .startFrame = 2000});
            if (frame <= 12288 && frame + block > 12288) {
                REQUIRE(run.timeline->setVoiceParameter(gameVoice, "rpm", 8000, 12288).ok());
                REQUIRE(run.timeline->setVoiceParameter(gameVoice, "load", 0.25, 12288).ok());
            }
        };
    };
    Run first(*desc, 4096);
    const std::vector<float> reference = render(first, 4096, 40000, script(4096));
    for (const int block : {1, 64, 479}) {
        INFO("block " << block);
        Run run(*desc, block);
        const std::vector<float> out = render(run, block, 40000, script(block));
        size_t firstDifference = 0;
        while (firstDifference < out.size() && out[firstDifference] == reference[firstDifference])
            ++firstDifference;
        INFO("first difference at sample " << firstDifference);
        CHECK(firstDifference == out.size());
    }
    // And it moved: without the sets the render differs from frame 1,024 (the first grid point after 1,000).
    SceneDesc still = *desc;
    std::erase_if(still.events, [](const SceneEvent& e) { return e.action == SceneAction::SetParameter; });
    Run quiet(still, 4096);
    const std::vector<float> unmoved = render(quiet, 4096, 40000, [](Run&, int64_t) {});
    size_t differs = 0;
    while (differs < unmoved.size() && unmoved[differs] == reference[differs])
        ++differs;
    CHECK(differs >= 1024 * 2);
    CHECK(differs < 1100 * 2);
}

TEST_CASE("Voice parameters: the timeline's refusals", "[scene][parameters][voice]") {
    Fixture f;
    auto desc = f.load(R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}, {"id": "blip", "file": "blip.wav"}],
  "parameters": [{"id": "rpm", "scope": "voice", "min": 0, "max": 100,
                  "targets": [{"sound": "dc", "property": "gain_db", "curve": [[0, -40], [100, 0]]}]},
                 {"id": "speed", "min": 0, "max": 1}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    Run run(*desc, 512);
    const VoiceHandle car = run.play("dc", PlayParams{.loop = LoopMode::Loop, .startFrame = 0});
    CHECK(run.timeline->tracksVoice(car));
    CHECK_FALSE(run.timeline->hasVoiceParameters("blip"));
    CHECK(run.timeline->voiceParameter(car, "rpm").value() == 0.0);
    REQUIRE(run.timeline->setVoiceParameter(car, "rpm", 60.0).ok());
    CHECK(run.timeline->voiceParameter(car, "rpm").value() == 60.0);

    auto unknown = run.timeline->setVoiceParameter(car, "rmp", 1.0);
    REQUIRE_FALSE(unknown.ok());
    CHECK(unknown.error().code == ErrorCode::NotFound);
    CHECK(unknown.error().message ==
          "no voice parameter 'rmp' on voice " + std::to_string(car.id) + " (sound 'dc' has: rpm)");
    auto range = run.timeline->setVoiceParameter(car, "rpm", 101.0);
    REQUIRE_FALSE(range.ok());
    CHECK(range.error().code == ErrorCode::InvalidArgument);
    CHECK(range.error().message == "voice parameter 'rpm': expected 0 to 100, found 101");
    auto global = run.timeline->setVoiceParameter(car, "speed", 0.5);
    REQUIRE_FALSE(global.ok());
    CHECK(global.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(global.error().message, Contains("'speed' is global"));
    auto onScene = run.timeline->setParameter("rpm", 0.5);
    REQUIRE_FALSE(onScene.ok());
    CHECK(onScene.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(onScene.error().message, Contains("'rpm' has \"scope\": \"voice\": set it on a voice"));
    // A voice of a sound no voice parameter targets is not tracked.
    const VoiceHandle blip = run.engine->play(run.instance.sounds.at("blip"), PlayParams{.startFrame = 0});
    run.timeline->trackVoice(blip, "blip", PlayParams{}, 0);
    CHECK_FALSE(run.timeline->tracksVoice(blip));
    auto untracked = run.timeline->setVoiceParameter(blip, "rpm", 1.0);
    REQUIRE_FALSE(untracked.ok());
    CHECK(untracked.error().code == ErrorCode::NotFound);
    CHECK_THAT(untracked.error().message, Contains("has no voice parameters"));
}

TEST_CASE("Voice parameters: the scene file's checks", "[scene][parameters][voice]") {
    Fixture f;
    const std::string head = R"({"segue_scene": 1, "sounds": [{"id": "engine", "file": "dc.wav"}],
      "buses": [{"id": "car"}], "parameters": [)";
    CHECK_THAT(
        f.error(head + R"({"id": "rpm", "targets": [{"sound": "engine", "property": "gain_db",
        "curve": [[0, 0]]}]}]})"),
        Contains("/parameters/0/targets/0/sound: expected a bus, insert or module target (voice targets "
                 "need \"scope\": \"voice\" on the parameter), found a voice target"));
    CHECK_THAT(f.error(head + R"({"id": "rpm", "scope": "voice", "targets": [{"bus": "car", "property":
        "gain_db", "curve": [[0, 0]]}]}]})"),
               Contains("/parameters/0/targets/0: expected a voice target"));
    CHECK_THAT(f.error(head + R"({"id": "rpm", "scope": "voice", "targets": [{"sound": "engin", "property":
        "gain_db", "curve": [[0, 0]]}]}]})"),
               Contains("/parameters/0/targets/0/sound: expected the id of a sound in /sounds, found string "
                        "\"engin\" (did you mean 'engine'?)"));
    CHECK_THAT(f.error(head + R"({"id": "rpm", "scope": "voice", "targets": [{"sound": "engine", "property":
        "pitch", "curve": [[0, 0]]}]}]})"),
               Contains("/parameters/0/targets/0/property: expected a voice property"));
    CHECK_THAT(f.error(head + R"({"id": "rpm", "scope": "voice", "targets": [{"sound": "engine", "property":
        "pan", "curve": [[0, 0], [1, 3]]}]}]})"),
               Contains("/parameters/0/targets/0/curve/1: expected pan offsets (-2 to 2), found y number 3"));
    CHECK_THAT(f.error(head + R"({"id": "rpm", "scope": "engine"}]})"), Contains("/parameters/0/scope"));
    CHECK_THAT(
        f.error(head + R"({"id": "rpm", "scope": "voice"}], "events": [{"frame": 0, "set": "parameter",
        "parameter": "rpm", "value": 1}]})"),
        Contains("/events/0/voice: expected the name of a voice ('rpm' has \"scope\": \"voice\"), found "
                 "nothing"));
    CHECK_THAT(f.error(head + R"({"id": "speed"}], "events": [{"frame": 0, "play": "engine", "voice": "a"},
        {"frame": 0, "set": "parameter", "parameter": "speed", "voice": "a", "value": 1}]})"),
               Contains("/events/1/voice: expected no 'voice' ('speed' is a global parameter)"));
    CHECK_THAT(f.error(head + R"({"id": "rpm", "scope": "voice"}], "events": [{"frame": 0, "set": "parameter",
        "parameter": "rpm", "voice": "ghost", "value": 1}]})"),
               Contains("/events/0/voice: expected the name of a voice started by a play"));
}

TEST_CASE("Voice parameters: 10,000 voices started and ended leave no bookkeeping behind",
          "[scene][parameters][voice][soak]") {
    Fixture f;
    auto desc = f.load(R"({"segue_scene": 1, "sounds": [{"id": "blip", "file": "blip.wav"}],
  "parameters": [{"id": "rpm", "scope": "voice", "min": 0, "max": 1, "seek_per_s": 4,
                  "targets": [{"sound": "blip", "property": "gain_db", "curve": [[0, -6], [1, 0]]},
                              {"sound": "blip", "property": "pitch_semitones", "curve": [[0, 0], [1, 2]]}]}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    Run run(*desc, 512);
    const size_t before = run.timeline->trackedVoices();
    CHECK(before == 0);
    size_t peak = 0;
    int64_t frame = 0;
    int started = 0;
    std::vector<float> out(512 * 2);
    // 50 voices per round of 512 frames; each (300 frames) ends within the round. Half get a set.
    while (started < 10000) {
        for (int i = 0; i < 50; ++i, ++started) {
            const VoiceHandle v = run.play("blip", PlayParams{.startFrame = frame});
            REQUIRE(v.valid());
            if (i % 2 == 0) REQUIRE(run.timeline->setVoiceParameter(v, "rpm", 1.0, frame).ok());
        }
        for (int b = 0; b < 2; ++b) { // this round and one more: every voice ends and is seen to end
            run.timeline->dispatch(*run.engine, frame + 512); // frees the voices update() saw end
            if (b == 0) peak = std::max(peak, run.timeline->trackedVoices());
            run.engine->update();
            run.engine->render(out.data(), 512);
            frame += 512;
        }
    }
    run.timeline->dispatch(*run.engine, frame + 512);
    CHECK(peak == 50);
    CHECK(run.engine->stats().voicesStarted == 10000);
    CHECK(run.timeline->trackedVoices() == before);
}

TEST_CASE("Voice parameters: occlusion of a 3D voice follows its curve, frame-exact at any block size",
          "[scene][parameters][voice][spatial]") {
    // "wall" (per voice) drives occlusion 0 -> 1 of the radio's 3D voices: at occlusion x the gain is x
    // times the response's -12 dB (no low-pass, so DC shows the gain alone).
    Fixture f;
    auto desc = f.load(R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "dc.wav"}],
  "parameters": [{"id": "wall", "scope": "voice", "min": 0, "max": 1, "default": 0, "seek_per_s": 2,
                  "targets": [{"sound": "dc", "property": "occlusion", "curve": [[0, 0], [1, 1]]},
                              {"sound": "dc", "property": "obstruction", "curve": [[0, 0], [1, 0.5]]}]}],
  "events": [{"frame": 0, "play": "dc", "voice": "radio", "loop": true,
              "spatial": {"position": [0, 0, -1], "doppler": 0,
                          "occlusion_response": {"occluded_gain_db": -12, "occluded_lowpass_hz": 0,
                                                 "obstructed_gain_db": -6, "obstructed_lowpass_hz": 0}}},
             {"frame": 4800, "set": "parameter", "parameter": "wall", "voice": "radio", "value": 1}]})");
    if (!desc.ok()) FAIL(desc.error().message);
    Run run(*desc, 256);
    const std::vector<float> out = render(run, 256, 40000, [](Run&, int64_t) {});
    const double open = 0.25 * std::sqrt(0.5); // 1 m ahead: gain 1, the centre of the stereo pair
    CHECK(std::fabs(out[size_t(4000) * 2] - open) < 1e-6);
    // 0 -> 1 at 2 per second: 24,000 frames from 4,800; occlusion x and obstruction x / 2.
    for (int64_t g = 4800; g <= 28800; g += 64 * 30) {
        const double x = double(g - 4800) / 24000.0;
        const double db = -12.0 * x + -6.0 * (x / 2.0);
        INFO("frame " << g << " wall " << x);
        CHECK(std::fabs(out[size_t(g) * 2] / open - std::pow(10.0, db / 20.0)) < 2e-4);
    }
    CHECK(std::fabs(out[size_t(35000) * 2] / open - std::pow(10.0, -15.0 / 20.0)) < 1e-5);
    for (const int block : {1, 64, 479, 4096}) {
        INFO("block " << block);
        Run again(*desc, block);
        CHECK(render(again, block, 40000, [](Run&, int64_t) {}) == out);
    }
    // Offsets beyond the range are refused where they are written.
    CHECK_THAT(f.error(R"({"segue_scene": 1, "sounds": [{"id": "dc", "file": "dc.wav"}],
  "parameters": [{"id": "wall", "scope": "voice", "min": 0, "max": 1,
                  "targets": [{"sound": "dc", "property": "occlusion", "curve": [[0, 0], [1, 2]]}]}]})"),
               Contains("/parameters/0/targets/0/curve/1: expected occlusion offsets (-1 to 1), found y "));
}
