// Banks rendered through the engine: stolen voices fade out without a click (the largest
// sample-to-sample step stays below a stated bound), a spin's parts join seamlessly, and the same seed
// and script give bit-identical audio, whatever the block size. Also the scene-file path: a "banks"
// section and its trigger list, rendered by the scene timeline.
#include "BankTestUtil.h"
#include "TestSupport.h"

#include "segue/core/Scene.h"
#include "segue/music/banks/BankScene.h"

#include <cmath>
#include <cstring>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

constexpr int kRate = 48000;

std::unique_ptr<Engine> makeEngine(int blockFrames = 256) {
    auto engine = Engine::create(
        EngineConfig{.sampleRate = kRate, .blockFrames = blockFrames, .renderMode = RenderMode::Offline});
    if (!engine) FAIL(engine.error().describe());
    return std::move(*engine);
}

SoundRef memorySound(Engine& engine, std::vector<float> samples, const std::string& name) {
    const int64_t frames = int64_t(samples.size());
    auto sound = engine.loadSoundFromMemory(std::move(samples), 1, kRate, name);
    if (!sound) FAIL(sound.error().describe());
    return SoundRef{.id = name, .handle = *sound, .frames = frames, .sampleRate = kRate};
}

std::vector<float> sineSamples(double hz, int64_t frames, double amplitude) {
    std::vector<float> out(static_cast<size_t>(frames));
    for (int64_t i = 0; i < frames; ++i)
        out[size_t(i)] = float(amplitude * std::sin(2.0 * M_PI * hz * double(i) / kRate));
    return out;
}

// The largest |x[n] - x[n-1]| of either channel of interleaved stereo over [from, to).
double largestStep(const std::vector<float>& stereo, int64_t from, int64_t to) {
    double worst = 0.0;
    for (int64_t n = std::max<int64_t>(1, from); n < to; ++n)
        for (int c = 0; c < 2; ++c)
            worst = std::max(worst,
                             double(std::fabs(stereo[size_t(n * 2 + c)] - stereo[size_t((n - 1) * 2 + c)])));
    return worst;
}

struct StealRun {
    std::vector<float> audio;
    std::vector<float> reference; // the first voice alone
};

// A 100 Hz sine at 0.9 is stolen at its crest (frame 24120) by a silent variation.
StealRun renderSteal(int64_t fadeFrames) {
    StealRun run;
    for (int pass = 0; pass < 2; ++pass) {
        auto engine = makeEngine();
        BankDesc bank;
        bank.id = "reel_stop";
        bank.variations.push_back(
            {.sound = memorySound(*engine, sineSamples(100.0, kRate * 2, 0.9), "sine")});
        bank.variations.push_back(
            {.sound = memorySound(*engine, std::vector<float>(size_t(kRate * 2), 0.0f), "silence")});
        bank.selection = SelectionMode::Sequence;
        bank.maxVoices = 1;
        bank.steal = StealPolicy::Oldest;
        bank.stealFadeFrames = fadeFrames;
        EngineBankOutput output(*engine);
        auto player = makePlayer(makeSet({bank}), output);
        player->trigger(0, 0, 0);
        if (pass == 0) player->trigger(0, 0, 24120);
        auto audio = renderWithPlayer(*engine, *player, 30000, 256);
        (pass == 0 ? run.audio : run.reference) = std::move(audio);
        if (pass == 0) CHECK(player->stats(0).stolen == 1);
        if (pass == 0) CHECK(engine->stats().voicesStarted == 2);
    }
    return run;
}

} // namespace

