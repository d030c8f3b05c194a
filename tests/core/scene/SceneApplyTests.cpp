#include "TestSupport.h"
#include "segue/core/Scene.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace segue;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

struct SceneFixture {
    std::string dir = test::makeTempDir("scene-apply");
    std::string scenePath = dir + "/scene.json";

    SceneFixture() {
        std::filesystem::create_directories(dir + "/sounds");
        // A constant 0.5 so that the first frame a voice plays is non-zero whatever the pan law.
        test::writeWav(dir + "/sounds/dc.wav", std::vector<float>(4800, 0.5f), 1, 48000);
        test::writeWav(dir + "/sounds/tone.wav", test::sine(440.0, 48000, 4800), 1, 48000);
    }

    SceneDesc parse(const std::string& text, int rate = 0) {
        std::ofstream(scenePath) << text;
        auto desc = loadSceneFile(scenePath, rate);
        if (!desc) FAIL(desc.error().message);
        return std::move(*desc);
    }
};

std::unique_ptr<Engine> makeEngine(int rate = 48000) {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = rate, .blockFrames = 256, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    return std::move(*engine);
}

const char* kScene = R"({"segue_scene": 1,
  "sounds": [{"id": "dc", "file": "sounds/dc.wav"}, {"id": "tone", "file": "sounds/tone.wav", "stream": "memory"}],
  "buses": [{"id": "drums", "parent": "group", "gain_db": -3, "sends": [{"to": "fx", "gain_db": -12}],
             "inserts": [{"type": "filter", "params": {"cutoff_hz": 800}}]},
            {"id": "group"}, {"id": "fx", "inserts": [{"type": "delay"}]}],
  "master": {"gain_db": 0},
  "events": [{"frame": 1000, "play": "dc", "bus": "drums", "voice": "v"},
             {"frame": 1500, "set": "param", "bus": "drums", "insert": 0, "param": "cutoff_hz", "value": 2000},
             {"frame": 2000, "stop": "v"}]})";

} // namespace

TEST_CASE("applyScene: builds sounds and buses, named as in the scene", "[scene]") {
    SceneFixture fixture;
    const SceneDesc desc = fixture.parse(kScene);
    auto engine = makeEngine();
    auto instance = applyScene(*engine, desc);
    if (!instance) FAIL(instance.error().message);
    CHECK(instance->sounds.size() == 2);
    REQUIRE(instance->buses.size() == 4); // drums, group, fx, master
    CHECK(instance->buses.at("master") == engine->masterBus());
    for (const char* id : {"drums", "group", "fx"}) {
        auto found = engine->findBus(id);
        REQUIRE(found.ok());
        CHECK(*found == instance->buses.at(id));
    }
    auto info = engine->soundInfo(instance->sounds.at("tone"));
    REQUIRE(info.ok());
    CHECK(info->frames == 4800);
    CHECK_FALSE(info->streamed);
}

TEST_CASE("applyScene: a missing sound fails before any bus is created", "[scene]") {
    SceneFixture fixture;
    const SceneDesc desc = fixture.parse(R"({"segue_scene": 1,
      "sounds": [{"id": "dc", "file": "sounds/dc.wav"}, {"id": "gone", "file": "sounds/gone.wav"}],
      "buses": [{"id": "drums"}]})");
    auto engine = makeEngine();
    auto instance = applyScene(*engine, desc);
    REQUIRE_FALSE(instance.ok());
    CHECK(instance.error().code == ErrorCode::FileNotFound);
    CHECK_THAT(instance.error().message, StartsWith(fixture.scenePath + ": /sounds/1/file: "));
    CHECK_THAT(instance.error().message, Contains("gone.wav"));
    CHECK_FALSE(engine->findBus("drums").ok()); // nothing half-built
}

TEST_CASE("applyScene: an unreadable sound fails with the engine's code, named by pointer", "[scene]") {
    SceneFixture fixture;
    test::writeBytes(fixture.dir + "/sounds/junk.wav", "this is not a RIFF file at all");
    const SceneDesc desc = fixture.parse(R"({"segue_scene": 1,
      "sounds": [{"id": "dc", "file": "sounds/dc.wav"}, {"id": "junk", "file": "sounds/junk.wav"}],
      "buses": [{"id": "drums"}]})");
    auto engine = makeEngine();
    auto instance = applyScene(*engine, desc);
    REQUIRE_FALSE(instance.ok());
    CHECK(instance.error().code != ErrorCode::FileNotFound);
    CHECK_THAT(instance.error().message, StartsWith(fixture.scenePath + ": /sounds/1/file: "));
    CHECK_FALSE(engine->findBus("drums").ok());
}

