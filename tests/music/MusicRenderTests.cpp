// The music engine rendered through the mixer (a scene with a "music" section, the scene timeline and an
// offline engine): a seamless end-to-start loop is bit-exact against plain concatenation; stems stay
// sample-locked after thousands of loops; equal-power crossfades of correlated and uncorrelated
// material behave as documented; the same scene, events and seed render bit-identical audio.
#include "MusicTestScene.h"
#include "TestSupport.h"

#include "segue/core/Scene.h"

#include <cmath>
#include <cstring>
#include <functional>

using namespace segue;
using namespace segue::music;
using namespace segue::music::test;

namespace {

// A stereo pattern with no short period: L = p(i), R = -p(i) / 2.
std::vector<float> pattern(int64_t frames, uint32_t salt = 0) {
    std::vector<float> out(size_t(frames) * 2);
    for (int64_t i = 0; i < frames; ++i) {
        const float v = float((uint32_t(i) * 7919u + salt * 104729u) % 10007u) / 20014.0f - 0.25f;
        out[size_t(i) * 2] = v;
        out[size_t(i) * 2 + 1] = -v / 2;
    }
    return out;
}

struct Rendered {
    std::vector<float> audio; // interleaved stereo
    std::vector<MusicEvent> events;
};

// Writes `files` (id -> stereo samples) as WAVs next to a scene made of `sounds` and `music`, and renders
// `frames` in blocks of `block` (`blocks` varies them when not empty).
Rendered renderMusic(const std::string& dir, int rate, const std::map<std::string, std::vector<float>>& files,
                     const std::string& music, int64_t frames, int block, uint64_t seed = 1,
                     const std::vector<int>& blocks = {}) {
    registerSceneExtensions();
    std::string sounds;
    for (const auto& [id, samples] : files) {
        const std::string path = dir + "/" + id + ".wav";
        segue::test::writeWav(path, samples, 2, rate);
        sounds += std::string(sounds.empty() ? "" : ", ") + "{\"id\": \"" + id + "\", \"file\": \"" + id +
                  ".wav\", \"stream\": \"memory\"}";
    }
    const std::string text = "{\"segue_scene\": 1, \"sample_rate\": " + std::to_string(rate) +
                             ", \"seed\": " + std::to_string(seed) + ", \"sounds\": [" + sounds +
                             "], \"music\": " + music + "}";
    auto scene = parseScene(text, dir + "/scene.json");
    if (!scene) FAIL(scene.error().describe());
    auto engine = Engine::create(
        EngineConfig{.sampleRate = rate, .blockFrames = 4096, .renderMode = RenderMode::Offline});
    if (!engine) FAIL(engine.error().describe());
    auto instance = applyScene(**engine, *scene);
    if (!instance) FAIL(instance.error().describe());
    SceneTimeline timeline(*scene, *instance);
    MusicEngine* musicEngine = findMusicEngine(*instance);
    REQUIRE(musicEngine != nullptr);
    Rendered out;
    out.audio.resize(size_t(frames) * 2);
    size_t i = 0;
    for (int64_t done = 0; done < frames;) {
        const int want = blocks.empty() ? block : blocks[i++ % blocks.size()];
        const int n = int(std::min<int64_t>(want, frames - done));
        timeline.dispatch(**engine, done + n);
        (*engine)->render(out.audio.data() + size_t(done) * 2, n);
        (*engine)->update();
        for (auto& e : musicEngine->takeEvents())
            out.events.push_back(std::move(e));
        done += n;
    }
    return out;
}

int64_t countEvents(const Rendered& r, MusicEventType type, const std::string& cue = "") {
    int64_t n = 0;
    for (const auto& e : r.events)
        n += (e.type == type && (cue.empty() || e.cue == cue)) ? 1 : 0;
    return n;
}

} // namespace

