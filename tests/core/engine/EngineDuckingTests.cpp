// Ducking rules and insert sidechains in the engine: the envelope against its closed form, voices and level
// triggers on the exact frame, the deepest rule winning, block-size independence, order constraints and
// cycles refused, and a sidechain aligned to the frame through latency compensation.
#include "EngineTestUtil.h"
#include "LatencyNode.h"

#include "engine/DuckEnvelope.h"

#include <cmath>

using namespace segue;
using namespace segue::test;

namespace {

constexpr float kMusicLevel = 0.5f;

// The duck amount at frame n for one trigger window [t0, t1), written from the documented formula
// (docs/parameters.md#ducking-and-sidechain), independently of DuckEnvelope's integer steps.
double expectedAmount(int64_t n, int64_t t0, int64_t t1, int64_t attack, int64_t hold, int64_t release) {
    const double a = double(std::max<int64_t>(attack, 1)), r = double(std::max<int64_t>(release, 1));
    if (n < t0) return 0.0;
    const int64_t releaseStart = t1 + hold; // the first frame no longer engaged
    if (n < releaseStart) return std::min(1.0, double(n - t0 + 1) / a);
    const double top = std::min(1.0, double(releaseStart - t0) / a);
    return std::max(0.0, top - double(n - releaseStart + 1) / r);
}

double dbToGain(double db) {
    return std::pow(10.0, db / 20.0);
}

// A constant `level` for `frames` (looped as music).
std::vector<float> constant(int64_t frames, float level) {
    return std::vector<float>(size_t(frames), level);
}

struct DuckScene {
    std::unique_ptr<Engine> engine;
    BusHandle music, dialogue, sink;
};

// music (a looped constant 0.5) to the master; dialogue under `sink`, a muted bus, so the output is the
// music alone and the dialogue's own signal is still live for a level trigger.
// Voices under the muted sink are inaudible: virtual unless virtual voices are off (-inf).
DuckScene duckScene(double virtualThresholdDb = -INFINITY) {
    DuckScene s{makeEngine({.sampleRate = 48000,
                            .blockFrames = 4096,
                            .outputChannels = 1,
                            .gainSmoothingSeconds = 0.0,
                            .virtualThresholdDb = virtualThresholdDb})};
    Engine& e = *s.engine;
    s.music = *e.createBus({.name = "music"});
    s.sink = *e.createBus({.name = "sink", .muted = true});
    s.dialogue = *e.createBus({.name = "dialogue", .parent = s.sink});
    const SoundHandle bed = loadSamples(e, constant(1000, kMusicLevel), 1, 48000);
    e.play(bed, {.bus = s.music, .loop = LoopMode::Loop, .startFrame = 0});
    return s;
}

std::vector<float> renderInBlocks(Engine& engine, int64_t frames, int block) {
    return renderFrames(engine, frames, block);
}

} // namespace

TEST_CASE("Ducking: the envelope steps match the closed form, frame by frame", "[engine][ducking]") {
    detail::DuckEnvelope env;
    const int64_t attack = 48, hold = 30, release = 200;
    env.setup(-12.0, attack, hold, release);
    const int64_t t0 = 10, t1 = 100;
    for (int64_t n = 0; n < 500; ++n) {
        const double db = env.step(n >= t0 && n < t1);
        INFO("frame " << n);
        REQUIRE(db == Approx(-12.0 * expectedAmount(n, t0, t1, attack, hold, release)).margin(1e-9));
    }
    // Where the phases start and end: attack reaches full depth at t0 + attack - 1, the hold keeps it to
    // t1 + hold - 1, the release starts at t1 + hold and is back at 0 dB at t1 + hold + release - 1.
    detail::DuckEnvelope e2;
    e2.setup(-12.0, attack, hold, release);
    std::vector<double> db(500);
    for (int64_t n = 0; n < 500; ++n)
        db[size_t(n)] = e2.step(n >= t0 && n < t1);
    CHECK(db[size_t(t0 - 1)] == 0.0);
    CHECK(db[size_t(t0)] == Approx(-12.0 / 48.0).margin(1e-12));
    CHECK(db[size_t(t0 + attack - 2)] > -12.0);
    CHECK(db[size_t(t0 + attack - 1)] == -12.0);
    CHECK(db[size_t(t1 + hold - 1)] == -12.0);
    CHECK(db[size_t(t1 + hold)] == Approx(-12.0 * (1.0 - 1.0 / 200.0)).margin(1e-12));
    CHECK(db[size_t(t1 + hold + release - 2)] < 0.0);
    CHECK(db[size_t(t1 + hold + release - 1)] == 0.0);
}

