// The audio thread never waits: a busy scene rendered on a real-time thread while the control thread
// keeps editing it makes no allocation, lock or file I/O inside Engine::render(); and the game thread's
// own calls take no lock while the loader works.
#include "Interpose.h"
#include "LatencyNode.h"
#include "TestSupport.h"

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"
#include "segue/core/spatial/Hrtf.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

using namespace segue;
using namespace segue::test;

namespace {

// Renders `engine` in blocks of 256 frames on a thread registered as the audio thread until stopAfter();
// counts the blocks and sums the output's energy (outside render(), where nothing is counted).
class AudioThread {
public:
    explicit AudioThread(Engine& engine)
        : m_thread([this, &engine] {
              ScopedAudioThread role;
              std::vector<float> out(256 * size_t(engine.config().outputChannels));
              double sum = 0.0;
              while (m_running.load(std::memory_order_acquire)) {
                  engine.render(out.data(), 256);
                  for (const float x : out)
                      sum += double(x) * x;
                  m_blocks.fetch_add(1, std::memory_order_relaxed);
              }
              m_energy.store(sum);
          }) {}
    // Waits until at least `blocks` blocks have rendered, then stops the thread.
    void stopAfter(long blocks) {
        while (m_blocks.load() < blocks)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        m_running.store(false, std::memory_order_release);
        m_thread.join();
    }
    long blocks() const { return m_blocks.load(); }
    double energy() const { return m_energy.load(); }

private:
    std::atomic<bool> m_running{true};
    std::atomic<long> m_blocks{0};
    std::atomic<double> m_energy{0.0};
    std::thread m_thread; // last: it starts once the members it uses exist
};

void requireNoRealtimeCalls(const RenderCallCounts& before, const RenderCallCounts& after) {
    REQUIRE(after.allocations - before.allocations == 0);
    REQUIRE(after.frees - before.frees == 0);
    REQUIRE(after.locks - before.locks == 0);
    REQUIRE(after.io - before.io == 0);
}

} // namespace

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
    // In stereo, and in 7.1 (every bus, send and latency line of eight channels).
    const bool surround = GENERATE(false, true);
    INFO((surround ? "7.1" : "stereo"));
    EngineConfig config{.sampleRate = 48000,
                        .blockFrames = 256,
                        .outputChannels = surround ? 8 : 2,
                        .outputLayout = surround ? std::optional(spatial::Layout::Surround71) : std::nullopt,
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

    const auto before = RenderCallCounts::now();
    AudioThread audio(engine);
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
    audio.stopAfter(2000);
    const auto after = RenderCallCounts::now();
    engine.update();
    const EngineStats stats = engine.stats();
    INFO("blocks rendered " << audio.blocks() << ", voices started " << stats.voicesStarted << ", stolen "
                            << stats.voicesStolen << ", plan swaps " << stats.planSwaps);
    REQUIRE(stats.voicesStarted >= 100);
    REQUIRE(stats.voicesStolen > 0);
    REQUIRE(stats.planSwaps >= 4);
    requireNoRealtimeCalls(before, after);
}