TEST_CASE("music: a seamless end-to-start loop is bit-exact against plain concatenation",
          "[music][render][loop]") {
    struct Case {
        int rate, bpm;
    };
    // One beat of each is a whole number of frames: 24000, 21000 and 46080.
    for (const Case c : {Case{48000, 120}, Case{44100, 126}, Case{96000, 125}}) {
        INFO("rate " << c.rate << ", " << c.bpm << " bpm");
        const int64_t loopFrames = int64_t(c.rate) * 60 / c.bpm;
        const int loops = 40;
        const std::string dir = segue::test::makeTempDir("music-loop");
        const std::string music = R"({"cues": [{"id": "a", "sound": "loop", "tempo_bpm": )" +
                                  std::to_string(c.bpm) +
                                  R"(, "length_beats": 1, "loops": 0, "tail_beats": 0, "categories": ["x"]}],
                                  "initial": {"category": "x"}})";
        const auto one = pattern(loopFrames);
        for (int block : {4096, 509}) {
            const Rendered r = renderMusic(dir, c.rate, {{"loop", one}}, music, loopFrames * loops, block);
            int64_t mismatches = 0, first = -1;
            for (int64_t n = 0; n < loopFrames * loops; ++n)
                for (int ch = 0; ch < 2; ++ch)
                    if (r.audio[size_t(n) * 2 + size_t(ch)] != one[size_t(n % loopFrames) * 2 + size_t(ch)]) {
                        if (first < 0) first = n;
                        ++mismatches;
                    }
            INFO("block " << block << ": first mismatch at frame " << first);
            CHECK(mismatches == 0);
            CHECK(countEvents(r, MusicEventType::CueStart, "a") >= loops);
        }
    }
}

TEST_CASE("music: stems stay sample-locked after thousands of loops", "[music][render][stems]") {
    // Commands: over 10,000 loops of a cue whose beat is not a whole number of frames, every loop starts
    // all three stems on one frame and at one source offset.
    {
        const auto score = scoreFrom(
            R"({"id": "s1", "file": "1.wav"}, {"id": "s2", "file": "2.wav"}, {"id": "s3", "file": "3.wav"})",
            R"({"cues": [{"id": "a", "stems": [{"sound": "s1"}, {"sound": "s2"},
                                        {"sound": "s3", "intensity_curve": [[0, -12], [1, 0]], "change_at": "bar"}],
                                        "tempo_bpm": 137, "length_beats": 3, "loops": 0, "tail_beats": 0, "categories": ["x"]}],
                                        "initial": {"category": "x"}})",
            44100);
        auto sim = simulate(score, {"s1", "s2", "s3"}, 60000, 1, false, true);
        const int64_t beat3 = (3 * 60 * 44100 + 136) / 137; // ceil: the rule
        sim->engine->advance(beat3 * 10000 + 1);
        std::vector<RecordingMusicOutput::Command> plays;
        for (const auto& cmd : sim->output.commands)
            if (cmd.kind == RecordingMusicOutput::Kind::Play) plays.push_back(cmd);
        REQUIRE(plays.size() >= 3 * 10000);
        for (size_t i = 0; i + 2 < plays.size(); i += 3) {
            REQUIRE(plays[i].frame == plays[i + 1].frame);
            REQUIRE(plays[i].frame == plays[i + 2].frame);
            REQUIRE(plays[i].frames == plays[i + 1].frames);
            REQUIRE(plays[i].frames == plays[i + 2].frames);
            REQUIRE(plays[i].frame == int64_t(i / 3) * beat3); // loop k on k x (the first loop's length)
        }
    }
    // Audio: two stems that cancel exactly (b = -a) sum to digital silence after 2,000 loops, and one of
    // them alone does not.
    const int rate = 48000;
    const int64_t loopFrames = 4800; // 600 bpm, one beat
    const std::string dir = segue::test::makeTempDir("music-stems");
    const auto a = pattern(loopFrames, 1);
    std::vector<float> b(a.size());
    for (size_t i = 0; i < a.size(); ++i)
        b[i] = -a[i];
    const std::string music =
        R"({"cues": [{"id": "a", "stems": [{"sound": "a"}, {"sound": "b"}], "tempo_bpm": 600,
      "length_beats": 1, "loops": 0, "tail_beats": 0, "categories": ["x"]}], "initial": {"category": "x"}})";
    const Rendered both = renderMusic(dir, rate, {{"a", a}, {"b", b}}, music, loopFrames * 2000, 4096);
    double worst = 0.0;
    for (float x : both.audio)
        worst = std::max(worst, double(std::fabs(x)));
    CHECK(worst == 0.0);
    CHECK(countEvents(both, MusicEventType::CueStart, "a") >= 2000);
    const std::string alone =
        R"({"cues": [{"id": "a", "stems": [{"sound": "a"}, {"sound": "b", "gain_db": -144}], "tempo_bpm": 600,
      "length_beats": 1, "loops": 0, "tail_beats": 0, "categories": ["x"]}], "initial": {"category": "x"}})";
    const Rendered one = renderMusic(dir, rate, {{"a", a}, {"b", b}}, alone, loopFrames * 20, 4096);
    double peak = 0.0;
    for (float x : one.audio)
        peak = std::max(peak, double(std::fabs(x)));
    CHECK(peak > 0.2);
}