TEST_CASE("Ducking: a voices rule ducks the target while a voice plays on the source, to the frame",
          "[engine][ducking]") {
    const int64_t t0 = 1000, length = 3000, attack = 480, hold = 960, release = 2400;
    const double depth = -12.0;
    std::vector<std::vector<float>> renders;
    for (const int block : {1, 64, 479, 4096}) {
        DuckScene s = duckScene();
        Engine& e = *s.engine;
        auto rule = e.addDuckRule({.target = s.music,
                                   .source = s.dialogue,
                                   .trigger = DuckTrigger::Voices,
                                   .depthDb = depth,
                                   .attackFrames = attack,
                                   .holdFrames = hold,
                                   .releaseFrames = release});
        REQUIRE(rule.ok());
        const SoundHandle line = loadSamples(e, constant(length, 0.0f), 1, 48000); // silence still counts
        e.play(line, {.bus = s.dialogue, .startFrame = t0});
        renders.push_back(renderInBlocks(e, 12000, block));
    }
    const std::vector<float>& out = renders[0];
    for (int64_t n = 0; n < 12000; ++n) {
        const double expected =
            kMusicLevel * dbToGain(depth * expectedAmount(n, t0, t0 + length, attack, hold, release));
        INFO("frame " << n);
        REQUIRE(double(out[size_t(n)]) == Approx(expected).margin(1e-6));
    }
    CHECK(out[size_t(t0 - 1)] == kMusicLevel);
    CHECK(out[size_t(t0)] < kMusicLevel); // ducks on the start frame
    CHECK(double(out[size_t(t0 + attack - 1)]) == Approx(kMusicLevel * dbToGain(depth)).margin(1e-7));
    CHECK(out[size_t(t0 + length + hold + release - 2)] < kMusicLevel);
    CHECK(out[size_t(t0 + length + hold + release - 1)] == kMusicLevel); // back to 0 dB exactly
    for (size_t i = 1; i < renders.size(); ++i)
        REQUIRE(renders[i] == renders[0]); // bit-identical at block sizes 1, 64, 479 and 4096
}

TEST_CASE("Ducking: a level rule follows the source's post-fader peak against the threshold",
          "[engine][ducking]") {
    // The dialogue: 0 for 200 frames, 0.1 (-20 dB) for 700, then 0.001 (-60 dB): above -30 dB on [200, 900).
    std::vector<float> speech(4000, 0.001f);
    std::fill(speech.begin(), speech.begin() + 200, 0.0f);
    std::fill(speech.begin() + 200, speech.begin() + 900, 0.1f);
    const int64_t start = 500, attack = 100, hold = 50, release = 1000;
    std::vector<std::vector<float>> renders;
    for (const int block : {1, 64, 479, 4096}) {
        DuckScene s = duckScene();
        Engine& e = *s.engine;
        REQUIRE(e.addDuckRule({.target = s.music,
                               .source = s.dialogue,
                               .trigger = DuckTrigger::Level,
                               .depthDb = -20.0,
                               .thresholdDb = -30.0,
                               .attackFrames = attack,
                               .holdFrames = hold,
                               .releaseFrames = release})
                    .ok());
        e.play(loadSamples(e, speech, 1, 48000), {.bus = s.dialogue, .startFrame = start});
        renders.push_back(renderInBlocks(e, 8000, block));
    }
    for (int64_t n = 0; n < 8000; ++n) {
        const double expected = kMusicLevel * dbToGain(-20.0 * expectedAmount(n, start + 200, start + 900,
                                                                              attack, hold, release));
        INFO("frame " << n);
        REQUIRE(double(renders[0][size_t(n)]) == Approx(expected).margin(1e-6));
    }
    for (size_t i = 1; i < renders.size(); ++i)
        REQUIRE(renders[i] == renders[0]);
}