namespace {

// Emitters flying, circling and hopping (velocities and positions only), doppler, cones, occlusion,
// two listeners switched on and off, a streamed 3D voice, voices far enough to turn virtual, plays
// and stops: every 3D command the game sends while the audio thread renders. With `hrtf`, binaural.
void renderMovingSpatialVoices(std::shared_ptr<const spatial::Hrtf> hrtf) {
    EngineConfig config{.sampleRate = 48000,
                        .blockFrames = 256,
                        .outputChannels = 2,
                        .hrtf = std::move(hrtf),
                        .voiceCapacity = 48,
                        .streamCapacity = 2,
                        .interpolation = InterpolationTier::Sinc,
                        .renderMode = RenderMode::RealTime};
    auto created = Engine::create(config);
    REQUIRE(created.ok());
    Engine& engine = **created;
    const std::string dir = makeTempDir("rt-spatial");
    writeWav(dir + "/tone.wav", sine(440.0, 44100, 44100, 2, 0.2), 2, 44100);
    writeWav(dir + "/engine.wav", sine(110.0, 48000, 48000 * 6, 1, 0.2), 1, 48000);
    auto tone = engine.loadSound(dir + "/tone.wav");
    auto hum = engine.loadSound(dir + "/engine.wav", {.stream = StreamMode::Stream});
    REQUIRE((tone.ok() && hum.ok()));
    REQUIRE(engine.setListener(1, {50.0, 0.0, 0.0}, {}, {0.0, 0.0, -1.0}, {0.0, 1.0, 0.0}).ok());

    const auto before = RenderCallCounts::now();
    AudioThread audio(engine);
    uint32_t seed = 3;
    auto random = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
    auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * double(random() % 10000) / 10000.0; };
    std::vector<VoiceHandle> voices;
    int spatialCalls = 0;
    for (int round = 0; round < 300; ++round) {
        const int64_t now = engine.renderedFrames();
        Voice3D desc;
        desc.position = {uniform(-80.0, 80.0), uniform(-2.0, 2.0), uniform(-80.0, 10.0)};
        desc.velocity = {uniform(-40.0, 40.0), 0.0, uniform(-20.0, 20.0)};
        desc.direction = (round % 3 == 0) ? spatial::Vec3{1.0, 0.0, 0.0} : spatial::Vec3{};
        desc.cone = {.innerAngleDeg = 90.0, .outerAngleDeg = 270.0, .outerGain = 0.2};
        desc.coneOuterLowpassHz = 1200.0;
        desc.dopplerFactor = double(round % 3);
        desc.spread = uniform(0.0, 0.5);
        desc.distanceModel =
            (round % 4 == 0) ? spatial::DistanceModel::LinearClamped : spatial::DistanceModel::InverseClamped;
        desc.distance = {1.0, 60.0, 1.0};
        if (round % 2 == 0)
            voices.push_back(engine.play(*tone, {.gainDb = -18.0,
                                                 .loop = LoopMode::Loop,
                                                 .startFrame = now + int64_t(random() % 256),
                                                 .spatial = desc}));
        if (round % 75 == 0) voices.push_back(engine.play(*hum, {.gainDb = -18.0, .spatial = desc}));
        for (size_t k = 0; k < voices.size(); ++k) {
            // Moved every round (a game frame): with velocities for some, positions only for the others.
            const spatial::Vec3 p{uniform(-60.0, 60.0), 0.0, uniform(-60.0, 5.0)};
            const spatial::Vec3 v = k % 2 ? spatial::Vec3{uniform(-30.0, 30.0), 0.0, 0.0} : spatial::Vec3{};
            if (engine.setVoiceEmitter(voices[k], p, v, {0.0, 0.0, 1.0}, now + int64_t(random() % 700)).ok())
                ++spatialCalls;
        }
        if (!voices.empty() && engine
                                   .setVoiceOcclusion(voices[random() % voices.size()], uniform(0.0, 1.0),
                                                      uniform(0.0, 1.0), now + 100, 960)
                                   .ok())
            ++spatialCalls;
        REQUIRE(engine
                    .setListener(0, {uniform(-5.0, 5.0), 0.0, 0.0}, {uniform(-3.0, 3.0), 0.0, 0.0},
                                 {std::sin(0.05 * round), 0.0, -std::cos(0.05 * round)}, {0.0, 1.0, 0.0},
                                 now + 64)
                    .ok());
        if (round % 50 == 10) REQUIRE(engine.enableListener(1, now + 10).ok());
        if (round % 50 == 35) REQUIRE(engine.disableListener(1, now + 10).ok());
        if (voices.size() > 16) {
            engine.stop(voices.front(), {int64_t(random() % 400), FadeCurve::EqualPower}, now + 200);
            voices.erase(voices.begin());
        }
        engine.update();
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    audio.stopAfter(2000);
    const auto after = RenderCallCounts::now();
    engine.update();
    const EngineStats stats = engine.stats();
    INFO("blocks " << audio.blocks() << ", voices started " << stats.voicesStarted << ", 3D calls "
                   << spatialCalls << ", virtual voice-frames " << stats.virtualVoiceFrames << ", energy "
                   << audio.energy());
    REQUIRE(stats.voicesStarted >=
            100); // of 154 plays (a start the stop of the oldest overtakes is cancelled)
    REQUIRE(spatialCalls >= 2000);
    REQUIRE(stats.virtualVoiceFrames > 0); // some were far enough to turn virtual
    REQUIRE(audio.energy() > 1.0);         // and the others were heard
    requireNoRealtimeCalls(before, after);
}

} // namespace

TEST_CASE("Moving 3D voices render with no allocation, lock or I/O on the audio thread", "[rt][spatial]") {
    renderMovingSpatialVoices(nullptr);
}

TEST_CASE("Moving binaural 3D voices render with no allocation, lock or I/O on the audio thread",
          "[rt][spatial][binaural]") {
    // The same game, every 3D voice through its BinauralRenderer (setTarget at the grid, resets at starts
    // and returns from virtual, silence before doppler's first sound).
    auto hrtf = spatial::Hrtf::load("/usr/share/libmysofa/MIT_KEMAR_normal_pinna.sofa",
                                    spatial::HrtfConfig{.sampleRate = 48000});
    REQUIRE(hrtf.ok());
    renderMovingSpatialVoices(*hrtf);
}

