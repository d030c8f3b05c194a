// Latency compensation: parallel paths through inserts with latency reach the output at the same frame.
#include "EngineTestUtil.h"
#include "LatencyNode.h"

#include <cmath>

using namespace segue;
using namespace segue::test;

namespace {

std::unique_ptr<Engine> monoEngine(int blockFrames = 64) {
    return makeEngine(
        {.sampleRate = 48000, .blockFrames = blockFrames, .outputChannels = 1, .gainSmoothingSeconds = 0.0});
}

std::shared_ptr<Node> latency(int frames) {
    return std::make_shared<LatencyNode>(frames);
}

double dbGain(double db) {
    return std::pow(10.0, db / 20.0);
}

// Index of the first non-zero sample, or -1.
int64_t firstSound(const std::vector<float>& out) {
    for (size_t i = 0; i < out.size(); ++i)
        if (out[i] != 0.0f) return int64_t(i);
    return -1;
}

// C (30 frames of latency) under G (20) to the master; D (none) to the master and, through a send at
// 0 dB, to S (7). Voices of a 10-frame ramp at frame 0 on every bus, each at its own gain.
struct Graph {
    std::unique_ptr<Engine> engine;
    double sum = 0.0; // the gains of every path a voice takes to the output
};
Graph nestedGraph(int blockFrames) {
    Graph g{monoEngine(blockFrames)};
    Engine& e = *g.engine;
    const SoundHandle ramp = loadSamples(e, rampSignal(10), 1, 48000);
    auto group = e.createBus({.name = "G"});
    REQUIRE(group.ok());
    auto child = e.createBus({.name = "C", .parent = *group});
    auto dry = e.createBus({.name = "D"});
    auto side = e.createBus({.name = "S"});
    REQUIRE((child.ok() && dry.ok() && side.ok()));
    REQUIRE(e.setInserts(*child, {latency(30)}).ok());
    REQUIRE(e.setInserts(*group, {latency(20)}).ok());
    REQUIRE(e.setInserts(*side, {latency(7)}).ok());
    REQUIRE(e.setSend(*dry, *side, 0.0).ok());
    const std::pair<BusHandle, double> voices[] = {
        {*child, -1.0}, {*group, -2.0}, {*dry, -3.0}, {*side, -4.0}};
    for (const auto& [bus, db] : voices) {
        e.play(ramp, {.bus = bus, .gainDb = db, .startFrame = 0});
        g.sum += dbGain(db);
    }
    g.sum += dbGain(-3.0); // D's voice again through its send into S
    return g;
}

} // namespace

TEST_CASE("Latency: a dry path is delayed to meet a path through an insert with latency",
          "[engine][latency]") {
    auto engine = monoEngine();
    const std::vector<float> signal = rampSignal(500);
    const SoundHandle sound = loadSamples(*engine, signal, 1, 48000);
    auto wet = engine->createBus({.name = "wet"});
    auto dry = engine->createBus({.name = "dry"});
    REQUIRE((wet.ok() && dry.ok()));
    REQUIRE(engine->outputLatencyFrames() == 0);
    REQUIRE(engine->setInserts(*wet, {latency(100)}).ok());
    REQUIRE(engine->outputLatencyFrames() == 100);
    engine->play(sound, {.bus = *wet, .startFrame = 0});
    engine->play(sound, {.bus = *dry, .startFrame = 0});
    const auto out = renderFrames(*engine, 1000);
    // One copy at twice the level, 100 frames late: no comb of two copies 100 frames apart.
    for (int64_t i = 0; i < 1000; ++i) {
        const float expected = i >= 100 && i < 600 ? 2.0f * signal[size_t(i - 100)] : 0.0f;
        INFO("frame " << i);
        REQUIRE(out[size_t(i)] == expected);
    }
}

TEST_CASE("Latency: nested groups and sends line up every path at the largest total", "[engine][latency]") {
    Graph g = nestedGraph(64);
    // C's path is 30 + 20; every other path is delayed to 50.
    REQUIRE(g.engine->outputLatencyFrames() == 50);
    const auto out = renderFrames(*g.engine, 400);
    const std::vector<float> ramp = rampSignal(10);
    REQUIRE(firstSound(out) == 50);
    for (int64_t i = 0; i < 400; ++i) {
        const double expected = i >= 50 && i < 60 ? g.sum * ramp[size_t(i - 50)] : 0.0;
        INFO("frame " << i);
        REQUIRE(out[size_t(i)] == Approx(expected).margin(1e-6));
    }
}

