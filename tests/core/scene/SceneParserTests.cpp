#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

using namespace segue;

namespace {

// The example of docs/scene-format.md, section "A complete example".
const char* kFullScene = R"({
  "segue_scene": 1,
  "sample_rate": 48000,
  "channels": 2,
  "duration_s": 30,
  "seed": 7,
  "interpolation": "sinc",
  "sounds": [
    {"id": "kick", "file": "sounds/kick.wav", "stream": "memory"},
    {"id": "pad", "file": "../shared/pad.flac", "stream": "stream"},
    {"id": "hat", "file": "/abs/hat.wav"}
  ],
  "buses": [
    {"id": "drums", "parent": "group", "gain_db": -3, "muted": false, "solo": true,
     "sends": [{"to": "reverb", "gain_db": -12, "tap": "pre"}],
     "inserts": [{"type": "filter", "params": {"mode": 0, "cutoff_hz": 800, "q": 0.7}}]},
    {"id": "group"},
    {"id": "reverb", "gain_db": -6, "muted": true,
     "inserts": [{"type": "delay", "params": {"time_s": 0.25, "feedback": 0.4, "mix": 0.3}}, {"type": "gain"}]}
  ],
  "master": {"gain_db": -1.5, "inserts": [{"type": "gain", "params": {"gain_db": -2}}]},
  "events": [
    {"time_s": 0.0, "play": "kick", "bus": "drums", "voice": "k1", "gain_db": -6, "pan": 0.2,
     "pitch_semitones": 3, "pitch_ratio": 1.5, "loop": true, "loop_start": 100, "loop_end": 48000, "offset": 10,
     "fade_in": {"seconds": 0.1, "curve": "equal_power"}, "priority": 5, "interpolation": "linear"},
    {"time_s": 4.0, "stop": "k1", "fade_out": {"seconds": 0.5, "curve": "s_curve"}},
    {"time_s": 2.5, "set": "gain_db", "voice": "k1", "value": -12, "ramp_s": 0.5},
    {"frame": 120000, "set": "pan", "voice": "k1", "value": -0.5, "ramp_frames": 64},
    {"time_s": 2.0, "set": "pitch_semitones", "voice": "k1", "value": -7},
    {"time_s": 2.0, "set": "bus_gain_db", "bus": "drums", "value": -6, "ramp_s": 1},
    {"time_s": 2.0, "set": "bus_mute", "bus": "drums", "value": true},
    {"time_s": 3.0, "set": "param", "bus": "drums", "insert": 0, "param": "cutoff_hz", "value": 2000},
    {"frame": 7, "play": "pad", "fade_in": {"frames": 480}},
    {"time_s": 5.0, "set": "param", "bus": "master", "insert": 0, "param": "gain_db", "value": -4}
  ]
})";

} // namespace

