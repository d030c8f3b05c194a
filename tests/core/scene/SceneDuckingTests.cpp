// The "ducking" section (docs/parameters.md#ducking-and-sidechain): what it parses to, every refusal with
// its pointer, and a scene with a voices rule and a level rule on one target rendering bit-identically at
// block sizes 1, 64, 479 and 4096, ducked where the formula says.
#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

using namespace segue;
using Catch::Matchers::Contains;

namespace {

struct Fixture {
    std::string dir = test::makeTempDir("scene-ducking");
    std::string scenePath = dir + "/level.json";
    Fixture() {
        test::writeWav(dir + "/bed.wav", std::vector<float>(48000, 0.5f), 1, 48000);
        test::writeWav(dir + "/line.wav", std::vector<float>(4800, 0.2f), 1, 48000); // -14 dBFS, 0.1 s
    }
    Result<SceneDesc> load(const std::string& text) {
        std::ofstream(scenePath) << text;
        return loadSceneFile(scenePath);
    }
    std::string error(const std::string& ducking, const std::string& buses = kBuses) {
        Result<SceneDesc> desc = load(scene(ducking, buses));
        REQUIRE(!desc);
        return desc.error().message;
    }
    static constexpr const char* kBuses =
        R"([{"id": "music"}, {"id": "sink", "muted": true}, {"id": "dialogue", "parent": "sink"}, {"id": "sfx", "parent": "sink"}])";
    static std::string scene(const std::string& ducking, const std::string& buses = kBuses) {
        return std::string(R"({"segue_scene": 1,
  "sounds": [{"id": "bed", "file": "bed.wav"}, {"id": "line", "file": "line.wav"}],
  "buses": )") +
               buses + R"(,
  "ducking": )" +
               ducking + R"(,
  "events": [{"frame": 0, "play": "bed", "bus": "music", "loop": true},
             {"frame": 4800, "play": "line", "bus": "dialogue"},
             {"frame": 24000, "play": "line", "bus": "sfx"}]})";
    }
};

const char* kTwoRules = R"([
  {"target": "music", "source": "dialogue", "depth_db": -12, "attack_ms": 10, "hold_ms": 50, "release_ms": 100},
  {"target": "music", "source": "sfx", "trigger": "level", "threshold_db": -20, "depth_db": -6, "attack_ms": 0,
   "release_ms": 20}])";