TEST_CASE("Latency: compensation renders bit-identically at any block size", "[engine][latency]") {
    const auto reference = renderFrames(*nestedGraph(64).engine, 700);
    for (int block : {1, 7, 50, 61, 512}) {
        INFO("block " << block);
        const auto out = renderFrames(*nestedGraph(block).engine, 700);
        REQUIRE(out == reference);
    }
}

TEST_CASE("Latency: a short sound on a skipped bus still leaves its delay line", "[engine][latency]") {
    // The dry bus has input for 10 frames only, then is skipped; its delayed copy must still arrive.
    auto engine = monoEngine(16);
    const SoundHandle click = loadSamples(*engine, rampSignal(10), 1, 48000);
    auto wet = engine->createBus({.name = "wet"});
    auto dry = engine->createBus({.name = "dry"});
    REQUIRE((wet.ok() && dry.ok()));
    REQUIRE(engine->setInserts(*wet, {latency(300)}).ok());
    engine->play(click, {.bus = *dry, .startFrame = 0});
    const auto out = renderFrames(*engine, 400);
    REQUIRE(firstSound(out) == 300);
    REQUIRE(out[300] == rampSignal(10)[0]);
    REQUIRE(out[309] == rampSignal(10)[9]);
    REQUIRE(out[310] == 0.0f);
}

TEST_CASE("Latency: a plan swap keeps the audio in flight, and a new latency re-aligns", "[engine][latency]") {
    auto engine = monoEngine();
    const SoundHandle click = loadSamples(*engine, rampSignal(10), 1, 48000);
    auto wet = engine->createBus({.name = "wet"});
    auto dry = engine->createBus({.name = "dry"});
    REQUIRE((wet.ok() && dry.ok()));
    REQUIRE(engine->setInserts(*wet, {latency(200)}).ok());
    engine->play(click, {.bus = *dry, .startFrame = 0});
    auto first = renderFrames(*engine, 128);            // the click is inside dry's 200-frame line now
    REQUIRE(engine->createBus({.name = "other"}).ok()); // a new plan with the same latencies
    REQUIRE(engine->setSend(*dry, engine->findBus("other").value(), -6.0).ok()); // and another
    auto second = renderFrames(*engine, 256);
    first.insert(first.end(), second.begin(), second.end());
    REQUIRE(firstSound(first) == 200);
    // Exactly one copy: the click had left dry before the send into "other" existed.
    for (int i = 0; i < 10; ++i)
        REQUIRE(first[size_t(200 + i)] == rampSignal(10)[size_t(i)]);
    REQUIRE(first[210] == 0.0f);
    // A different latency re-aligns: the wet path grows to 500, dry's line is replaced.
    REQUIRE(engine->setInserts(*wet, {latency(500)}).ok());
    REQUIRE(engine->outputLatencyFrames() == 500);
    const int64_t now = engine->renderedFrames();
    engine->play(click, {.bus = *dry, .startFrame = now + 10});
    const auto third = renderFrames(*engine, 700);
    REQUIRE(firstSound(third) == 510);
}

TEST_CASE("Latency: the master's own inserts add to the output latency, not to the alignment",
          "[engine][latency]") {
    auto engine = monoEngine();
    const SoundHandle click = loadSamples(*engine, rampSignal(10), 1, 48000);
    REQUIRE(engine->setInserts(engine->masterBus(), {latency(40)}).ok());
    auto bus = engine->createBus({.name = "a"});
    REQUIRE(bus.ok());
    REQUIRE(engine->outputLatencyFrames() == 40);
    engine->play(click, {.bus = *bus, .startFrame = 0});
    engine->play(click, {.startFrame = 0}); // on the master itself
    const auto out = renderFrames(*engine, 200);
    REQUIRE(firstSound(out) == 40);
    REQUIRE(out[40] == 2.0f * rampSignal(10)[0]);
}