TEST_CASE("The interposer sees a lock taken inside a watched scope", "[rt]") {
    // Proves the test below can fail: a mutex locked on a watched thread is counted.
    std::mutex mutex;
    const long before = g_watchedLocks.load();
    {
        WatchLocks watch;
        const std::lock_guard lock(mutex);
    }
    REQUIRE(g_watchedLocks.load() - before == 1);
}

TEST_CASE("No game-thread call waits on the loader while a 60 s file loads and streams play", "[rt]") {
    // The loader hand-off is lock-free: a play of a streamed sound (which opens its stream), an async
    // load (which queues a decode) and every other call a game makes per frame take no lock, so a
    // loader thread descheduled mid-work can never stall the game thread.
    EngineConfig config{.sampleRate = 48000,
                        .blockFrames = 256,
                        .outputChannels = 2,
                        .voiceCapacity = 64,
                        .streamCapacity = 8,
                        .renderMode = RenderMode::RealTime};
    auto created = Engine::create(config);
    REQUIRE(created.ok());
    Engine& engine = **created;
    const std::string dir = makeTempDir("rt-loader");
    writeWav(dir + "/click.wav", sine(880.0, 48000, 4800, 1, 0.2), 1, 48000);
    writeWav(dir + "/stem.wav", sine(220.0, 48000, 48000 * 4, 2, 0.2), 2, 48000);
    writeWav(dir + "/minute.wav", sine(110.0, 48000, 48000 * 60, 2, 0.2), 2, 48000);
    auto click = engine.loadSound(dir + "/click.wav");
    auto stem = engine.loadSound(dir + "/stem.wav", {.stream = StreamMode::Stream});
    REQUIRE((click.ok() && stem.ok()));
    auto bus = engine.createBus({.name = "sfx"});
    REQUIRE(bus.ok());

    std::atomic<bool> running{true};
    std::thread audio([&] {
        ScopedAudioThread role;
        std::vector<float> out(256 * size_t(config.outputChannels));
        while (running.load(std::memory_order_acquire)) {
            engine.render(out.data(), 256);
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
    });
    const long before = g_watchedLocks.load();
    SoundHandle minute{};
    std::vector<VoiceHandle> voices;
    int framesWhileLoading = 0, streamedPlays = 0;
    for (int frame = 0; frame < 240; ++frame) {
        WatchLocks watch;      // everything below, on this (the game) thread
        if (frame % 40 == 0) { // a new level's minute-long file, the last one's dropped
            if (frame > 0) engine.unloadSound(minute);
            minute = engine.loadSoundAsync(dir + "/minute.wav");
        }
        if (engine.soundState(minute) == SoundState::Loading) ++framesWhileLoading;
        if (frame % 3 == 0) {
            voices.push_back(engine.play(*stem, {.bus = *bus, .gainDb = -18.0}));
            ++streamedPlays;
        }
        voices.push_back(engine.play(*click, {.bus = *bus, .gainDb = -12.0}));
        if (frame % 20 == 0) voices.push_back(engine.play(minute, {.bus = *bus, .gainDb = -24.0}));
        if (voices.size() > 6) {
            engine.setVoiceGain(voices[voices.size() - 3], -20.0, -1, 480);
            engine.stop(voices.front(), {480, FadeCurve::Linear});
            voices.erase(voices.begin());
        }
        engine.setBusGain(*bus, -double(frame % 6), -1, 256);
        (void)engine.voiceLive(voices.back());
        engine.update();
        (void)engine.usage();
        std::this_thread::sleep_for(std::chrono::microseconds(1500));
    }
    const long locks = g_watchedLocks.load() - before;
    // The minute arrives meanwhile or just after (a wait, outside the watched calls).
    REQUIRE(engine.waitForSound(minute).ok());
    running.store(false);
    audio.join();
    engine.update();
    const EngineStats stats = engine.stats();
    INFO("frames while the minute loaded "
         << framesWhileLoading << ", voices started " << stats.voicesStarted << ", rejected "
         << stats.voicesRejected << ", stream starved frames " << stats.streamStarvedFrames << ", locks "
         << locks);
    // The calls above really ran while a decode did (each of the 6 loads is seen loading at least once,
    // unless the scheduler ran the whole decode between the request and the next call: on a loaded
    // 2-core machine that happens).
    CHECK(framesWhileLoading >= 1);
    CHECK(streamedPlays == 80);
    CHECK(stats.voicesStarted >= 200);
    CHECK(locks == 0);
}
