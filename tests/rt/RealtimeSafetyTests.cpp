// The audio thread never waits: a busy scene rendered on a real-time thread while the control thread
// keeps editing it makes no allocation, lock or file I/O inside Engine::render().
#include "Interpose.h"
#include "LatencyNode.h"
#include "TestSupport.h"

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <thread>

using namespace segue;
using namespace segue::test;

TEST_CASE("The interposer sees allocations made inside a render", "[rt]") {
    // Proves the test below can fail: the same counters move when a render allocates.
    const auto before = RenderCallCounts::now();
    // Called through volatile pointers so that the compiler cannot elide the pair.
    void* (*volatile allocate)(size_t) = std::malloc;
    void (*volatile release)(void*) = std::free;
    detail::t_insideRender = true;
    void* p = allocate(64);
    release(p);
    detail::t_insideRender = false;
    const auto after = RenderCallCounts::now();
    REQUIRE(after.allocations - before.allocations == 1);
    REQUIRE(after.frees - before.frees == 1);
}

TEST_CASE("A busy scene renders with no allocation, lock or I/O on the audio thread", "[rt]") {
    EngineConfig config{.sampleRate = 48000,
                        .blockFrames = 256,
                        .outputChannels = 2,
                        .voiceCapacity = 64,
                        .streamCapacity = 4,
                        .stealPolicy = StealPolicy::Quietest,
                        .interpolation = InterpolationTier::Sinc,
                        .renderMode = RenderMode::RealTime};
    auto created = Engine::create(config);
    REQUIRE(created.ok());
    Engine& engine = **created;
    const std::string dir = makeTempDir("rt");
    writeWav(dir + "/tone.wav", sine(440.0, 44100, 44100, 2, 0.2), 2, 44100);
    writeWav(dir + "/long.wav", sine(220.0, 48000, 48000 * 6, 1, 0.2), 1, 48000);
    auto tone = engine.loadSound(dir + "/tone.wav");
    auto stem = engine.loadSound(dir + "/long.wav", {.stream = StreamMode::Stream});
    REQUIRE(tone.ok());
    REQUIRE(stem.ok());
    auto fx = engine.createBus({.name = "fx", .gainDb = -6.0});
    auto music = engine.createBus({.name = "music", .gainDb = -3.0});
    REQUIRE((fx.ok() && music.ok()));
    auto filter = createBuiltinNode({"filter", {{"cutoff_hz", 2000.0}, {"q", 4.0}}}, "/buses/0/inserts/0");
    auto delay = createBuiltinNode({"delay", {{"time_s", 0.25}, {"feedback", 0.6}, {"mix", 0.5}}},
                                   "/buses/0/inserts/1");
    REQUIRE((filter.ok() && delay.ok()));
    REQUIRE(engine.setInserts(*fx, {*filter, *delay}).ok());
    REQUIRE(engine.setSend(*music, *fx, -6.0).ok());
    // An insert with latency: the music path is compensated, so the master and fx's voices go through
    // latency lines too.
    REQUIRE(engine.setInserts(*music, {std::make_shared<LatencyNode>(37)}).ok());
    REQUIRE(engine.outputLatencyFrames() == 37);
    auto far = engine.createBus({.name = "far", .gainDb = -140.0});
    REQUIRE(far.ok());
    const VoiceGroup groups[2] = {engine.createVoiceGroup(), engine.createVoiceGroup()};
    BusHandle tempBus{};

    std::atomic<bool> running{true};
    std::atomic<long> blocks{0};
    const auto before = RenderCallCounts::now();
    std::thread audio([&] {
        ScopedAudioThread role;
        std::vector<float> out(256 * 2);
        while (running.load(std::memory_order_acquire)) {
            engine.render(out.data(), 256);
            blocks.fetch_add(1, std::memory_order_relaxed);
        }
    });
    // The control thread plays, stops, automates and edits the graph while the audio thread renders.
    uint32_t seed = 1;
    auto random = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
    std::vector<VoiceHandle> voices;
    for (int round = 0; round < 400; ++round) {
        const int64_t now = engine.renderedFrames();
        PlayParams params{.bus = (random() & 1) ? *music : *fx,
                          .gainDb = -12.0 - double(random() % 12),
                          .pan = double(int(random() % 200) - 100) / 100.0,
                          .pitchSemitones = double(int(random() % 24) - 12),
                          .loop = LoopMode::Loop,
                          .startFrame = now + int64_t(random() % 2000),
                          .fadeIn = {int64_t(random() % 500), FadeCurve::SCurve}};
        // Two voice groups (two scene instances): one of them stopped now and then, cancelling its starts
        // still waiting in the pending heap.
        params.group = groups[size_t(round % 2)];
        voices.push_back(engine.play(*tone, params));
        if (round % 70 == 69) engine.stopGroup(groups[0], {64, FadeCurve::Linear});
        // Voices frozen on a far bus, woken by a full re-decision (one merge) when its gain rises.
        engine.play(*tone, {.bus = *far, .group = groups[1], .gainDb = -20.0, .loop = LoopMode::Loop});
        engine.setBusGain(*far, -140.0 + 0.01 * double(round % 50), -1, 0);
        // A bus created and destroyed: its slot is reused and its voices end when it goes.
        if (round % 90 == 10) {
            auto temp = engine.createBus({.name = "temp"});
            REQUIRE(temp.ok());
            engine.play(*tone, {.bus = *temp, .loop = LoopMode::Loop});
            tempBus = *temp;
        }
        if (round % 90 == 40) REQUIRE(engine.destroyBus(tempBus).ok());
        if (round % 50 == 0) engine.play(*stem, {.bus = *music, .gainDb = -12.0});
        if (voices.size() > 8) {
            engine.stop(voices[random() % voices.size()], {int64_t(random() % 300), FadeCurve::EqualPower},
                        now + 100);
            engine.setVoicePitch(voices[random() % voices.size()], double(int(random() % 7) - 3), -1, 2000);
            engine.setVoicePan(voices[random() % voices.size()], -0.5, now + 50, 500);
        }
        engine.setBusGain(*music, -double(random() % 20), now + int64_t(random() % 1000), 480);
        engine.setInsertParameter(*fx, 0, 1, 200.0 + double(random() % 8000), now + int64_t(random() % 500));
        if (round % 40 == 0) engine.setBusMute(*fx, (round / 40) % 2 == 1, now + 10);
        if (round % 60 == 0) engine.setBusSolo(*music, (round / 60) % 2 == 1, now + 10);
        if (round % 100 == 0) REQUIRE(engine.setSend(*music, *fx, -double(round % 12)).ok()); // a new plan
        if (round % 100 == 50) // a new plan whose latency lines are new
            REQUIRE(engine.setInserts(*music, {std::make_shared<LatencyNode>(37 + round / 100)}).ok());
        engine.update();
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    while (blocks.load() < 2000)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    running.store(false);
    audio.join();
    const auto after = RenderCallCounts::now();
    engine.update();
    const EngineStats stats = engine.stats();
    INFO("blocks rendered " << blocks.load() << ", voices started " << stats.voicesStarted << ", stolen "
                            << stats.voicesStolen << ", plan swaps " << stats.planSwaps);
    REQUIRE(stats.voicesStarted >= 100);
    REQUIRE(stats.voicesStolen > 0);
    REQUIRE(stats.planSwaps >= 4);
    REQUIRE(after.allocations - before.allocations == 0);
    REQUIRE(after.frees - before.frees == 0);
    REQUIRE(after.locks - before.locks == 0);
    REQUIRE(after.io - before.io == 0);
}