TEST_CASE("banks: a stolen voice fades out over its steal fade without a click", "[music][banks][audio]") {
    const int64_t steal = 24120, fade = 480; // 10 ms
    const StealRun run = renderSteal(fade);
    // Untouched before the steal frame: bit-exact against the voice playing alone.
    REQUIRE(std::memcmp(run.audio.data(), run.reference.data(), size_t(steal) * 2 * sizeof(float)) == 0);
    const double crest = std::fabs(run.reference[size_t(steal) * 2]);
    REQUIRE(crest > 0.6); // 0.9 at the centre of an equal-power pan: 0.636
    // The sine's own largest step is crest x 2 pi 100 / 48000 = 0.0083; a linear 480-frame fade from the
    // crest adds at most crest / 480 = 0.0013. The bound: 0.010 (-40 dBFS), against 0.64 for a hard cut.
    const double natural = largestStep(run.reference, 1, 30000);
    CHECK(natural == Approx(crest * 2 * M_PI * 100.0 / kRate).epsilon(0.01));
    const double worst = largestStep(run.audio, 1, 30000);
    INFO("largest step " << worst);
    CHECK(worst < 0.010);
    // Half way through the fade (the sine's next crest) the level is half; after it, silence.
    const double halfway =
        double(run.audio[size_t(steal + fade / 2) * 2]) / run.reference[size_t(steal + fade / 2) * 2];
    CHECK(halfway == Approx(0.5).margin(0.05));
    double after = 0.0;
    for (int64_t n = steal + fade; n < 30000; ++n)
        after = std::max(after, double(std::fabs(run.audio[size_t(n) * 2])));
    CHECK(after == 0.0);
    // The same steal without a fade clicks, and the measure sees it.
    const StealRun cut = renderSteal(0);
    CHECK(largestStep(cut.audio, 1, 30000) > 0.5);
}

TEST_CASE("banks: a spin's start, loop and stop render seamlessly, bit-exact against concatenation",
          "[music][banks][audio][multipart]") {
    auto engine = makeEngine(173);
    // Three parts with no repeated values, so a frame off anywhere shows.
    auto ramp = [](int64_t frames, float base) {
        std::vector<float> out(static_cast<size_t>(frames));
        for (int64_t i = 0; i < frames; ++i)
            out[size_t(i)] = base + float(i % 997) / 4000.0f;
        return out;
    };
    const auto start = ramp(1000, 0.1f), loop = ramp(480, -0.4f), stop = ramp(700, 0.3f);
    BankDesc spin;
    spin.id = "spin";
    spin.kind = BankKind::MultiPart;
    spin.parts = BankParts{.start = memorySound(*engine, start, "start"),
                           .loop = memorySound(*engine, loop, "loop"),
                           .stop = memorySound(*engine, stop, "stop")};
    spin.pan = {-1.0, -1.0}; // hard left: the left channel carries the samples at unit gain
    EngineBankOutput output(*engine);
    auto player = makePlayer(makeSet({spin}), output);
    player->trigger(0, 0, 100);
    player->release(0, 0, 5000); // the wrap at 5420
    const auto audio = renderWithPlayer(*engine, *player, 8000, 173);
    std::vector<float> expected(8000, 0.0f);
    int64_t at = 100;
    for (float s : start)
        expected[size_t(at++)] = s;
    while (at < 5420)
        for (float s : loop)
            expected[size_t(at++)] = s;
    REQUIRE(at == 5420);
    for (float s : stop)
        expected[size_t(at++)] = s;
    int64_t mismatches = 0, first = -1;
    for (int64_t n = 0; n < 8000; ++n)
        if (audio[size_t(n) * 2] != expected[size_t(n)]) {
            ++mismatches;
            if (first < 0) first = n;
        }
    INFO("first mismatch at frame " << first);
    CHECK(mismatches == 0);
}

