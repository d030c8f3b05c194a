// The sidechain input (ABI 1.1, segue.sidechain/1): the built-in compressor keyed by another bus against a
// reference computation written here from its documented detector, aligned to the frame through latency
// compensation and bit-identical at several block sizes; an ABI 1.0 plug-in still loads and runs; the
// scene's "sidechain" key and its errors.
#include "../support/PluginTestUtil.h"

#include "segue/core/Scene.h"
#include "segue/plugins/PluginNode.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

using namespace segue;
using namespace segue::plugins;

namespace {

constexpr float kBed = 0.25f; // -12 dBFS: above the threshold, so the compressor would duck it by itself
constexpr int64_t kLineStart = 2000;
constexpr int64_t kDialogueLatency = 48; // org.segue.test.latency
constexpr int64_t kLookahead = 96;       // 2 ms at 48 kHz

std::string sidechainSceneDir() {
    const std::string dir = test::makeTempDir("plugin-sidechain");
    test::writeWav(dir + "/bed.wav", std::vector<float>(size_t(20000) * 2, kBed), 2, 48000);
    // The key: 0.5 (-6 dBFS) for 3000 frames, then 0.05 (-26 dBFS, under the threshold) for 2000.
    std::vector<float> line(size_t(5000) * 2, 0.05f);
    std::fill(line.begin(), line.begin() + 3000 * 2, 0.5f);
    test::writeWav(dir + "/line.wav", line, 2, 48000);
    return dir;
}

std::string sidechainScene(const std::string& musicInsertExtra) {
    return R"({"segue_scene": 1, "sample_rate": 48000,
  "sounds": [{"id": "bed", "file": "bed.wav"}, {"id": "line", "file": "line.wav"}],
  "buses": [
    {"id": "sink", "muted": true},
    {"id": "dialogue", "parent": "sink", "inserts": [{"type": "plugin", "id": "org.segue.test.latency"}]},
    {"id": "music", "inserts": [{"type": "plugin", "id": "org.segue.compressor")" +
           musicInsertExtra + R"(,
       "params": {"threshold_db": -20, "ratio": 4, "knee_db": 0, "attack_ms": 1, "release_ms": 20,
                  "lookahead_ms": 2}}]}],
  "events": [{"frame": 0, "play": "bed", "bus": "music"}, {"frame": 2000, "play": "line", "bus": "dialogue"}]})";
}

Result<SceneDesc> parse(const std::string& dir, const std::string& json) {
    (void)test::registryWithTestPlugins();
    const std::string path = dir + "/scene.json";
    std::ofstream(path) << json;
    return loadSceneFile(path);
}

