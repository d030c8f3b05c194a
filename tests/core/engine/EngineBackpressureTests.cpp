// Nothing is lost without a word: commands beyond the queue wait in order on the control side, a drop
// is reported, a late command is counted, the end of every voice reaches the control thread, and a play
// of a sound that is still loading never blocks. Each path with deliberately tiny queues.
#include "EngineTestUtil.h"

#include "engine/EngineImpl.h"

#include <chrono>
#include <thread>

using namespace segue;
using namespace segue::test;

namespace {

int64_t sumCounts(const std::vector<EngineEvent>& events, EngineEventType type) {
    int64_t n = 0;
    for (const EngineEvent& e : events)
        n += e.type == type ? e.count : 0;
    return n;
}
const EngineEvent* findEvent(const std::vector<EngineEvent>& events, EngineEventType type,
                             VoiceHandle voice) {
    for (const EngineEvent& e : events)
        if (e.type == type && e.voice == voice) return &e;
    return nullptr;
}

} // namespace

TEST_CASE("Commands beyond the queue wait in order, and drops beyond the overflow are reported",
          "[engine][backpressure]") {
    auto engine = makeEngine(
        {.sampleRate = 48000, .blockFrames = 256, .commandQueueCapacity = 16, .commandOverflowCapacity = 32});
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 4800), 1, 48000);
    const VoiceHandle v = engine->play(tone, {.loop = LoopMode::Loop});
    REQUIRE(v.valid());
    int accepted = 0, refused = 0;
    for (int i = 0; i < 60; ++i)
        (engine->setVoiceGain(v, -0.1 * i, 100 + i, 0) ? accepted : refused)++;
    CHECK(accepted == 15 + 32); // 16 in flight (the play is one of them), 32 waiting
    CHECK(refused == 13);
    CHECK(engine->stats().commandsDeferred == 32);
    CHECK(engine->stats().commandsDropped == 13);
    CHECK(engine->usage().commandsWaiting == 32);
    renderFrames(*engine, 2048); // update() between blocks moves the waiting ones in
    CHECK(engine->usage().commandsWaiting == 0);
    CHECK(engine->usage().commandsInFlight == 0);
    const auto events = engine->takeEvents();
    CHECK(sumCounts(events, EngineEventType::QueueOverflow) == 13);
}

TEST_CASE("A command due now behind a full window of far-future commands is deferred, then reported late",
          "[engine][backpressure]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .commandQueueCapacity = 16});
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 4800), 1, 48000);
    const VoiceHandle v = engine->play(tone, {.loop = LoopMode::Loop, .startFrame = 0});
    renderFrames(*engine, 256);
    for (int i = 0; i < 16; ++i)
        REQUIRE(engine->setVoicePan(v, 0.0, 4096 + i, 0));
    REQUIRE(engine->stop(v, {}, 512)); // waits on the control side: the window is full
    CHECK(engine->usage().commandsWaiting == 1);
    renderFrames(*engine, 768);
    CHECK(engine->voiceLive(v)); // not yet: the window holds commands for frame 4096
    renderFrames(*engine, 4096);
    CHECK_FALSE(engine->voiceLive(v));
    CHECK(engine->stats().commandsLate == 1);
    const auto events = engine->takeEvents();
    CHECK(sumCounts(events, EngineEventType::CommandsLate) == 1);
    const EngineEvent* ended = findEvent(events, EngineEventType::VoiceEnded, v);
    REQUIRE(ended != nullptr);
    CHECK(ended->frame == 4352); // applied at the block after the window drained, not at 512
}

TEST_CASE("Voice ends are never lost: streams and voice ids come back with a tiny event queue",
          "[engine][backpressure]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 256,
                              .voiceCapacity = 64,
                              .streamCapacity = 2,
                              .streamRingFrames = 16384,
                              .eventQueueCapacity = 16});
    const std::string dir = makeTempDir("engine-backpressure");
    writeWav(dir + "/long.wav", sine(220.0, 48000, 48000), 1, 48000);
    auto streamed = engine->loadSound(dir + "/long.wav", {.stream = StreamMode::Stream});
    REQUIRE(streamed.ok());
    const SoundHandle click = loadSamples(*engine, std::vector<float>(64, 0.25f), 1, 48000);
    for (int round = 0; round < 40; ++round) {
        // 40 starts and ends per round overflow the 16-event queue every round.
        for (int i = 0; i < 40; ++i)
            engine->play(click, {.startFrame = -1});
        const VoiceHandle s = engine->play(*streamed, {});
        REQUIRE(s.valid()); // the old engine leaked a stream slot per lost end: round 2 was refused
        renderFrames(*engine, 512);
        engine->stop(s);
        renderFrames(*engine, 512);
    }
    renderFrames(*engine, 4096);
    CHECK(engine->stats().eventsDropped > 0);
    CHECK(engine->usage().liveVoiceIds == 0);
    CHECK(engine->usage().streamsInUse == 0);
}