TEST_CASE("scene: the full example parses to exact values", "[scene]") {
    auto parsed = parseScene(kFullScene, "content/scenes/demo.json");
    if (!parsed) FAIL(parsed.error().message);
    const SceneDesc& s = *parsed;
    CHECK(s.path == "content/scenes/demo.json");
    CHECK(s.version == 1);
    CHECK(s.sampleRate == 48000);
    CHECK(s.outputChannels == 2);
    CHECK(s.durationSeconds == 30.0);
    CHECK(s.seed == 7);
    CHECK(s.interpolation == InterpolationTier::Sinc);

    REQUIRE(s.sounds.size() == 3);
    CHECK(s.sounds[0].id == "kick");
    CHECK(s.sounds[0].path == "content/scenes/sounds/kick.wav"); // relative to the scene's folder
    CHECK(s.sounds[0].stream == StreamMode::Memory);
    CHECK(s.sounds[1].path == "content/shared/pad.flac");
    CHECK(s.sounds[1].stream == StreamMode::Stream);
    CHECK(s.sounds[2].path == "/abs/hat.wav");
    CHECK(s.sounds[2].stream == StreamMode::Auto);

    REQUIRE(s.buses.size() == 4); // file order, then "master"
    const SceneBus& drums = s.buses[0];
    CHECK(drums.id == "drums");
    CHECK(drums.parent == "group"); // a parent defined later in the file
    CHECK(drums.gainDb == -3.0);
    CHECK_FALSE(drums.muted);
    CHECK(drums.soloed);
    REQUIRE(drums.sends.size() == 1);
    CHECK(drums.sends[0].to == "reverb");
    CHECK(drums.sends[0].gainDb == -12.0);
    CHECK(drums.sends[0].tap == SendTap::PreFader);
    REQUIRE(drums.inserts.size() == 1);
    CHECK(drums.inserts[0].type == "filter");
    CHECK(drums.inserts[0].params ==
          std::map<std::string, double>{{"mode", 0.0}, {"cutoff_hz", 800.0}, {"q", 0.7}});
    CHECK(s.buses[1].id == "group");
    CHECK(s.buses[1].parent == "master");
    CHECK(s.buses[1].gainDb == 0.0);
    CHECK(s.buses[2].muted);
    REQUIRE(s.buses[2].inserts.size() == 2);
    CHECK(s.buses[2].inserts[1].type == "gain");
    CHECK(s.buses[2].inserts[1].params.empty());
    CHECK(s.buses[3].id == "master");
    CHECK(s.buses[3].parent.empty());
    CHECK(s.buses[3].gainDb == -1.5);
    REQUIRE(s.buses[3].inserts.size() == 1);

    // Stable sort by frame: (file index) frame
    //   (0) 0, (8) 7, (4) 96000, (5) 96000, (6) 96000, (2) 120000, (3) 120000, (7) 144000, (1) 192000, (9)
    //   240000
    REQUIRE(s.events.size() == 10);
    const std::vector<std::string> pointers{"/events/0", "/events/8", "/events/4", "/events/5", "/events/6",
                                            "/events/2", "/events/3", "/events/7", "/events/1", "/events/9"};
    const std::vector<int64_t> frames{0, 7, 96000, 96000, 96000, 120000, 120000, 144000, 192000, 240000};
    for (size_t i = 0; i < s.events.size(); ++i) {
        INFO("event " << i);
        CHECK(s.events[i].pointer == pointers[i]);
        CHECK(s.events[i].frame == frames[i]);
    }

    const SceneEvent& play = s.events[0];
    CHECK(play.action == SceneAction::Play);
    CHECK(play.sound == "kick");
    CHECK(play.bus == "drums");
    CHECK(play.voice == "k1");
    CHECK(play.play.gainDb == -6.0);
    CHECK(play.play.pan == 0.2);
    CHECK(play.play.pitchSemitones == 3.0);
    CHECK(play.play.pitchRatio == 1.5);
    CHECK(play.play.loop == LoopMode::Loop);
    CHECK(play.play.loopStartFrame == 100);
    CHECK(play.play.loopEndFrame == 48000);
    CHECK(play.play.offsetFrames == 10);
    CHECK(play.play.fadeIn.frames == 4800);
    CHECK(play.play.fadeIn.curve == FadeCurve::EqualPower);
    CHECK(play.play.priority == 5);
    REQUIRE(play.play.interpolation.has_value());
    CHECK(*play.play.interpolation == InterpolationTier::Linear);
    CHECK(play.play.startFrame == 0);

    const SceneEvent& pad = s.events[1];
    CHECK(pad.sound == "pad");
    CHECK(pad.bus == "master");
    CHECK(pad.voice.empty());
    CHECK(pad.play.fadeIn.frames == 480);
    CHECK(pad.play.fadeIn.curve == FadeCurve::Linear);
    CHECK(pad.play.loop == LoopMode::Once);
    CHECK(pad.play.loopEndFrame == -1);
    CHECK_FALSE(pad.play.interpolation.has_value());
    CHECK(pad.play.startFrame == 7);

    CHECK(s.events[2].action == SceneAction::SetPitch);
    CHECK(s.events[2].value == -7.0);
    CHECK(s.events[2].rampFrames == -1); // no ramp given: the engine's smoothing
    CHECK(s.events[3].action == SceneAction::SetBusGain);
    CHECK(s.events[3].bus == "drums");
    CHECK(s.events[3].value == -6.0);
    CHECK(s.events[3].rampFrames == 48000);
    CHECK(s.events[4].action == SceneAction::SetBusMute);
    CHECK(s.events[4].value == 1.0);
    CHECK(s.events[5].action == SceneAction::SetGain);
    CHECK(s.events[5].voice == "k1");
    CHECK(s.events[5].value == -12.0);
    CHECK(s.events[5].rampFrames == 24000);
    CHECK(s.events[6].action == SceneAction::SetPan);
    CHECK(s.events[6].value == -0.5);
    CHECK(s.events[6].rampFrames == 64);
    CHECK(s.events[7].action == SceneAction::SetParam);
    CHECK(s.events[7].bus == "drums");
    CHECK(s.events[7].insert == 0);
    CHECK(s.events[7].param == "cutoff_hz");
    CHECK(s.events[7].parameterId == 1);
    CHECK(s.events[7].value == 2000.0);
    CHECK(s.events[8].action == SceneAction::Stop);
    CHECK(s.events[8].voice == "k1");
    CHECK(s.events[8].fade.frames == 24000);
    CHECK(s.events[8].fade.curve == FadeCurve::SCurve);
    CHECK(s.events[9].bus == "master");
    CHECK(s.events[9].parameterId == 0);
}