std::vector<float> render(const std::string& dir, const std::string& json, int64_t frames, int block,
                          int* outputLatency = nullptr) {
    Result<SceneDesc> desc = parse(dir, json);
    if (!desc) FAIL(desc.error().message);
    auto engine = Engine::create(
        EngineConfig{.sampleRate = 48000, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    Result<SceneInstance> instance = applyScene(**engine, *desc);
    if (!instance) FAIL(instance.error().message);
    if (outputLatency) *outputLatency = (*engine)->outputLatencyFrames();
    SceneTimeline timeline(*desc, *instance);
    std::vector<float> out(size_t(frames) * 2, 0.0f);
    for (int64_t done = 0; done < frames;) {
        const int n = int(std::min<int64_t>(block, frames - done));
        timeline.dispatch(**engine, done + n);
        (*engine)->waitForStreams(n);
        (*engine)->render(out.data() + size_t(done) * 2, n);
        (*engine)->update();
        done += n;
    }
    return out;
}

// The compressor's gain (dB) at each of `frames` frames for a key signal, from its documented detector:
// level = max |key| over channels; the static curve (knee 0): -(1 - 1/ratio) (level_db - threshold) above the
// threshold; the lowest need over the last lookahead + 1 frames; one-pole smoothing in dB with
// exp(-1000 / (ms * rate)) (attack when going down, release going up), snapped to 0 below 1e-9 dB.
std::vector<double> referenceGainDb(const std::vector<double>& keyLevel, int64_t lookahead) {
    const double threshold = -20.0, slope = 1.0 - 1.0 / 4.0;
    const double attack = std::exp(-1000.0 / (1.0 * 48000.0)), release = std::exp(-1000.0 / (20.0 * 48000.0));
    std::vector<double> need(keyLevel.size()), gain(keyLevel.size());
    for (size_t n = 0; n < keyLevel.size(); ++n) {
        const double db = keyLevel[n] > 1e-10 ? 20.0 * std::log10(keyLevel[n]) : -300.0;
        need[n] = db > threshold ? -slope * (db - threshold) : 0.0;
    }
    double g = 0.0;
    for (size_t n = 0; n < keyLevel.size(); ++n) {
        double target = 0.0;
        for (int64_t m = std::max<int64_t>(0, int64_t(n) - lookahead); m <= int64_t(n); ++m)
            target = std::min(target, need[size_t(m)]);
        g = target + (g - target) * (target < g ? attack : release);
        if (std::fabs(g) < 1e-9) g = 0.0;
        gain[n] = g;
    }
    return gain;
}

} // namespace

TEST_CASE("Sidechain: the compressor keyed by another bus matches the reference, aligned to the frame",
          "[plugins][sidechain][compressor][latency]") {
    const std::string dir = sidechainSceneDir();
    const int64_t frames = 12000;
    int latency = 0;
    const std::vector<float> out =
        render(dir, sidechainScene(R"(, "sidechain": "dialogue")"), frames, 64, &latency);
    // The dialogue path is 48 frames late at its tap; the music bus's input is delayed to meet it, then
    // the lookahead: 48 + 96 at the output.
    CHECK(latency == int(kDialogueLatency + kLookahead));

    // At the compressor, frame n: the key is the line's frame n - 2000 - 48 (the host aligned it), the
    // input the bed's frame n - 48; the output is the input kLookahead frames earlier times the gain.
    std::vector<double> key(size_t(frames), 0.0);
    for (int64_t n = 0; n < frames; ++n) {
        const int64_t t = n - kLineStart - kDialogueLatency;
        key[size_t(n)] = t < 0 || t >= 5000 ? 0.0 : (t < 3000 ? 0.5 : double(0.05f));
    }
    const std::vector<double> gainDb = referenceGainDb(key, kLookahead);
    double worst = 0.0;
    for (int64_t n = kDialogueLatency + kLookahead; n < frames; ++n) {
        const double expected = double(kBed) * std::pow(10.0, gainDb[size_t(n)] / 20.0);
        for (int c = 0; c < 2; ++c)
            worst = std::max(worst, std::fabs(double(out[size_t(n) * 2 + size_t(c)]) - expected));
    }
    INFO("largest difference from the reference " << worst);
    CHECK(worst < 1e-6);
    // The frames where the reduction starts: the first frame whose lookahead window holds the key's onset.
    const int64_t onset = kLineStart + kDialogueLatency;
    CHECK(out[size_t(onset - 1) * 2] == kBed);
    CHECK(out[size_t(onset) * 2] < kBed);
    // A reference one frame off misses by more than the tolerance: the check above sees alignment.
    const double offByOne = double(kBed) * std::pow(10.0, gainDb[size_t(onset + 1)] / 20.0);
    CHECK(std::fabs(double(out[size_t(onset) * 2]) - offByOne) > 1e-6);
    // Full reduction under the 0.5 key (-6.02 dBFS, 13.98 dB over at 4:1): -10.48 dB once the 1 ms attack
    // has settled.
    CHECK(20.0 * std::log10(double(out[size_t(onset + 2500) * 2]) / kBed) ==
          Approx(-0.75 * (20.0 * std::log10(0.5) + 20.0)).margin(1e-4));

    // Bit-identical at other block sizes.
    for (const int block : {1, 479})
        REQUIRE(render(dir, sidechainScene(R"(, "sidechain": "dialogue")"), frames, block) == out);
    // Without the sidechain the compressor keys on the bed itself (-12.04 dBFS, 7.96 dB over): -5.97 dB.
    const std::vector<float> self = render(dir, sidechainScene(""), frames, 64);
    CHECK(20.0 * std::log10(double(self[size_t(6000) * 2]) / kBed) ==
          Approx(-0.75 * (20.0 * std::log10(double(kBed)) + 20.0)).margin(1e-4));
}

TEST_CASE("Sidechain: an ABI 1.0 plug-in loads and runs, and takes no sidechain", "[plugins][sidechain]") {
    PluginRegistry& registry = test::registryWithTestPlugins();
    if (!registry.find("org.segue.test.abi10")) registry.scan();
    REQUIRE(registry.find("org.segue.test.abi10") != nullptr);
    Result<std::shared_ptr<PluginNode>> node = PluginNode::create("org.segue.test.abi10");
    REQUIRE(node);
    CHECK((*node)->sidechainChannels() == 0);
    CHECK((*node)->instance().sidechainChannels() == 0);
    auto engine =
        Engine::create(EngineConfig{.sampleRate = 48000, .blockFrames = 64, .gainSmoothingSeconds = 0.0});
    REQUIRE(engine.ok());
    Engine& e = **engine;
    auto bus = e.createBus({.name = "old"});
    auto key = e.createBus({.name = "key"});
    REQUIRE(e.setInserts(*bus, {*node}).ok());
    auto refused = e.setInsertSidechain(*bus, 0, *key);
    REQUIRE(!refused.ok());
    CHECK(refused.error().message.find("takes no sidechain input") != std::string::npos);
    const std::string dir = test::makeTempDir("plugin-abi10");
    test::writeWav(dir + "/dc.wav", std::vector<float>(size_t(1000) * 2, 0.5f), 2, 48000);
    auto sound = e.loadSound(dir + "/dc.wav");
    REQUIRE(sound.ok());
    e.play(*sound, {.bus = *bus, .startFrame = 0});
    std::vector<float> out(size_t(256) * 2);
    e.render(out.data(), 256);
    CHECK(out[200] == 0.25f); // 0.5 through its gain of 0.5
    CHECK(e.stats().faultyNodes == 0);
}

TEST_CASE("Sidechain: scene errors name the pointer", "[plugins][sidechain][scene]") {
    const std::string dir = sidechainSceneDir();
    const auto error = [&](const std::string& json) {
        Result<SceneDesc> desc = parse(dir, json);
        if (!desc) return desc.error().message;
        auto engine = Engine::create(EngineConfig{.sampleRate = 48000});
        REQUIRE(engine.ok());
        Result<SceneInstance> instance = applyScene(**engine, *desc);
        REQUIRE(!instance);
        CHECK((*engine)->usage().buses == 1); // nothing half-built stays behind
        return instance.error().message;
    };
    CHECK_THAT(
        error(sidechainScene(R"(, "sidechain": "dialog")")),
        Catch::Contains("/buses/2/inserts/0/sidechain: expected the id of a bus in /buses or \"master\", "
                        "found string \"dialog\" (did you mean 'dialogue'?)"));
    CHECK_THAT(error(sidechainScene(R"(, "sidechain": "music")")),
               Catch::Contains("/buses/2/inserts/0/sidechain: expected another bus than 'music' (a sidechain "
                               "cannot be its own source)"));
    CHECK_THAT(error(sidechainScene(R"(, "sidechain": "master")")),
               Catch::Contains("/buses/2/inserts/0/sidechain: expected a bus that 'music' does not feed (a "
                               "sidechain needs its source processed first), found string \"master\", fed by "
                               "it: music -> master"));
    CHECK_THAT(error(sidechainScene(R"(, "sidechain": 3)")),
               Catch::Contains(
                   "/buses/2/inserts/0/sidechain: expected the id of a bus (a string), found integer 3"));
    // A node type without a sidechain input: a core built-in at parse time, a plug-in when it is created.
    std::string filter = sidechainScene("");
    filter.replace(filter.find(R"({"type": "plugin", "id": "org.segue.test.latency"})"),
                   std::string(R"({"type": "plugin", "id": "org.segue.test.latency"})").size(),
                   R"({"type": "filter", "sidechain": "music"})");
    CHECK_THAT(error(filter), Catch::Contains("/buses/1/inserts/0/sidechain: expected no 'sidechain' on a "
                                              "'filter' insert (it has no sidechain input)"));
    std::string old = sidechainScene("");
    old.replace(old.find("org.segue.test.latency"), std::string("org.segue.test.latency").size(),
                "org.segue.test.abi10\", \"sidechain\": \"music");
    CHECK_THAT(error(old),
               Catch::Contains("/buses/1/inserts/0/sidechain: expected no 'sidechain' on a "
                               "'plugin' insert (it has no sidechain input), found string \"music\""));
}