TEST_CASE("banks: the same seed and script render bit-identical audio at any block size",
          "[music][banks][audio][determinism]") {
    auto render = [](uint64_t seed, int block) {
        auto engine = makeEngine(512);
        std::vector<SoundRef> sounds;
        for (int i = 0; i < 6; ++i)
            sounds.push_back(memorySound(*engine, sineSamples(220.0 * (1 + i), kRate / 4 + i * 1000, 0.3),
                                         "s" + std::to_string(i)));
        BankDesc coins, stops;
        coins.id = "coin";
        stops.id = "reel_stop";
        for (int i = 0; i < 3; ++i)
            coins.variations.push_back({.sound = sounds[size_t(i)]});
        for (int i = 3; i < 6; ++i)
            stops.variations.push_back({.sound = sounds[size_t(i)], .weight = double(i)});
        for (BankDesc* b : {&coins, &stops}) {
            b->pitchSemitones = {-1.0, 1.0};
            b->gainDb = {-6.0, 0.0};
            b->pan = {-0.7, 0.7};
            b->offsetSeconds = {0.0, 0.02};
            b->maxVoices = 5;
            b->stealFadeFrames = 96;
        }
        stops.selection = SelectionMode::Shuffle;
        stops.quantize = BankQuantize::Grid;
        EngineBankOutput output(*engine);
        auto player = makePlayer(
            makeSet({coins, stops}, seed, {}, BankClockDesc{.tempoBpm = 128, .gridBeats = 0.25}), output);
        SeededRandom script(77); // the same script for every seed
        std::vector<std::pair<int, int64_t>> triggers;
        for (int64_t f = 0; f < kRate * 4; f += 200 + int64_t(script.below(2000)))
            triggers.push_back({int(script.below(2)), f});
        size_t next = 0;
        auto audio = renderWithPlayer(*engine, *player, kRate * 5, block, [&](int64_t until) {
            while (next < triggers.size() && triggers[next].second < until) {
                player->trigger(triggers[next].first, 0, triggers[next].second);
                ++next;
            }
        });
        return std::make_pair(audio, int64_t(player->plays().size()));
    };
    const auto a = render(5, 512), b = render(5, 512), c = render(5, 1), d = render(5, 1999),
               e = render(6, 512);
    REQUIRE(a.second > 100);
    REQUIRE(a.first.size() == b.first.size());
    CHECK(std::memcmp(a.first.data(), b.first.data(), a.first.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.first.data(), c.first.data(), a.first.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.first.data(), d.first.data(), a.first.size() * sizeof(float)) == 0);
    CHECK(a.second == c.second);
    // Another seed: other picks and variation, other audio.
    CHECK(std::memcmp(a.first.data(), e.first.data(), a.first.size() * sizeof(float)) != 0);
    double energy = 0.0;
    for (float x : a.first)
        energy += double(x) * x;
    CHECK(energy > 100.0);
}

namespace {

const char* kBankScene = R"({"segue_scene": 1, "sample_rate": 48000, "seed": 9,
  "sounds": [{"id": "c1", "file": "c1.wav"}, {"id": "c2", "file": "c2.wav"}, {"id": "c3", "file": "c3.wav"}],
  "buses": [{"id": "sfx"}],
  "banks": {
    "clock": {"tempo_bpm": 120, "meter": [4, 4], "key": "A minor"},
    "groups": [{"id": "cues", "max_voices": 4}],
    "banks": [
      {"id": "coin", "variations": ["c1", "c2", {"sound": "c3", "weight": 2}], "avoid_last": 1,
       "pitch_semitones": [-1, 1], "gain_db": [-3, 0], "bus": "sfx", "group": "cues", "max_voices": 3,
       "cooldown_s": 0.05},
      {"id": "win", "variations": [{"sound": "c1", "root_note": 60}], "quantize": "beat", "transpose": "key"}
    ],
    "events": [%EVENTS%]
  }
})";

std::string bankScene(const std::string& events) {
    std::string text = kBankScene;
    text.replace(text.find("%EVENTS%"), 8, events);
    return text;
}

std::string writeBankScene(const std::string& dir, const std::string& text) {
    for (int i = 1; i <= 3; ++i)
        segue::test::writeWav(dir + "/c" + std::to_string(i) + ".wav",
                              segue::test::sine(300.0 * i, kRate, 9600), 1, kRate);
    const std::string path = dir + "/banks.json";
    segue::test::writeBytes(path, text);
    return path;
}

std::vector<float> renderScene(const std::string& path, int block) {
    registerBankSceneExtension();
    auto scene = loadSceneFile(path);
    if (!scene) FAIL(scene.error().describe());
    auto engine = makeEngine(block);
    auto instance = applyScene(*engine, *scene);
    if (!instance) FAIL(instance.error().describe());
    SceneTimeline timeline(*scene, *instance);
    std::vector<float> out(size_t(kRate) * 3 * 2);
    for (int64_t done = 0; done < kRate * 3;) {
        const int n = int(std::min<int64_t>(block, kRate * 3 - done));
        timeline.dispatch(*engine, done + n);
        engine->render(out.data() + size_t(done) * 2, n);
        engine->update();
        done += n;
    }
    BankPlayer* player = findBankPlayer(*instance);
    REQUIRE(player != nullptr);
    const BankStats& coin = player->stats(0);
    CHECK(coin.triggers == 12);
    CHECK(coin.droppedCooldown == 1); // the trigger 0.04 s after another
    CHECK(coin.plays == 11);
    CHECK(coin.immediateRepeats == 0);
    CHECK(player->stats(1).plays == 1);
    return out;
}