TEST_CASE("scene: times convert at the scene's rate or at the override", "[scene]") {
    const char* text = R"({"segue_scene": 1, "sample_rate": 48000, "sounds": [{"id": "a", "file": "a.wav"}],
        "events": [{"time_s": 2.5, "play": "a", "fade_in": {"seconds": 0.01}},
                   {"frame": 1000, "play": "a"},
                   {"time_s": 0.00001, "play": "a"}]})";
    auto at48 = parseScene(text, "t.json");
    REQUIRE(at48.ok());
    CHECK(at48->sampleRate == 48000);
    REQUIRE(at48->events.size() == 3);
    CHECK(at48->events[0].frame == 0);    // 0.00001 s = 0.48 frames -> 0
    CHECK(at48->events[1].frame == 1000); // frames are frames at any rate
    CHECK(at48->events[2].frame == 120000);
    CHECK(at48->events[2].play.fadeIn.frames == 480);

    auto at44 = parseScene(text, "t.json", 44100);
    REQUIRE(at44.ok());
    CHECK(at44->sampleRate == 44100);
    CHECK(at44->events[0].frame == 0); // 0.441 -> 0
    CHECK(at44->events[1].frame == 1000);
    CHECK(at44->events[2].frame == 110250);
    CHECK(at44->events[2].play.fadeIn.frames == 441);
}

TEST_CASE("scene: defaults of an almost empty scene", "[scene]") {
    auto parsed = parseScene(R"({"segue_scene": 1})", "min.json");
    REQUIRE(parsed.ok());
    CHECK(parsed->sampleRate == 48000);
    CHECK(parsed->outputChannels == 2);
    CHECK(parsed->durationSeconds == 0.0);
    CHECK(parsed->seed == 0);
    CHECK(parsed->interpolation == InterpolationTier::Cubic);
    CHECK(parsed->sounds.empty());
    CHECK(parsed->buses.empty());
    CHECK(parsed->events.empty());
    CHECK(parsed->sounds.empty());
}

TEST_CASE("scene: a voice name may be reused by a later play", "[scene]") {
    auto parsed = parseScene(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "a.wav"}], "events": [
        {"time_s": 0, "play": "a", "voice": "v"}, {"time_s": 1, "play": "a", "voice": "v"},
        {"time_s": 1, "stop": "v"}]})",
                             "reuse.json");
    REQUIRE(parsed.ok());
    CHECK(parsed->events.size() == 3);
}

TEST_CASE("scene: a scene without a folder resolves paths against the working directory", "[scene]") {
    auto parsed =
        parseScene(R"({"segue_scene": 1, "sounds": [{"id": "a", "file": "./x/../a.wav"}]})", "s.json");
    REQUIRE(parsed.ok());
    CHECK(parsed->sounds[0].path == "a.wav");
}

TEST_CASE("scene: \"layout\" sets the output layout and its channel count", "[scene][layout]") {
    const std::pair<const char*, int> layouts[] = {
        {"mono", 1}, {"stereo", 2}, {"quad", 4}, {"5.1", 6}, {"7.1", 8}};
    for (const auto& [name, channels] : layouts) {
        INFO(name);
        auto parsed = parseScene(std::string(R"({"segue_scene": 1, "layout": ")") + name + "\"}", "x.json");
        if (!parsed) FAIL(parsed.error().message);
        REQUIRE(parsed->outputLayout.has_value());
        CHECK(std::string(spatial::toString(*parsed->outputLayout)) == name);
        CHECK(parsed->outputChannels == channels);
        // "channels" may say the same.
        auto both = parseScene(std::string(R"({"segue_scene": 1, "channels": )") + std::to_string(channels) +
                                   R"(, "layout": ")" + name + "\"}",
                               "x.json");
        REQUIRE(both.ok());
        CHECK(both->outputChannels == channels);
    }
    // Without "layout": none, whatever "channels" says.
    auto plain = parseScene(R"({"segue_scene": 1, "channels": 1})", "x.json");
    REQUIRE(plain.ok());
    CHECK_FALSE(plain->outputLayout.has_value());
    CHECK(plain->outputChannels == 1);
}