TEST_CASE("play() of a sound still loading never waits: on time, late, or rejected as asked",
          "[engine][backpressure]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256});
    const std::string dir = makeTempDir("engine-async");
    writeWav(dir + "/tone.wav", sine(440.0, 48000, 4800), 1, 48000);
    detail::Loader& loader = *engine->implForTesting().loader;
    std::vector<float> block(512);
    const auto renderTo = [&](int64_t frame) {
        while (engine->renderedFrames() < frame) {
            engine->render(block.data(), 256); // a real-time engine: nothing waits for the loader
            engine->update();
        }
    };
    const auto waitReady = [&](SoundHandle s) {
        while (engine->soundState(s) == SoundState::Loading)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    };

    SECTION("it arrives in time: the voice starts on its frame") {
        loader.holdDecodesForTesting(true);
        const SoundHandle s = engine->loadSoundAsync(dir + "/tone.wav");
        const VoiceHandle v = engine->play(s, {.startFrame = 5000});
        REQUIRE(v.valid());
        CHECK(engine->soundState(s) == SoundState::Loading);
        CHECK(engine->usage().deferredPlays == 1);
        renderTo(1024);
        loader.holdDecodesForTesting(false);
        waitReady(s);
        engine->update();
        renderTo(8192);
        const auto events = engine->takeEvents();
        const EngineEvent* started = findEvent(events, EngineEventType::VoiceStarted, v);
        REQUIRE(started != nullptr);
        CHECK(started->frame == 5000);
    }
    SECTION("it arrives late: the voice starts at once, reported with how late") {
        loader.holdDecodesForTesting(true);
        const SoundHandle s = engine->loadSoundAsync(dir + "/tone.wav");
        const VoiceHandle v = engine->play(s, {.startFrame = 512});
        renderTo(2048);
        loader.holdDecodesForTesting(false);
        waitReady(s);
        engine->update();
        renderTo(4096);
        const auto events = engine->takeEvents();
        const EngineEvent* late = findEvent(events, EngineEventType::VoiceLate, v);
        REQUIRE(late != nullptr);
        CHECK(late->count == 2048 - 512);
        const EngineEvent* started = findEvent(events, EngineEventType::VoiceStarted, v);
        REQUIRE(started != nullptr);
        CHECK(started->frame == 2048);
    }
    SECTION("it arrives late with LatePlay::Reject: rejected, never started") {
        loader.holdDecodesForTesting(true);
        const SoundHandle s = engine->loadSoundAsync(dir + "/tone.wav");
        const VoiceHandle v = engine->play(s, {.startFrame = 512, .whenLate = LatePlay::Reject});
        renderTo(2048);
        loader.holdDecodesForTesting(false);
        waitReady(s);
        engine->update();
        const auto events = engine->takeEvents();
        const EngineEvent* rejected = findEvent(events, EngineEventType::VoiceRejected, v);
        REQUIRE(rejected != nullptr);
        CHECK(rejected->reason == VoiceEndReason::Late);
        CHECK(findEvent(events, EngineEventType::VoiceStarted, v) == nullptr);
        CHECK(engine->usage().liveVoiceIds == 0);
    }
    SECTION("its file is missing: the play is rejected when the load fails") {
        loader.holdDecodesForTesting(true);
        const SoundHandle s = engine->loadSoundAsync(dir + "/missing.wav");
        const VoiceHandle v = engine->play(s, {});
        REQUIRE(v.valid());
        loader.holdDecodesForTesting(false);
        while (engine->voiceLive(v)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            engine->update();
        }
        const auto events = engine->takeEvents();
        const EngineEvent* rejected = findEvent(events, EngineEventType::VoiceRejected, v);
        REQUIRE(rejected != nullptr);
        CHECK(rejected->reason == VoiceEndReason::LoadFailed);
        REQUIRE(engine->soundError(s).has_value());
        CHECK(engine->soundError(s)->message.find("missing.wav") != std::string::npos);
        CHECK_FALSE(engine->play(s, {}).valid()); // a failed sound is refused at once
    }
    SECTION("stopped before its sound arrives: cancelled") {
        loader.holdDecodesForTesting(true);
        const SoundHandle s = engine->loadSoundAsync(dir + "/tone.wav");
        const VoiceHandle v = engine->play(s, {});
        REQUIRE(engine->stop(v));
        CHECK_FALSE(engine->voiceLive(v));
        loader.holdDecodesForTesting(false);
        waitReady(s);
        renderTo(2048);
        const auto events = engine->takeEvents();
        CHECK(findEvent(events, EngineEventType::VoiceStarted, v) == nullptr);
    }
}

TEST_CASE("Offline, a play waiting for its sound starts on its frame whatever the loader's speed",
          "[engine][backpressure]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .renderMode = RenderMode::Offline});
    const std::string dir = makeTempDir("engine-async-offline");
    writeWav(dir + "/tone.wav", sine(440.0, 48000, 4800), 1, 48000);
    const SoundHandle s = engine->loadSoundAsync(dir + "/tone.wav");
    const VoiceHandle v = engine->play(s, {.startFrame = 300});
    renderFrames(*engine, 1024); // waitForStreams() waits for the sound before the block that needs it
    const auto events = engine->takeEvents();
    const EngineEvent* started = findEvent(events, EngineEventType::VoiceStarted, v);
    REQUIRE(started != nullptr);
    CHECK(started->frame == 300);
}

TEST_CASE("A block with no room for a mute's fan-out applies the rest of its commands at the next block, "
          "reported late",
          "[engine][backpressure]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 256,
                              .busCapacity = 8,
                              .commandQueueCapacity = 8192,
                              .gainSmoothingSeconds = 0.0});
    const SoundHandle dc = loadSamples(*engine, std::vector<float>(48000, 0.5f), 1, 48000);
    auto bus = engine->createBus({.name = "toggled"});
    REQUIRE(bus.ok());
    engine->play(dc, {.bus = *bus, .loop = LoopMode::Loop});
    for (int i = 0; i < 5001; ++i)
        REQUIRE(engine->setBusMute(*bus, i % 2 == 0, 100)); // ends muted
    const auto out = renderFrames(*engine, 4096);
    CHECK(engine->stats().commandsDropped == 0);
    CHECK(engine->stats().commandsLate > 0);
    CHECK(out[2 * 4000] == 0.0f); // the last mute won
}