TEST_CASE("Ducking: of several rules on one target the deepest wins, frame by frame", "[engine][ducking]") {
    DuckScene s = duckScene();
    Engine& e = *s.engine;
    auto fx = e.createBus({.name = "fx", .parent = s.sink});
    REQUIRE(fx.ok());
    // Rule A: -6 dB while dialogue voices play [0, 2000); rule B: -18 dB while fx plays [1000, 1500).
    REQUIRE(e.addDuckRule({.target = s.music,
                           .source = s.dialogue,
                           .depthDb = -6.0,
                           .attackFrames = 0,
                           .releaseFrames = 0})
                .ok());
    REQUIRE(
        e.addDuckRule(
             {.target = s.music, .source = *fx, .depthDb = -18.0, .attackFrames = 400, .releaseFrames = 400})
            .ok());
    e.play(loadSamples(e, constant(2000, 0.0f), 1, 48000), {.bus = s.dialogue, .startFrame = 0});
    e.play(loadSamples(e, constant(500, 0.0f), 1, 48000), {.bus = *fx, .startFrame = 1000});
    const auto out = renderFrames(e, 3000, 256);
    for (int64_t n = 0; n < 3000; ++n) {
        const double a = -6.0 * expectedAmount(n, 0, 2000, 0, 0, 0);
        const double b = -18.0 * expectedAmount(n, 1000, 1500, 400, 0, 400);
        INFO("frame " << n);
        REQUIRE(double(out[size_t(n)]) == Approx(kMusicLevel * dbToGain(std::min(a, b))).margin(1e-6));
    }
}

TEST_CASE("Ducking: a voice on a child bus of the source triggers, and removing the rule restores the target",
          "[engine][ducking]") {
    DuckScene s = duckScene();
    Engine& e = *s.engine;
    auto lines = e.createBus({.name = "lines", .parent = s.dialogue});
    REQUIRE(lines.ok());
    auto rule = e.addDuckRule(
        {.target = s.music, .source = s.dialogue, .depthDb = -10.0, .attackFrames = 0, .releaseFrames = 0});
    REQUIRE(rule.ok());
    e.play(loadSamples(e, constant(4096 * 4, 0.0f), 1, 48000), {.bus = *lines, .startFrame = 0});
    auto out = renderFrames(e, 4096);
    CHECK(double(out[100]) == Approx(kMusicLevel * dbToGain(-10.0)).margin(1e-7));
    REQUIRE(e.removeDuckRule(*rule).ok());
    CHECK(e.removeDuckRule(*rule).error().code == ErrorCode::NotFound); // stale handle
    out = renderFrames(e, 4096);
    CHECK(out[100] == kMusicLevel);
}

TEST_CASE("Ducking: refusals name the problem, and order edges count as routing for later edits",
          "[engine][ducking]") {
    DuckScene s = duckScene();
    Engine& e = *s.engine;
    auto self = e.addDuckRule({.target = s.music, .source = s.music});
    REQUIRE(!self.ok());
    CHECK(self.error().message.find("cannot duck itself") != std::string::npos);
    auto deep = e.addDuckRule({.target = s.music, .source = s.dialogue, .depthDb = -120.0});
    REQUIRE(!deep.ok());
    CHECK(deep.error().message.find("expected -96 to 0") != std::string::npos);
    // sink feeds the master; the master ducking by sink's level is fine, sink ducking by the master is not.
    auto cycle = e.addDuckRule({.target = s.sink, .source = e.masterBus()});
    REQUIRE(!cycle.ok());
    CHECK(cycle.error().message.find("would need a cycle") != std::string::npos);
    // A source below its target is processed first anyway: allowed.
    REQUIRE(e.addDuckRule({.target = s.sink, .source = s.dialogue}).ok());
    // music ducked by dialogue: dialogue comes first; moving music under dialogue would need a cycle
    // (music would feed the bus that must be processed before it), dialogue under music would not.
    REQUIRE(e.addDuckRule({.target = s.music, .source = s.dialogue}).ok());
    CHECK(!e.setBusParent(s.music, s.dialogue).ok());
    CHECK(!e.setSend(s.music, s.dialogue, 0.0).ok());
    CHECK(e.setBusParent(s.dialogue, s.music).ok());
}

namespace {

// A node that outputs its input minus its sidechain (or its input alone when none is connected).
class DifferenceNode final : public Node {
public:
    Result<void> prepare(const NodePrepare&) override { return {}; }
    ProcessStatus process(const ProcessContext& c) noexcept override {
        for (int ch = 0; ch < c.channels; ++ch)
            for (int k = 0; k < c.frames; ++k)
                c.outputs[ch][k] = c.inputs[ch][k] - (c.sidechain ? c.sidechain[ch][k] : 0.0f);
        return ProcessStatus::Continue;
    }
    void reset() noexcept override {}
    const char* typeName() const noexcept override { return "test-difference"; }
    int sidechainChannels() const noexcept override { return 2; }
};

} // namespace