TEST_CASE("applyScene: the engine must run at the scene's rate, bus names must be free", "[scene]") {
    SceneFixture fixture;
    const SceneDesc desc = fixture.parse(kScene);
    auto engine44 = makeEngine(44100);
    auto wrongRate = applyScene(*engine44, desc);
    REQUIRE_FALSE(wrongRate.ok());
    CHECK(wrongRate.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(wrongRate.error().message, StartsWith(fixture.scenePath + ": /sample_rate: "));

    const SceneDesc desc44 = fixture.parse(kScene, 44100);
    CHECK(applyScene(*engine44, desc44).ok());
    auto twice = applyScene(*engine44, desc44);
    REQUIRE_FALSE(twice.ok());
    CHECK_THAT(twice.error().message, StartsWith(fixture.scenePath + ": /buses/0/id: "));
}

TEST_CASE("applyScene: a scene's layout must be the engine's", "[scene][layout]") {
    SceneFixture fixture;
    const SceneDesc desc = fixture.parse(R"({"segue_scene": 1, "layout": "5.1",
      "sounds": [{"id": "dc", "file": "sounds/dc.wav"}],
      "buses": [{"id": "fx", "inserts": [{"type": "delay", "params": {"mix": 0}}, {"type": "gain"}]}],
      "events": [{"frame": 0, "play": "dc", "bus": "fx"}]})");
    auto stereo = makeEngine();
    auto refused = applyScene(*stereo, desc);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().message == fixture.scenePath + ": /layout: expected the engine's layout \"stereo\" "
                                                         "(EngineConfig::outputLayout), found \"5.1\"");
    CHECK_FALSE(stereo->findBus("fx").ok());
    auto surround = Engine::create(EngineConfig{.sampleRate = 48000,
                                                .blockFrames = 256,
                                                .outputChannels = desc.outputChannels,
                                                .outputLayout = desc.outputLayout,
                                                .renderMode = RenderMode::Offline});
    REQUIRE(surround.ok());
    auto instance = applyScene(**surround, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    std::vector<float> out(size_t(256) * 6);
    timeline.dispatch(**surround, 256);
    (*surround)->update();
    (*surround)->waitForStreams(256);
    (*surround)->render(out.data(), 256);
    CHECK(out[6 * 100 + 0] == Approx(0.5 * std::cos(3.14159265358979323846 / 4.0)).margin(1e-6)); // L
    CHECK(out[6 * 100 + 2] == 0.0f);                                                              // C
}

TEST_CASE("SceneTimeline: dispatches events before the block end, carrying their frames", "[scene]") {
    SceneFixture fixture;
    const SceneDesc desc = fixture.parse(kScene);
    auto engine = makeEngine();
    auto instance = applyScene(*engine, desc);
    REQUIRE(instance.ok());
    SceneTimeline timeline(desc, *instance);
    CHECK(timeline.lastEventFrame() == 2000);
    CHECK_FALSE(timeline.finished());
    CHECK(timeline.dispatch(*engine, 1000) == 0); // frame < untilFrame only
    CHECK(timeline.dispatch(*engine, 1001) == 1);
    CHECK(timeline.dispatch(*engine, 1600) == 1);
    CHECK_FALSE(timeline.finished());
    CHECK(timeline.dispatch(*engine, 100000) == 1);
    CHECK(timeline.finished());
}

TEST_CASE("SceneTimeline: a play at frame 1000 sounds from frame 1000 at any block size", "[scene]") {
    SceneFixture fixture;
    const SceneDesc desc =
        fixture.parse(R"({"segue_scene": 1, "sounds": [{"id": "dc", "file": "sounds/dc.wav"}],
      "events": [{"frame": 1000, "play": "dc", "voice": "v"}, {"frame": 3000, "stop": "v"}]})");
    std::vector<std::vector<float>> renders;
    for (int block : {256, 7, 1000}) {
        auto engine = makeEngine();
        auto instance = applyScene(*engine, desc);
        REQUIRE(instance.ok());
        SceneTimeline timeline(desc, *instance);
        std::vector<float> out(size_t(4000) * 2);
        for (int64_t frame = 0; frame < 4000; frame += block) {
            const int n = int(std::min<int64_t>(block, 4000 - frame));
            timeline.dispatch(*engine, frame + n);
            engine->update();
            engine->waitForStreams(n);
            engine->render(out.data() + frame * 2, n);
        }
        renders.push_back(out);
    }
    const std::vector<float>& out = renders[0];
    for (int i = 0; i < 1000 * 2; ++i)
        REQUIRE(out[size_t(i)] == 0.0f);
    CHECK(out[2000] != 0.0f); // frame 1000, left
    CHECK(out[2001] != 0.0f);
    CHECK(out[size_t(3999 * 2)] == 0.0f); // stopped at 3000 (no fade)
    CHECK(renders[1] == renders[0]);
    CHECK(renders[2] == renders[0]);
}