namespace {

// Cue a (file A) crossfades into cue b (file B) at 1 s, immediately, with fades of 1 beat (0.5 s) of
// `curve`. Returns the left channel.
std::vector<float> crossfade(const std::string& dir, const std::string& curve, float aLevel, float bLevel) {
    const int rate = 48000;
    std::vector<float> A(size_t(rate) * 8 * 2, aLevel), B(size_t(rate) * 8 * 2, bLevel);
    const std::string music = R"({"cues": [
        {"id": "a", "sound": "A", "tempo_bpm": 120, "length_beats": 16, "tail_beats": 0, "categories": ["x"]},
        {"id": "b", "sound": "B", "tempo_bpm": 120, "length_beats": 16, "tail_beats": 0, "categories": ["y"]}],
      "transitions": [{"from": "*", "to": "*", "exit": "immediate",
        "fade_out": {"beats": 1, "curve": ")" +
                              curve + R"("}, "fade_in": {"beats": 1, "curve": ")" + curve + R"("}}],
      "initial": {"category": "x"}, "script": [{"time_s": 1.0, "category": "y"}]})";
    const Rendered r = renderMusic(dir, rate, {{"A", A}, {"B", B}}, music, int64_t(rate) * 2, 512);
    std::vector<float> left(size_t(rate) * 2);
    for (size_t i = 0; i < left.size(); ++i)
        left[i] = r.audio[i * 2];
    return left;
}

} // namespace

TEST_CASE("music: equal-power crossfades of uncorrelated and correlated material", "[music][render][fades]") {
    // The gains are measured exactly by rendering each side alone (the other cue's file silent): g_out
    // from A = 1, B = 0; g_in from A = 0, B = 1. Uncorrelated material adds in power (g_out^2 + g_in^2);
    // correlated (identical) material adds in amplitude (g_out + g_in, measured with A = B = 1).
    // Documented (FadeCurve in segue/core/Types.h): equal power keeps the power of uncorrelated material
    // constant (here within 0.1 dB) and lifts correlated material by up to +3 dB (sqrt 2) half way;
    // linear keeps correlated material constant and dips uncorrelated material by 3 dB half way.
    const std::string dir = segue::test::makeTempDir("music-fades");
    const int64_t fadeStart = 48000, fadeFrames = 24000;
    for (const std::string curve : {"equal_power", "linear"}) {
        INFO("curve " << curve);
        const auto out = crossfade(dir, curve, 1.0f, 0.0f);
        const auto in = crossfade(dir, curve, 0.0f, 1.0f);
        const auto both = crossfade(dir, curve, 1.0f, 1.0f);
        // Before the fade only a plays, at unity; after it only b.
        CHECK(out[size_t(fadeStart - 1)] == 1.0f);
        CHECK(in[size_t(fadeStart - 1)] == 0.0f);
        CHECK(out[size_t(fadeStart + fadeFrames + 10)] == 0.0f);
        CHECK(in[size_t(fadeStart + fadeFrames + 10)] == 1.0f);
        double powerLo = 1e9, powerHi = -1e9, ampLo = 1e9, ampHi = -1e9;
        for (int64_t n = fadeStart; n < fadeStart + fadeFrames; ++n) {
            const double go = out[size_t(n)], gi = in[size_t(n)];
            const double powerDb = 10.0 * std::log10(go * go + gi * gi);
            const double ampDb = 20.0 * std::log10(double(both[size_t(n)]));
            powerLo = std::min(powerLo, powerDb), powerHi = std::max(powerHi, powerDb);
            ampLo = std::min(ampLo, ampDb), ampHi = std::max(ampHi, ampDb);
            REQUIRE(double(both[size_t(n)]) == Approx(go + gi).margin(1e-6)); // the sides add linearly
        }
        const double mid = 20.0 * std::log10(double(both[size_t(fadeStart + fadeFrames / 2)]));
        const double midPower = 10.0 * std::log10(double(out[size_t(fadeStart + fadeFrames / 2)]) *
                                                      out[size_t(fadeStart + fadeFrames / 2)] +
                                                  double(in[size_t(fadeStart + fadeFrames / 2)]) *
                                                      in[size_t(fadeStart + fadeFrames / 2)]);
        if (curve == "equal_power") {
            CHECK(powerLo > -0.1);
            CHECK(powerHi < 0.1);
            CHECK(mid == Approx(3.0103).margin(0.05));
            CHECK(ampLo > -0.1);
            CHECK(ampHi < 3.02);
        } else {
            CHECK(ampLo > -0.01);
            CHECK(ampHi < 0.01);
            CHECK(midPower == Approx(-3.0103).margin(0.05));
        }
    }
}

