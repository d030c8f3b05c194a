// Acid loops in cues: a stem whose file carries an acid chunk plays at the cue's tempo and in its key,
// stretched once when the scene loads and found in the cache when it loads again; a loop at its native
// tempo and key is not processed.
#include "LoopTestUtil.h"
#include "TestSupport.h"

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/music/MusicScene.h"
#include "segue/music/loops/LoopMetadata.h"
#include "segue/music/loops/LoopStretch.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <vector>

using namespace segue;
using namespace segue::music;

namespace {

constexpr int kRate = 44100;

// 2 bars of 4/4 at 100 bpm (4.8 s = 211680 frames) of A4 = 440 Hz: 2112 whole cycles, a seamless loop
// with root note A (69).
std::string writeTaggedLoop(const std::string& dir) {
    const int64_t frames = 211680;
    std::vector<float> samples(static_cast<size_t>(frames));
    for (int64_t i = 0; i < frames; ++i)
        samples[size_t(i)] = float(0.5 * std::sin(2.0 * M_PI * 440.0 * double(i) / kRate));
    const std::string path = dir + "/a440-100bpm.wav";
    AcidTag tag;
    tag.beats = 8;
    tag.rootNote = 69;
    REQUIRE(writeLoopWav(path, samples.data(), frames, 1, kRate, LoopSampleFormat::Float32, tag).ok());
    return path;
}

std::string sceneText(const std::string& loopPath, double bpm, const std::string& key) {
    return R"({"segue_scene": 1, "sample_rate": 44100, "channels": 1,
      "sounds": [{"id": "loop", "file": ")" +
           loopPath + R"(", "stream": "memory"}],
      "music": {
        "cues": [{"id": "a", "sound": "loop", "tempo_bpm": )" +
           std::to_string(bpm) + R"(, "key": ")" + key +
           R"(", "length_bars": 2, "categories": ["x"], "tail_beats": 0}],
        "initial": {"category": "x"}
      }})";
}

// Renders `seconds` of the scene offline (mono).
std::vector<float> render(const std::string& text, const std::string& path, double seconds) {
    registerSceneExtensions();
    auto scene = parseScene(text, path);
    REQUIRE(scene.ok());
    auto engine = Engine::create(
        {.sampleRate = kRate, .blockFrames = 512, .outputChannels = 1, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *scene);
    if (!instance) FAIL(instance.error().describe());
    SceneTimeline timeline(*scene, *instance);
    const int64_t frames = int64_t(seconds * kRate);
    std::vector<float> out(static_cast<size_t>(frames));
    for (int64_t at = 0; at < frames; at += 512) {
        const int n = int(std::min<int64_t>(512, frames - at));
        timeline.dispatch(**engine, at + n);
        (*engine)->render(out.data() + at, n);
    }
    return out;
}

// Frequency from rising zero crossings (interpolated) over [from, to).
double measuredHz(const std::vector<float>& x, int64_t from, int64_t to) {
    double first = -1.0, last = -1.0;
    int crossings = 0;
    for (int64_t i = from + 1; i < to; ++i) {
        if (x[size_t(i - 1)] < 0.0f && x[size_t(i)] >= 0.0f) {
            const double t =
                double(i - 1) + double(-x[size_t(i - 1)]) / double(x[size_t(i)] - x[size_t(i - 1)]);
            if (first < 0.0)
                first = t;
            else
                ++crossings;
            last = t;
        }
    }
    return crossings > 0 ? double(crossings) * kRate / (last - first) : 0.0;
}

} // namespace

TEST_CASE("An acid loop in a cue plays at the cue's tempo and in its key, stretched once", "[loops][music]") {
    const std::string dir = test::makeTempDir("loop-cue");
    const std::string loop = writeTaggedLoop(dir);
    const std::string path = dir + "/scene.json";

    const int64_t before = loopStretchCount();
    // 120 bpm in C major: the A loop moves by the smallest interval, +3 semitones, to C5 = 523.25 Hz.
    const auto out = render(sceneText(loop, 120.0, "C major"), path, 3.0);
    CHECK(loopStretchCount() - before == 1);
    const double hz = measuredHz(out, kRate / 2, 5 * kRate / 2);
    const double expected = 440.0 * std::pow(2.0, 3.0 / 12.0);
    INFO("measured " << hz << " Hz, expected " << expected << " Hz");
    CHECK(std::abs(1200.0 * std::log2(hz / expected)) < 1.0); // within 1 cent (Rubber Band R3)

    // The same loop at the same tempo and key, in a scene loaded again: a cache hit, no stretching.
    const auto again = render(sceneText(loop, 120.0, "C major"), path, 0.5);
    CHECK(loopStretchCount() - before == 1);
    CHECK(again == std::vector<float>(out.begin(), out.begin() + long(again.size())));

    // At its native tempo and key the loop is not processed, and sounds at 440 Hz.
    const auto native = render(sceneText(loop, 100.0, "A minor"), path, 3.0);
    CHECK(loopStretchCount() - before == 1);
    CHECK(std::abs(1200.0 * std::log2(measuredHz(native, kRate / 2, 5 * kRate / 2) / 440.0)) < 0.01);
}

