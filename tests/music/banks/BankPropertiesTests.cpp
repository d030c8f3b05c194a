// Bank properties driven by game parameters (music/src/banks/BankProperties.cpp, docs/parameters.md#music-
// and-bank-targets): the values each play draws before and after a set, the rate limit a parameter
// raises, frame-exact at any block size, and the scene file's checks of bank targets.
#include "TestSupport.h"

#include "segue/core/Scene.h"
#include "segue/music/banks/BankScene.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

using namespace segue;
using namespace segue::music;
using Catch::Matchers::Contains;

namespace {

constexpr int kRate = 48000;

// 40 coin triggers, one every 0.05 s (2,400 frames) from 0; "excite" jumps to 1 at frame 24,000 (grid
// point 375 x 64), so triggers 0..9 see its default and 10..39 its value.
std::string bankScene(const std::string& targets) {
    std::string events;
    for (int i = 0; i < 40; ++i)
        events += std::string(i ? ", " : "") + "{\"frame\": " + std::to_string(i * 2400) +
                  ", \"trigger\": \"coin\"}";
    return R"({"segue_scene": 1, "sample_rate": 48000, "seed": 5,
  "sounds": [{"id": "c1", "file": "c1.wav"}],
  "parameters": [{"id": "excite", "min": 0, "max": 1, "targets": [)" +
           targets + R"(]}],
  "events": [{"frame": 24000, "set": "parameter", "parameter": "excite", "value": 1}],
  "banks": {"banks": [{"id": "coin", "variations": ["c1"], "pitch_semitones": [-1, 1], "gain_db": [-3, 0],
                       "rate_limit": {"max": 4, "window_s": 1}}],
            "events": [)" +
           events + "]}}";
}

const char* kTargets =
    R"({"bank": "coin", "property": "pitch_range_semitones", "curve": [[0, 0], [1, 6]]},
       {"bank": "coin", "property": "base_gain_db", "curve": [[0, -20], [1, 0]]},
       {"bank": "coin", "property": "gain_range_db", "curve": [[0, 0], [1, 1.5]]},
       {"bank": "coin", "property": "rate_limit_max", "curve": [[0, 4], [1, 40]]})";

struct BankRun {
    std::vector<BankPlay> plays;
    std::vector<float> audio;
    BankStats stats;
};

BankRun run(const std::string& dir, const std::string& text, int block) {
    registerBankSceneExtension();
    segue::test::writeWav(dir + "/c1.wav", segue::test::sine(300.0, kRate, 1200), 1, kRate);
    segue::test::writeBytes(dir + "/banks.json", text);
    auto scene = loadSceneFile(dir + "/banks.json");
    if (!scene) FAIL(scene.error().describe());
    auto engine = Engine::create(
        EngineConfig{.sampleRate = kRate, .blockFrames = block, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *scene);
    if (!instance) FAIL(instance.error().describe());
    SceneTimeline timeline(*scene, *instance);
    BankPlayer* player = findBankPlayer(*instance);
    REQUIRE(player != nullptr);
    player->setRecordPlays(true);
    const int64_t frames = 100000;
    BankRun r;
    r.audio.resize(size_t(frames) * 2);
    for (int64_t done = 0; done < frames;) {
        const int n = int(std::min<int64_t>(block, frames - done));
        timeline.dispatch(**engine, done + n);
        (*engine)->render(r.audio.data() + size_t(done) * 2, n);
        (*engine)->update();
        done += n;
    }
    r.plays = player->plays();
    r.stats = player->stats(0);
    return r;
}

} // namespace

TEST_CASE("bank properties: a game parameter sets the pitch and gain ranges, base gain and rate limit",
          "[music][banks][parameters]") {
    const std::string dir = segue::test::makeTempDir("bank-properties");
    const BankRun r = run(dir, bankScene(kTargets), 512);
    // Before the set: at most 4 a second (the default's rate_limit_max 4), pitch exactly the range's centre
    // (0 +- 0), gain -20 dB + the centre of [-3, 0] +- 0. From frame 24,000: every trigger plays, pitch in
    // -6..6 (wider than the bank's own -1..1), gain 0 + [-3, 0].
    int before = 0, after = 0, outsideOwnRange = 0;
    for (const BankPlay& p : r.plays) {
        INFO("play at frame " << p.startFrame << ": pitch " << p.pitchSemitones << ", gain " << p.gainDb);
        if (p.startFrame < 24000) {
            ++before;
            CHECK(p.pitchSemitones == 0.0);
            CHECK(p.gainDb == -21.5);
        } else {
            ++after;
            CHECK(std::fabs(p.pitchSemitones) <= 6.0);
            CHECK(p.gainDb >= -3.0);
            CHECK(p.gainDb <= 0.0);
            if (std::fabs(p.pitchSemitones) > 1.0) ++outsideOwnRange;
        }
    }
    CHECK(before == 4);           // triggers 0..9 in the first 0.5 s, limited to 4 in the 1 s window
    CHECK(after == 30);           // triggers 10..39: the limit is 40 now
    CHECK(outsideOwnRange >= 15); // of 30 uniform draws in -6..6, 25 expected beyond +-1
    CHECK(r.stats.droppedRate == 6);
}

TEST_CASE("bank properties: driven banks render bit-identically at block sizes 1, 64, 479 and 4096",
          "[music][banks][parameters]") {
    const std::string dir = segue::test::makeTempDir("bank-properties-blocks");
    const BankRun reference = run(dir, bankScene(kTargets), 4096);
    for (const int block : {1, 64, 479}) {
        INFO("block " << block);
        const BankRun r = run(dir, bankScene(kTargets), block);
        CHECK(r.plays.size() == reference.plays.size());
        CHECK(std::memcmp(r.audio.data(), reference.audio.data(), r.audio.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("bank properties: the scene file's checks of bank targets", "[music][banks][parameters]") {
    const std::string dir = segue::test::makeTempDir("bank-properties-errors");
    registerBankSceneExtension();
    segue::test::writeWav(dir + "/c1.wav", segue::test::sine(300.0, kRate, 1200), 1, kRate);
    const auto error = [&](const std::string& targets) {
        segue::test::writeBytes(dir + "/banks.json", bankScene(targets));
        auto scene = loadSceneFile(dir + "/banks.json");
        REQUIRE_FALSE(scene.ok());
        return scene.error().message;
    };
    const std::string at = dir + "/banks.json: /parameters/0/targets/0";
    CHECK(error(R"({"bank": "coins", "property": "base_gain_db", "curve": [[0, 0]]})") ==
          at + "/bank: expected the id of a bank in /banks/banks, found string \"coins\" (did you mean "
               "'coin'?)");
    CHECK(error(R"({"bank": "coin", "property": "pitch", "curve": [[0, 0]]})") ==
          at + "/property: expected a bank property (pitch_range_semitones, gain_range_db, base_gain_db, "
               "rate_limit_max), found string \"pitch\"");
    CHECK(error(R"({"bank": "coin", "property": "pitch_range_semitones", "curve": [[0, 0], [1, 30]]})") ==
          at + "/curve/1: expected values of pitch_range_semitones (0 to 24), found y number 30");
    CHECK(error(R"({"bank": "coin", "property": "base_gain_db", "curve": [[0, 0]], "speed": 1})") ==
          at + "/speed: unknown key 'speed'; expected one of bank, property, curve");
    CHECK_THAT(
        error(R"({"bank": "coin", "property": "base_gain_db", "curve": [[0, 0]]},
                        {"bank": "coin", "property": "base_gain_db", "curve": [[0, 1]]})"),
        Contains("/parameters/0/targets/1: expected a property no other parameter drives, found a second "
                 "driver of bank/coin/base_gain_db (first at /parameters/0/targets/0)"));
}