TEST_CASE("music: the same scene, events and seed render bit-identical audio",
          "[music][render][determinism]") {
    // The demo score and its session script, the first 40 s (explore, a ramp of intensity, two stingers).
    registerSceneExtensions();
    const std::string scenePath = segue::test::sourcePath("content/score.json");
    const std::string scriptPath = segue::test::sourcePath("content/score-session.json");
    auto render = [&](int block, uint64_t seedOverride) {
        auto scene = loadSceneFile(scenePath);
        if (!scene) FAIL(scene.error().describe());
        if (seedOverride) scene->seed = seedOverride;
        auto engine = Engine::create(EngineConfig{
            .sampleRate = scene->sampleRate, .blockFrames = 1024, .renderMode = RenderMode::Offline});
        if (!engine) FAIL(engine.error().describe());
        auto instance = applyScene(**engine, *scene);
        if (!instance) FAIL(instance.error().describe());
        auto attached = attachEventScript(*instance, scriptPath);
        if (!attached) FAIL(attached.error().describe());
        SceneTimeline timeline(*scene, *instance);
        const int64_t frames = int64_t(scene->sampleRate) * 40;
        std::vector<float> out(size_t(frames) * 2);
        for (int64_t done = 0; done < frames;) {
            const int n = int(std::min<int64_t>(block, frames - done));
            timeline.dispatch(**engine, done + n);
            (*engine)->render(out.data() + size_t(done) * 2, n);
            (*engine)->update();
            done += n;
        }
        return out;
    };
    const auto a = render(512, 0), b = render(512, 0), c = render(377, 0), d = render(512, 9999);
    REQUIRE(a.size() == b.size());
    CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(float)) == 0);
    double energy = 0.0;
    for (float x : a)
        energy += double(x) * x;
    CHECK(energy > 1000.0);
    // Another seed picks other cues: other audio.
    CHECK(std::memcmp(a.data(), d.data(), a.size() * sizeof(float)) != 0);
}

