// The music intensity as a game parameter's target (music/src/MusicSceneExtension.cpp,
// docs/parameters.md#music-and-bank-targets): the intensity equals the curve of the parameter's motion at
// every grid point, renders bit-identically at any block size, and the scene file's checks.
#include "TestSupport.h"

#include "segue/core/Scene.h"
#include "segue/music/MusicScene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <numbers>

using namespace segue;
using namespace segue::music;
using Catch::Matchers::Contains;

namespace {

constexpr int kRate = 48000;

std::string musicScene(const std::string& targets, const std::string& music) {
    return R"({"segue_scene": 1, "sample_rate": 48000,
  "sounds": [{"id": "s1", "file": "s1.wav"}],
  "parameters": [{"id": "danger", "min": 0, "max": 1, "seek_per_s": 2, "targets": [)" +
           targets + R"(]}],
  "events": [{"frame": 9600, "set": "parameter", "parameter": "danger", "value": 1}])" +
           (music.empty() ? "" : ", \"music\": " + music) + "}";
}

const char* kMusic =
    R"({"cues": [{"id": "a", "stems": [{"sound": "s1", "intensity_curve": [[0, -40], [1, 0]]}],
  "tempo_bpm": 120, "length_beats": 4, "loops": 0, "tail_beats": 0, "categories": ["x"]}],
  "initial": {"category": "x"}})";
const char* kTarget =
    R"({"music": "intensity", "curve": [[0, 0], {"x": 0.5, "y": 0.2, "shape": "s_curve"}, [1, 1]]})";

// The curve of kTarget at x, written again.
double expectedIntensity(double x) {
    if (x <= 0.5) return 0.2 * (x / 0.5);
    const double t = (x - 0.5) / 0.5;
    return 0.2 + 0.8 * (1.0 - std::cos(std::numbers::pi * t)) / 2.0;
}

// Renders `frames` frames in blocks of `block`; after each dispatch, `probe(engine, untilFrame)`.
template <class Probe>
std::vector<float> render(const std::string& dir, const std::string& text, int block, int64_t frames,
                          Probe&& probe) {
    registerSceneExtensions();
    segue::test::writeWav(dir + "/s1.wav", segue::test::sine(480.0, kRate, kRate * 2), 1, kRate);
    segue::test::writeBytes(dir + "/music.json", text);
    auto scene = loadSceneFile(dir + "/music.json");
    if (!scene) FAIL(scene.error().describe());
    auto engine = Engine::create(
        EngineConfig{.sampleRate = kRate, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *scene);
    if (!instance) FAIL(instance.error().describe());
    SceneTimeline timeline(*scene, *instance);
    MusicEngine* music = findMusicEngine(*instance);
    REQUIRE(music != nullptr);
    std::vector<float> out(size_t(frames) * 2);
    for (int64_t done = 0; done < frames;) {
        const int n = int(std::min<int64_t>(block, frames - done));
        timeline.dispatch(**engine, done + n);
        probe(*music, done + n);
        (*engine)->render(out.data() + size_t(done) * 2, n);
        (*engine)->update();
        done += n;
    }
    return out;
}

} // namespace

TEST_CASE("music parameters: the intensity follows the parameter's curve at every grid point",
          "[music][parameters]") {
    const std::string dir = segue::test::makeTempDir("music-parameters");
    // danger moves 0 -> 1 at 2 per second from frame 9,600 (150 x 64): 24,000 frames. Each block of 64
    // ends on a grid point g, whose intensity the last ramp sent reaches exactly.
    int checked = 0;
    render(dir, musicScene(kTarget, kMusic), 64, 40000, [&](MusicEngine& music, int64_t g) {
        const double danger = std::clamp(double(g - 9600) / 24000.0, 0.0, 1.0);
        INFO("frame " << g << " danger " << danger);
        REQUIRE(std::fabs(music.intensityAt(g) - expectedIntensity(danger)) < 1e-12);
        ++checked;
    });
    CHECK(checked == 625);
}

TEST_CASE("music parameters: bit-identical renders at block sizes 1, 64, 479 and 4096",
          "[music][parameters]") {
    const std::string dir = segue::test::makeTempDir("music-parameters-blocks");
    const auto none = [](MusicEngine&, int64_t) {};
    const std::vector<float> reference = render(dir, musicScene(kTarget, kMusic), 4096, 36000, none);
    for (const int block : {1, 64, 479}) {
        INFO("block " << block);
        const std::vector<float> out = render(dir, musicScene(kTarget, kMusic), block, 36000, none);
        CHECK(std::memcmp(out.data(), reference.data(), out.size() * sizeof(float)) == 0);
    }
    // The stem really followed: -40 dB at intensity 0 before the set, 0 dB at the end.
    double early = 0.0, late = 0.0;
    for (size_t i = 4000; i < 8000; ++i)
        early = std::max(early, double(std::fabs(reference[i * 2])));
    for (size_t i = 34000; i < 36000; ++i)
        late = std::max(late, double(std::fabs(reference[i * 2])));
    CHECK(late > 0.3);
    CHECK(std::fabs(20.0 * std::log10(early / late) + 40.0) < 0.1);
}

TEST_CASE("music parameters: the scene file's checks of music targets", "[music][parameters]") {
    const std::string dir = segue::test::makeTempDir("music-parameters-errors");
    registerSceneExtensions();
    segue::test::writeWav(dir + "/s1.wav", segue::test::sine(480.0, kRate, 4800), 1, kRate);
    const auto error = [&](const std::string& targets, const std::string& music) {
        segue::test::writeBytes(dir + "/music.json", musicScene(targets, music));
        auto scene = loadSceneFile(dir + "/music.json");
        REQUIRE_FALSE(scene.ok());
        return scene.error().message;
    };
    const std::string at = dir + "/music.json: /parameters/0/targets/0";
    CHECK(error(R"({"music": "intensty", "curve": [[0, 0]]})", kMusic) ==
          at + "/music: expected a music target (\"intensity\"), found string \"intensty\" (did you mean "
               "'intensity'?)");
    CHECK(error(R"({"music": "intensity", "curve": [[0, 0], [1, 1.5]]})", kMusic) ==
          at + "/curve/1: expected intensities (0 to 1), found y number 1.5");
    CHECK(error(R"({"music": "intensity", "property": "gain", "curve": [[0, 0]]})", kMusic) ==
          at + "/property: expected no 'property' on the music intensity, found string \"gain\"");
    CHECK(error(R"({"music": "intensity", "curve": [[0, 0]]})", "") ==
          at + "/music: expected a scene with a \"music\" section, found none");
}