std::vector<float> renderLeft(const SceneDesc& desc, int block, int64_t frames) {
    auto engine = Engine::create(EngineConfig{.sampleRate = 48000,
                                              .blockFrames = block,
                                              .gainSmoothingSeconds = 0.0,
                                              .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    std::vector<float> out(size_t(frames) * 2), left(static_cast<size_t>(frames));
    for (int64_t frame = 0; frame < frames; frame += block) {
        const int n = int(std::min<int64_t>(block, frames - frame));
        timeline.dispatch(**engine, frame + n);
        (*engine)->update();
        (*engine)->render(out.data() + frame * 2, n);
    }
    for (int64_t i = 0; i < frames; ++i)
        left[size_t(i)] = out[size_t(i) * 2];
    return left;
}

} // namespace

TEST_CASE("Ducking section: rules parse with their defaults and times in frames", "[scene][ducking]") {
    Fixture f;
    auto desc = f.load(Fixture::scene(kTwoRules));
    if (!desc) FAIL(desc.error().message);
    REQUIRE(desc->ducking.size() == 2);
    const SceneDuckRule& a = desc->ducking[0];
    CHECK(a.target == "music");
    CHECK(a.source == "dialogue");
    CHECK(a.trigger == DuckTrigger::Voices);
    CHECK(a.depthDb == -12.0);
    CHECK(a.attackFrames == 480);
    CHECK(a.holdFrames == 2400);
    CHECK(a.releaseFrames == 4800);
    CHECK(a.pointer == "/ducking/0");
    const SceneDuckRule& b = desc->ducking[1];
    CHECK(b.trigger == DuckTrigger::Level);
    CHECK(b.thresholdDb == -20.0);
    CHECK(b.attackFrames == 0);
    CHECK(b.holdFrames == 0);
    CHECK(b.releaseFrames == 960);
    // Defaults: voices, -12 dB, 10 ms attack, no hold, 250 ms release.
    auto defaults = f.load(Fixture::scene(R"([{"target": "music", "source": "dialogue"}])"));
    REQUIRE(defaults);
    CHECK(defaults->ducking[0].depthDb == -12.0);
    CHECK(defaults->ducking[0].attackFrames == 480);
    CHECK(defaults->ducking[0].holdFrames == 0);
    CHECK(defaults->ducking[0].releaseFrames == 12000);
}

TEST_CASE("Ducking section: every refusal names the file and the pointer", "[scene][ducking]") {
    Fixture f;
    const std::string file = f.scenePath + ": ";
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "depth": -6}])"),
               Contains(file +
                        "/ducking/0/depth: unknown key 'depth'; expected one of target, source, trigger, "
                        "depth_db, threshold_db, attack_ms, hold_ms, release_ms"));
    CHECK_THAT(f.error(R"([{"target": "musc", "source": "dialogue"}])"),
               Contains(file + "/ducking/0/target: expected the id of a bus in /buses or \"master\", found "
                               "string \"musc\" (did you mean 'music'?)"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialog"}])"),
               Contains(file + "/ducking/0/source: expected the id of a bus in /buses or \"master\", found "
                               "string \"dialog\" (did you mean 'dialogue'?)"));
    CHECK_THAT(f.error(R"([{"target": "music"}])"), Contains(file + "/ducking/0/source: expected"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "depth_db": -120}])"),
               Contains(file + "/ducking/0/depth_db: expected"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "depth_db": 3}])"),
               Contains(file + "/ducking/0/depth_db: expected"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "release_ms": -1}])"),
               Contains(file + "/ducking/0/release_ms: expected"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "attack_ms": 60001}])"),
               Contains(file + "/ducking/0/attack_ms: expected"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "trigger": "loudness"}])"),
               Contains(file + "/ducking/0/trigger: expected"));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "dialogue", "trigger": "level"}])"),
               Contains(file + "/ducking/0/threshold_db: expected a threshold in dB (required with "
                               "\"trigger\": \"level\"), found nothing"));
    CHECK_THAT(
        f.error(R"([{"target": "music", "source": "dialogue", "threshold_db": -30}])"),
        Contains(file + "/ducking/0/threshold_db: expected no 'threshold_db' with \"trigger\": \"voices\""));
    CHECK_THAT(f.error(R"([{"target": "music", "source": "music"}])"),
               Contains(file +
                        "/ducking/0/source: expected another bus than 'music' (a ducking rule cannot be "
                        "its own source), found string \"music\""));
    // sink feeds the master: the master may be ducked by sink, sink not by the master.
    CHECK_THAT(f.error(R"([{"target": "sink", "source": "master"}])"),
               Contains(file +
                        "/ducking/0/source: expected a bus that 'sink' does not feed (a ducking rule "
                        "needs its source processed first), found string \"master\", fed by it: sink -> "
                        "master"));
    // A cycle through an earlier rule: music before dialogue, then dialogue before music.
    CHECK_THAT(f.error(R"([{"target": "dialogue", "source": "music"}, {"target": "music", "source": "sfx"},
                          {"target": "sfx", "source": "dialogue"}])"),
               Contains(file +
                        "/ducking/2/source: expected a bus that 'sfx' does not feed (a ducking rule "
                        "needs its source processed first), found string \"dialogue\", fed by it: sfx -> "
                        "music -> dialogue"));
    CHECK_THAT(f.error(R"({"target": "music"})"),
               Contains(file + "/ducking: expected a list of ducking rules"));
    auto fine = f.load(Fixture::scene(R"([{"target": "master", "source": "sink"}])"));
    CHECK(fine);
}

TEST_CASE("Ducking section: a scene with a voices and a level rule renders bit-identically at any block size",
          "[scene][ducking]") {
    Fixture f;
    auto desc = f.load(Fixture::scene(kTwoRules));
    REQUIRE(desc);
    const int64_t frames = 36000;
    const std::vector<float> reference = renderLeft(*desc, 64, frames);
    for (const int block : {1, 479, 4096}) {
        INFO("block " << block);
        REQUIRE(renderLeft(*desc, block, frames) == reference);
    }
    // The bed: 0.5 panned to the centre (equal power: 0.5 / sqrt 2 per channel), ducked -12 dB from the
    // line's start (4800, 480-frame attack) to its end + hold + release (9600 + 2400 + 4800), and -6 dB
    // by the sfx's level (-14 dBFS >= -20) at once from 24000 to 28800, then a 960-frame release.
    const double centre = 0.5 * std::cos(M_PI / 4.0);
    const auto at = [&](int64_t n) { return double(reference[size_t(n)]); };
    CHECK(at(4799) == Approx(centre).margin(1e-6));
    CHECK(at(4800 + 479) == Approx(centre * std::pow(10.0, -12.0 / 20.0)).margin(1e-6));
    CHECK(at(9600 + 2399) == Approx(centre * std::pow(10.0, -12.0 / 20.0)).margin(1e-6));
    CHECK(at(9600 + 2400 + 2399) == Approx(centre * std::pow(10.0, -12.0 * 0.5 / 20.0)).margin(1e-6));
    CHECK(at(9600 + 2400 + 4799) == Approx(centre).margin(1e-6));
    CHECK(at(23999) == Approx(centre).margin(1e-6));
    CHECK(at(24000) == Approx(centre * std::pow(10.0, -6.0 / 20.0)).margin(1e-6));
    CHECK(at(28799) == Approx(centre * std::pow(10.0, -6.0 / 20.0)).margin(1e-6));
    CHECK(at(28800 + 479) == Approx(centre * std::pow(10.0, -6.0 * 0.5 / 20.0)).margin(1e-6));
    CHECK(at(28800 + 959) == Approx(centre).margin(1e-6));
}