TEST_CASE("music: a fractional pickup plays the file's first sample and keeps the downbeat on its frame",
          "[music][render][pickup]") {
    // 1.5 beats at 117 bpm at 44.1 kHz is 33923.08 frames. The pickup rule (docs/music.md, "Cues"): the
    // file's entry marker is its frame P = ceil(33923.08 - 1e-6) = 33924, which lands on the sync frame,
    // and the file starts P frames before it, from sample 0. The click file marks both: 0.5 at sample 0,
    // 0.25 at sample P, silence elsewhere. Its first sample is heard before a stinger, before a cue
    // entered by a transition, and before each later pass of that cue (natural succession).
    const int rate = 44100;
    const int64_t pickup = 33924;
    const auto beatFrame = [](int64_t anchor, int64_t k) { return anchor + (k * 60 * 44100 + 116) / 117; };
    std::vector<float> click(size_t(pickup + 1000) * 2, 0.0f);
    click[0] = click[1] = 0.5f;
    click[size_t(pickup) * 2] = click[size_t(pickup) * 2 + 1] = 0.25f;
    const std::vector<float> silence(size_t(rate) * 2, 0.0f);
    const std::string music = R"({
      "cues": [
        {"id": "bed", "sound": "silence", "tempo_bpm": 117, "length_bars": 4, "loops": 0, "categories": ["calm"]},
        {"id": "enter", "sound": "click", "tempo_bpm": 117, "pickup_beats": 1.5, "length_bars": 4, "loops": 0,
         "tail_beats": 0, "categories": ["busy"]},
        {"id": "sting", "sound": "click", "tempo_bpm": 117, "pickup_beats": 1.5, "length_beats": 4}
      ],
      "transitions": [{"from": "*", "to": "*", "exit": "next_bar"}],
      "stingers": [{"id": "hit", "cue": "sting", "sync": "next_bar"}],
      "initial": {"category": "calm"},
      "script": [{"time_s": 3.0, "stinger": "hit"}, {"time_s": 9.0, "category": "busy"}]
    })";
    const int64_t frames = int64_t(rate) * 20;
    // The downbeats, in integers: the stinger on bar 2 of the bed's first pass (at or after 3 s + P); the
    // bed's second pass starts at its first exit marker (16 beats); "enter" on the next bar line at or
    // after 9 s + P (bar 1 of that pass); its second pass 16 beats later.
    const int64_t stingerSync = beatFrame(0, 8);
    const int64_t bedPass2 = beatFrame(0, 16);
    const int64_t enterSync = beatFrame(bedPass2, 4);
    const int64_t enterPass2 = beatFrame(enterSync, 16);
    REQUIRE(stingerSync == 180924);
    REQUIRE(enterSync == 452309);
    REQUIRE(enterPass2 == 814156);
    const std::string dir = segue::test::makeTempDir("music-pickup");
    for (int block : {4096, 509}) {
        INFO("block " << block);
        const Rendered r =
            renderMusic(dir, rate, {{"click", click}, {"silence", silence}}, music, frames, block);
        int64_t scheduled = -1;
        std::vector<int64_t> enterStarts;
        for (const MusicEvent& e : r.events) {
            if (e.type == MusicEventType::StingerScheduled) scheduled = e.frame;
            if (e.type == MusicEventType::CueStart && e.cue == "enter") enterStarts.push_back(e.frame);
        }
        CHECK(scheduled == stingerSync);
        REQUIRE(enterStarts.size() == 2);
        CHECK(enterStarts[0] == enterSync);
        CHECK(enterStarts[1] == enterPass2);
        // Exactly the six marks, where the rule puts them, on both channels.
        std::map<int64_t, float> expected = {{stingerSync - pickup, 0.5f}, {stingerSync, 0.25f},
                                             {enterSync - pickup, 0.5f},   {enterSync, 0.25f},
                                             {enterPass2 - pickup, 0.5f},  {enterPass2, 0.25f}};
        std::map<int64_t, float> heard;
        for (int64_t n = 0; n < frames; ++n)
            if (r.audio[size_t(n) * 2] != 0.0f || r.audio[size_t(n) * 2 + 1] != 0.0f) {
                CHECK(r.audio[size_t(n) * 2] == r.audio[size_t(n) * 2 + 1]);
                heard[n] = r.audio[size_t(n) * 2];
            }
        REQUIRE(heard.size() == expected.size());
        for (const auto& [frame, value] : expected) {
            INFO("frame " << frame);
            REQUIRE(heard.count(frame) == 1);
            CHECK(heard[frame] == Approx(value).margin(1e-6));
        }
    }
}