TEST_CASE("A malformed acid chunk in a cue's sound is refused with the cue and the file named",
          "[loops][music]") {
    const std::string dir = test::makeTempDir("loop-cue-bad");
    const std::string bad = dir + "/zero-beats.wav";
    // An acid chunk that claims a loop of 0 beats.
    std::ofstream(bad, std::ios::binary)
        << test::loops::wavBytes(kRate, 44100, "acid", test::loops::acidBody(0, 0x3C, 0, 4, 4, 120.0f));
    registerSceneExtensions();
    auto scene = parseScene(sceneText(bad, 120.0, "C major"), dir + "/scene.json");
    REQUIRE(scene.ok());
    auto engine = Engine::create(
        {.sampleRate = kRate, .blockFrames = 512, .outputChannels = 1, .renderMode = RenderMode::Offline});
    REQUIRE(engine.ok());
    auto instance = applyScene(**engine, *scene);
    REQUIRE_FALSE(instance.ok());
    INFO(instance.error().describe());
    CHECK(instance.error().message.find("/music/cues/0 (a)") != std::string::npos);
    CHECK(instance.error().message.find("zero-beats.wav") != std::string::npos);
}

TEST_CASE("A stretched loop repeats with no gap and no overlap where the cue starts again",
          "[loops][music]") {
    const std::string dir = test::makeTempDir("loop-cue-seam");
    const std::string loop = writeTaggedLoop(dir);
    // 110 bpm: one repetition is 8 x 60 x 44100 / 110 = 192436.36 frames: rendered as 192436, while the
    // cue, re-anchored on a whole frame, lasts 192437. Three repetitions cross two such boundaries.
    const auto out = render(sceneText(loop, 110.0, "C major"), dir + "/scene.json", 13.0);
    const int64_t boundary = 192437;
    // A 523.25 Hz sine of amplitude 0.5 moves at most 2 pi f / rate x 0.5 = 0.0373 per frame; a missing
    // frame (a 0) or a doubled one would step by up to 0.5.
    double largestStep = 0.0;
    int64_t at = 0;
    for (size_t i = 1; i < out.size(); ++i) {
        const double step = std::abs(double(out[i]) - double(out[i - 1]));
        if (step > largestStep) largestStep = step, at = int64_t(i);
    }
    INFO("largest step " << largestStep << " at frame " << at << " (boundaries at " << boundary << ", "
                         << 2 * boundary << ")");
    CHECK(largestStep < 0.045);
    // And the loop really repeated: it sounds on both sides of each boundary.
    for (int64_t b : {boundary, 2 * boundary}) {
        double energy = 0.0;
        for (int64_t i = b - 100; i < b + 100; ++i)
            energy += double(out[size_t(i)]) * out[size_t(i)];
        CHECK(energy / 200.0 > 0.1); // a 0.5 sine has a mean square of 0.125
    }
}

namespace {

// 2 bars of 4/4 at 100 bpm (8 beats, 211680 frames): a 30-frame click (a decaying 2 kHz burst) on every
// beat, silence between. No root note: a drum loop.
std::string writeClickLoop(const std::string& dir) {
    const int64_t frames = 211680, beat = frames / 8;
    std::vector<float> samples(static_cast<size_t>(frames), 0.0f);
    for (int b = 0; b < 8; ++b)
        for (int i = 0; i < 30; ++i)
            samples[size_t(b * beat + i)] =
                float(0.8 * std::exp(-i / 8.0) * std::sin(2.0 * M_PI * 2000.0 * i / kRate + 0.5));
    const std::string path = dir + "/clicks-100bpm.wav";
    AcidTag tag;
    tag.beats = 8;
    REQUIRE(writeLoopWav(path, samples.data(), frames, 1, kRate, LoopSampleFormat::Float32, tag).ok());
    return path;
}

// A cue of 2 bars whose tempo ramps from 100 to 140 bpm over its first 6 beats.
std::string rampSceneText(const std::string& loopPath) {
    return R"({"segue_scene": 1, "sample_rate": 44100, "channels": 1,
      "sounds": [{"id": "loop", "file": ")" +
           loopPath + R"(", "stream": "memory"}],
      "music": {
        "cues": [{"id": "ramp", "sound": "loop",
                  "tempo": [{"beat": 0, "bpm": 100, "ramp_to_bpm": 140, "ramp_beats": 6}],
                  "length_bars": 2, "categories": ["x"], "tail_beats": 0}],
        "initial": {"category": "x"}
      }})";
}

// The first frame in [from, to) whose magnitude reaches half the window's peak.
int64_t onsetIn(const std::vector<float>& x, int64_t from, int64_t to) {
    float peak = 0.0f;
    for (int64_t i = std::max<int64_t>(0, from); i < to; ++i)
        peak = std::max(peak, std::fabs(x[size_t(i)]));
    for (int64_t i = std::max<int64_t>(0, from); i < to; ++i)
        if (std::fabs(x[size_t(i)]) >= 0.5f * peak) return i;
    return -1;
}

} // namespace