const char* kEvents = R"({"time_s": 0.0, "trigger": "coin"}, {"time_s": 0.04, "trigger": "coin"},
  {"time_s": 0.1, "trigger": "coin"}, {"time_s": 0.2, "trigger": "coin", "emitter": "r2"},
  {"time_s": 0.3, "trigger": "coin"}, {"time_s": 0.4, "trigger": "coin"}, {"time_s": 0.5, "trigger": "coin"},
  {"time_s": 0.6, "trigger": "coin"}, {"time_s": 0.7, "trigger": "coin"}, {"time_s": 0.8, "trigger": "coin"},
  {"time_s": 0.9, "trigger": "coin"}, {"frame": 48000, "trigger": "coin"}, {"time_s": 1.1, "trigger": "win"})";

} // namespace

TEST_CASE("banks: a scene's banks section and trigger list render, bit-identical at any block size",
          "[music][banks][scene]") {
    const std::string dir = segue::test::makeTempDir("bank-scene");
    const std::string path = writeBankScene(dir, bankScene(kEvents));
    const auto a = renderScene(path, 512), b = renderScene(path, 512), c = renderScene(path, 61);
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)) == 0);
    // The win is quantised to the beat after 1.1 s (1.5 s at 120 bpm): silence between the last coin's end
    // (1.0 s + 0.2 s + pitch) and the jingle's beat, sound on it.
    double before = 0.0, on = 0.0;
    for (int64_t n = int64_t(kRate * 1.35); n < kRate * 3 / 2; ++n)
        before = std::max(before, double(std::fabs(a[size_t(n) * 2])));
    for (int64_t n = kRate * 3 / 2; n < kRate * 3 / 2 + 200; ++n)
        on = std::max(on, double(std::fabs(a[size_t(n) * 2])));
    CHECK(before == 0.0);
    CHECK(on > 0.01);
}

TEST_CASE("banks: a bad banks section is refused with the file and the place in it",
          "[music][banks][scene]") {
    registerBankSceneExtension();
    const std::string dir = segue::test::makeTempDir("bank-scene-bad");
    struct Bad {
        std::string from, to, pointer;
    };
    const Bad cases[] = {
        {"\"avoid_last\": 1", "\"avoid_last\": -2", "/banks/banks/0/avoid_last"},
        {"\"group\": \"cues\"", "\"group\": \"nope\"", "/banks/banks/0/group"},
        {"\"quantize\": \"beat\"", "\"quantize\": \"bars\"", "/banks/banks/1/quantize"},
        {"\"key\": \"A minor\"", "\"key\": \"Q lydian\"", "/banks/clock/key"},
        {"\"root_note\": 60", "\"root_note\": 200", "/banks/banks/1/variations/0/root_note"},
    };
    for (const Bad& bad : cases) {
        std::string text = bankScene(kEvents);
        text.replace(text.find(bad.from), bad.from.size(), bad.to);
        const std::string path = writeBankScene(dir, text);
        // Refused when the file is read (the section's check), not only when it is applied.
        auto scene = loadSceneFile(path);
        REQUIRE_FALSE(scene.ok());
        INFO(scene.error().message);
        CHECK(scene.error().message.rfind(path + ": " + bad.pointer, 0) == 0);
    }
    // An event naming an unknown bank, and a bank naming an unknown bus: the one style of references
    // (segue/core/scene/SceneReference.h), the music section's too.
    std::string path = writeBankScene(dir, bankScene(R"({"time_s": 0, "trigger": "coins"})"));
    auto scene = loadSceneFile(path);
    REQUIRE_FALSE(scene.ok());
    CHECK(scene.error().message.rfind(path + ": /banks/events/0/trigger: expected the id of a bank (one of ",
                                      0) == 0);
    CHECK_THAT(scene.error().message,
               Catch::EndsWith("(one of coin, win), found string \"coins\" (did you mean 'coin'?)"));
    std::string text = bankScene(kEvents);
    text.replace(text.find("\"bus\": \"sfx\""), 12, "\"bus\": \"nobox\"");
    path = writeBankScene(dir, text);
    scene = loadSceneFile(path);
    REQUIRE_FALSE(scene.ok());
    CHECK(scene.error().message ==
          path + ": /banks/banks/0/bus: expected the id of a bus in /buses or \"master\", "
                 "found string \"nobox\"");
}