TEST_CASE("Sidechain: the source is delayed to meet the insert's own input, to the frame",
          "[engine][ducking][sidechain][latency]") {
    // B: [latency 30, difference]; S (the sidechain source): [latency L] under a muted sink. The same
    // ramp plays on both from frame 0. Aligned, the difference is exactly 0 everywhere.
    for (const int sourceLatency : {10, 30, 50}) {
        for (const int block : {1, 64, 479}) {
            auto engine = makeEngine(
                {.sampleRate = 48000, .blockFrames = 512, .outputChannels = 1, .gainSmoothingSeconds = 0.0});
            Engine& e = *engine;
            auto b = e.createBus({.name = "B"});
            auto sink = e.createBus({.name = "sink", .muted = true});
            auto src = e.createBus({.name = "S", .parent = *sink});
            REQUIRE((b.ok() && sink.ok() && src.ok()));
            auto diff = std::make_shared<DifferenceNode>();
            REQUIRE(e.setInserts(*b, {std::make_shared<LatencyNode>(30), diff}).ok());
            REQUIRE(e.setInserts(*src, {std::make_shared<LatencyNode>(sourceLatency)}).ok());
            REQUIRE(!e.setInsertSidechain(*b, 0, *src).ok()); // the latency node takes no sidechain
            REQUIRE(e.setInsertSidechain(*b, 1, *src).ok());
            // The later path sets the output latency: max(30, sourceLatency) in front of the difference.
            CHECK(e.outputLatencyFrames() == std::max(30, sourceLatency));
            const std::vector<float> signal = rampSignal(800);
            const SoundHandle sound = loadSamples(e, signal, 1, 48000);
            e.play(sound, {.bus = *b, .startFrame = 0});
            e.play(sound, {.bus = *src, .startFrame = 0});
            const auto out = renderFrames(e, 2000, block);
            INFO("source latency " << sourceLatency << ", block " << block);
            int64_t firstNonZero = -1;
            for (size_t i = 0; i < out.size() && firstNonZero < 0; ++i)
                if (out[i] != 0.0f) firstNonZero = int64_t(i);
            REQUIRE(firstNonZero == -1);
        }
    }
    // Disconnected, the same chain passes B's signal at the output latency (so the zeros above are real).
    auto engine = makeEngine(
        {.sampleRate = 48000, .blockFrames = 512, .outputChannels = 1, .gainSmoothingSeconds = 0.0});
    Engine& e = *engine;
    auto b = e.createBus({.name = "B"});
    auto src = e.createBus({.name = "S"});
    REQUIRE(e.setInserts(*b, {std::make_shared<LatencyNode>(30), std::make_shared<DifferenceNode>()}).ok());
    REQUIRE(e.setInsertSidechain(*b, 1, *src).ok());
    REQUIRE(e.setInsertSidechain(*b, 1, BusHandle{}).ok());
    CHECK(!e.setInsertSidechain(*b, 1, *b).ok());
    const std::vector<float> signal = rampSignal(100);
    e.play(loadSamples(e, signal, 1, 48000), {.bus = *b, .startFrame = 0});
    const auto out = renderFrames(e, 300);
    CHECK(out[29] == 0.0f);
    CHECK(out[30] == signal[0]);
    CHECK(out[129] == signal[99]);
}

TEST_CASE("Ducking: a frozen virtual voice's end counts from the virtual grid point at or after it",
          "[engine][ducking]") {
    // Under the muted sink the dialogue voice is virtual and frozen; its end (frame 4000) is noticed at the
    // next 128-frame grid point, 4096, at every block size.
    std::vector<std::vector<float>> renders;
    for (const int block : {1, 64, 479, 4096}) {
        DuckScene s = duckScene(-80.0);
        Engine& e = *s.engine;
        REQUIRE(e.addDuckRule({.target = s.music,
                               .source = s.dialogue,
                               .depthDb = -10.0,
                               .attackFrames = 0,
                               .releaseFrames = 0})
                    .ok());
        e.play(loadSamples(e, constant(3000, 0.25f), 1, 48000), {.bus = s.dialogue, .startFrame = 1000});
        renders.push_back(renderFrames(e, 6000, block));
    }
    const float ducked = float(kMusicLevel * dbToGain(-10.0));
    CHECK(renders[0][999] == kMusicLevel);
    CHECK(renders[0][1000] == Approx(ducked).margin(1e-7));
    CHECK(renders[0][4095] == Approx(ducked).margin(1e-7));
    CHECK(renders[0][4096] == kMusicLevel);
    for (size_t i = 1; i < renders.size(); ++i)
        REQUIRE(renders[i] == renders[0]);
}