TEST_CASE("A loop in a cue whose tempo ramps follows the ramp: every beat lands on the clock's frame",
          "[loops][music]") {
    const std::string dir = test::makeTempDir("loop-ramp");
    const std::string loop = writeClickLoop(dir);
    const std::string path = dir + "/scene.json";
    const int64_t before = loopStretchCount();
    const auto out = render(rampSceneText(loop), path, 4.0);
    const int64_t stretches = loopStretchCount() - before;
    // The 6 beats of the ramp in half-beat segments, then the held tempo to a quarter beat past the exit
    // in one: 13 stretches.
    CHECK(stretches == 13);

    auto tempo = TempoMap::create({{0.0, 100.0, 140.0, 6.0}});
    REQUIRE(tempo.ok());
    const MusicClock clock(*tempo, MeterMap{}, kRate, 0, 0.0);
    int64_t worst = 0;
    for (int b = 0; b < 8; ++b) {
        const int64_t expected = clock.frameOfBeat(b);
        const int64_t onset = onsetIn(out, expected - 4000, expected + 4000);
        INFO("beat " << b << ": onset " << onset << ", clock " << expected);
        REQUIRE(onset >= 0);
        worst = std::max(worst, std::abs(onset - expected));
    }
    // The loop stretched to the first tempo alone would put beat 7 at 185220, the ramp puts it at
    // clock.frameOfBeat(7) (about 29,000 frames earlier); laid along the tempo map, every click is within
    // 96 frames (2.2 ms) of its beat, the transient smearing of Rubber Band R3 at these ratios.
    CHECK(clock.frameOfBeat(7) < 185220 - 20000);
    CHECK(worst <= 96);

    // Loaded again: a cache hit, the same output.
    const auto again = render(rampSceneText(loop), path, 1.0);
    CHECK(loopStretchCount() - before == stretches);
    CHECK(again == std::vector<float>(out.begin(), out.begin() + long(again.size())));
}

TEST_CASE("A loop laid along a tempo map has exactly the clock's length", "[loops]") {
    std::vector<float> samples(size_t(44100) * 2, 0.0f); // 4 beats at 120 bpm, mono
    for (size_t i = 0; i < samples.size(); ++i)
        samples[i] = float(0.3 * std::sin(2.0 * M_PI * 330.0 * double(i) / kRate));
    LoopMetadata metadata;
    metadata.path = "generated";
    metadata.kind = LoopKind::Loop;
    metadata.channels = 1;
    metadata.sampleRate = kRate;
    metadata.fileFrames = int64_t(samples.size());
    metadata.loopEndFrame = int64_t(samples.size());
    metadata.beats = 4;
    metadata.bpm = 120.0;
    const LoopSource source = makeLoopSource(samples, metadata);
    LoopCache cache;
    struct Case {
        std::vector<TempoPoint> points;
        double from, to;
    };
    const Case cases[] = {{{{0.0, 90.0, 150.0, 8.0}}, -1.0, 12.25},
                          {{{0.0, 120.0}, {4.0, 80.0}, {6.0, 80.0, 200.0, 3.5}}, 0.0, 10.0},
                          {{{0.0, 60.0, 61.0, 0.5}}, 0.0, 3.0}};
    for (const Case& c : cases) {
        auto tempo = TempoMap::create(c.points);
        REQUIRE(tempo.ok());
        auto loop = prepareLoopAlongTempo(source, *tempo, c.from, c.to, Transpose::none(),
                                          StretchQuality::Fast, cache);
        REQUIRE(loop.ok());
        const MusicClock clock(*tempo, MeterMap{}, kRate, 0, c.from);
        CHECK((*loop)->followsTempo);
        CHECK((*loop)->frames == clock.frameOfBeat(c.to));
        CHECK(int64_t((*loop)->audio->size()) == (*loop)->frames);
        // No click where segments meet: the largest second difference stays near the sine's own,
        // 0.3 x (2 pi 330 / 44100)^2 = 6.6e-4 (past the first 4096 frames, where the stretcher settles).
        const std::vector<float>& y = *(*loop)->audio;
        double worst = 0.0;
        for (size_t i = 4096; i + 1 < y.size(); ++i)
            worst = std::max(worst, std::fabs(double(y[i + 1]) - 2.0 * y[i] + y[i - 1]));
        CHECK(worst < 2.0e-3);
    }
    auto tempo = TempoMap::create({{0.0, 100.0, 900.0, 4.0}});
    REQUIRE(tempo.ok());
    auto tooFast =
        prepareLoopAlongTempo(source, *tempo, 0.0, 8.0, Transpose::none(), StretchQuality::Fast, cache);
    REQUIRE_FALSE(tooFast.ok());
    CHECK(tooFast.error().message.find("900") != std::string::npos);
}
