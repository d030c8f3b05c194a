// One engine through a long life: bus slots reused, voices that never outlive their bus, voice groups,
// ids that wrap, and the defects each of these used to have (each test failed before its fix).
#include "EngineTestUtil.h"

#include "engine/EngineImpl.h"

#include <cmath>

using namespace segue;
using namespace segue::test;

namespace {

float peakOf(const std::vector<float>& v, size_t from = 0, size_t to = SIZE_MAX) {
    float p = 0.0f;
    for (size_t i = from; i < std::min(to, v.size()); ++i)
        p = std::max(p, std::fabs(v[i]));
    return p;
}

int countEvents(const std::vector<EngineEvent>& events, EngineEventType type, VoiceEndReason reason) {
    int n = 0;
    for (const EngineEvent& e : events)
        n += e.type == type && e.reason == reason ? 1 : 0;
    return n;
}

} // namespace

TEST_CASE("Bus slots are reused: 8 buses created and destroyed 500 times on one engine",
          "[engine][lifecycle]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .busCapacity = 16});
    std::vector<float> block(512);
    BusHandle first{};
    for (int cycle = 0; cycle < 500; ++cycle) {
        std::vector<BusHandle> buses;
        for (int i = 0; i < 8; ++i) {
            auto bus = engine->createBus({.name = "bus" + std::to_string(i), .gainDb = -6.0});
            REQUIRE(bus.ok());
            buses.push_back(*bus);
        }
        if (cycle == 0) first = buses[0];
        engine->render(block.data(), 256);
        for (BusHandle b : buses)
            REQUIRE(engine->destroyBus(b).ok());
        engine->update();
        REQUIRE(engine->usage().buses == 1);
        REQUIRE(engine->usage().busSlotsFree == 15);
    }
    // The first handle is stale: its slot has held 499 other buses since.
    CHECK_FALSE(engine->busExists(first));
    CHECK_FALSE(engine->destroyBus(first).ok());
    CHECK(engine->setBusGain(first, 0.0)); // a harmless no-op, not a drop
}

TEST_CASE("A bus in a reused slot starts fresh: no gain, mute or meter of the slot's last bus",
          "[engine][lifecycle]") {
    auto engine =
        makeEngine({.sampleRate = 48000, .blockFrames = 128, .busCapacity = 4, .gainSmoothingSeconds = 0.0});
    const SoundHandle dc = loadSamples(*engine, std::vector<float>(48000, 0.5f), 1, 48000);
    auto quiet = engine->createBus({.name = "quiet", .gainDb = -40.0, .muted = true});
    REQUIRE(quiet.ok());
    engine->setBusGain(*quiet, -60.0);
    renderFrames(*engine, 1024);
    REQUIRE(engine->destroyBus(*quiet).ok());
    auto loud = engine->createBus({.name = "loud"});
    REQUIRE(loud.ok());
    CHECK(detail::busSlotOf(loud->id) == detail::busSlotOf(quiet->id)); // the same slot ...
    CHECK_FALSE(*loud == *quiet);                                       // ... under a new generation
    REQUIRE(engine->play(dc, {.bus = *loud}).valid());
    const auto out = renderFrames(*engine, 1024);
    // Mono DC 0.5 through the centre pan law (cos 45 deg) on an unmuted 0 dB bus.
    CHECK(out[2 * 512] == Approx(0.5 * std::sqrt(0.5)).margin(1e-6));
}

TEST_CASE("Voices on a destroyed bus end there and never reach the master", "[engine][lifecycle]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256});
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 48000), 1, 48000);
    auto bus = engine->createBus({.name = "sfx", .gainDb = -12.0});
    REQUIRE(bus.ok());
    const VoiceHandle voice = engine->play(tone, {.bus = *bus, .loop = LoopMode::Loop});
    REQUIRE(voice.valid());
    const auto before = renderFrames(*engine, 2048);
    CHECK(peakOf(before) > 0.05f);
    REQUIRE(engine->destroyBus(*bus).ok());
    const auto after = renderFrames(*engine, 4096);
    CHECK(peakOf(after) == 0.0f); // it used to move to the master, past the bus's -12 dB
    const auto events = engine->takeEvents();
    CHECK(countEvents(events, EngineEventType::VoiceEnded, VoiceEndReason::BusDestroyed) == 1);
    CHECK_FALSE(engine->voiceLive(voice));
    CHECK(engine->usage().liveVoiceIds == 0);
}

TEST_CASE("stopGroup stops one group's voices and cancels its starts sent ahead", "[engine][lifecycle]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256});
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 4800), 1, 48000);
    const VoiceGroup a = engine->createVoiceGroup(), b = engine->createVoiceGroup();
    const VoiceHandle a1 = engine->play(tone, {.group = a, .loop = LoopMode::Loop, .startFrame = 0});
    const VoiceHandle a2 =
        engine->play(tone, {.group = a, .loop = LoopMode::Loop, .startFrame = 9600}); // sent ahead
    const VoiceHandle b1 = engine->play(tone, {.group = b, .loop = LoopMode::Loop, .startFrame = 0});
    REQUIRE((a1.valid() && a2.valid() && b1.valid()));
    renderFrames(*engine, 2048);
    CHECK(engine->groupVoices(a) == 2);
    REQUIRE(engine->stopGroup(a, Fade{.frames = 480}));
    renderFrames(*engine, 19200);
    const auto events = engine->takeEvents();
    CHECK(countEvents(events, EngineEventType::VoiceEnded, VoiceEndReason::GroupStopped) == 1);
    CHECK(countEvents(events, EngineEventType::VoiceRejected, VoiceEndReason::Cancelled) == 1);
    CHECK(engine->groupVoices(a) == 0);
    CHECK(engine->groupVoices(b) == 1); // untouched
    CHECK(engine->voiceLive(b1));
    CHECK(engine->stats().activeVoices == 1);
}

TEST_CASE("The default voice group stamps plays that name none", "[engine][lifecycle]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256});
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 4800), 1, 48000);
    const VoiceGroup g = engine->createVoiceGroup();
    const VoiceGroup previous = engine->setDefaultVoiceGroup(g);
    CHECK_FALSE(previous.valid());
    engine->play(tone, {.loop = LoopMode::Loop});
    engine->setDefaultVoiceGroup(previous);
    engine->play(tone, {.loop = LoopMode::Loop});
    CHECK(engine->groupVoices(g) == 1);
}

TEST_CASE("Voice ids that wrap at 2^32 skip ids still alive", "[engine][lifecycle]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256});
    const SoundHandle tone = loadSamples(*engine, sine(440.0, 48000, 4800), 1, 48000);
    const VoiceHandle v1 = engine->play(tone, {.loop = LoopMode::Loop});
    REQUIRE(v1.id == 1);
    engine->implForTesting().registry.nextVoiceId = 0xFFFFFFFFu;
    const VoiceHandle last = engine->play(tone, {.loop = LoopMode::Loop});
    const VoiceHandle wrapped = engine->play(tone, {.loop = LoopMode::Loop});
    CHECK(last.id == 0xFFFFFFFFu);
    CHECK(wrapped.id == 2); // not 0, not the live 1
    renderFrames(*engine, 512);
    CHECK(engine->stats().activeVoices == 3);
}

TEST_CASE(
    "Stealing a frozen voice thaws it at the command's frame: finite and bit-identical at every block size",
    "[engine][lifecycle][virtual]") {
    // The scene: capacity 2, Oldest, a 480-frame steal fade; A on a bus at -120 dB from frame 10
    // (so A freezes), B at 200 and C at 300 on the master (C steals A while A is frozen), the quiet bus set
    // to 0 dB at frame 310 with no ramp; 24,000 frames.
    const auto render = [](int block) {
        auto engine = makeEngine({.sampleRate = 48000,
                                  .blockFrames = 512,
                                  .voiceCapacity = 2,
                                  .stealPolicy = StealPolicy::Oldest,
                                  .stealFadeFrames = 480});
        const SoundHandle tone = loadSamples(*engine, sine(1000.0, 48000, 4800), 1, 48000);
        auto quiet = engine->createBus({.name = "quiet", .gainDb = -120.0});
        REQUIRE(quiet.ok());
        engine->play(tone, {.bus = *quiet, .loop = LoopMode::Loop, .startFrame = 10});
        engine->play(tone, {.loop = LoopMode::Loop, .startFrame = 200});
        engine->play(tone, {.loop = LoopMode::Loop, .startFrame = 300});
        engine->setBusGain(*quiet, 0.0, 310, 0);
        return renderFrames(*engine, 24000, block);
    };
    const auto reference = render(1);
    for (float x : reference)
        REQUIRE(std::isfinite(x));
    for (int block : {512, 479, 128, 64}) {
        INFO("block size " << block);
        const auto out = render(block);
        size_t nonFinite = 0;
        for (float x : out)
            nonFinite += std::isfinite(x) ? 0 : 1;
        CHECK(nonFinite == 0);
        CHECK(out == reference);
    }
}

TEST_CASE("setInserts prepares only the nodes new to the engine", "[engine][lifecycle]") {
    struct CountingNode final : Node {
        int prepares = 0;
        const char* typeName() const noexcept override { return "counting"; }
        Result<void> prepare(const NodePrepare&) override {
            ++prepares;
            return {};
        }
        ProcessStatus process(const ProcessContext&) noexcept override { return ProcessStatus::Continue; }
        void reset() noexcept override {}
    };
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256});
    auto a = std::make_shared<CountingNode>(), b = std::make_shared<CountingNode>();
    REQUIRE(engine->setInserts(engine->masterBus(), {a}).ok());
    renderFrames(*engine, 256); // a is live on the audio thread now
    REQUIRE(engine->setInserts(engine->masterBus(), {a, b}).ok());
    CHECK(a->prepares == 1); // preparing it again would race with its process()
    CHECK(b->prepares == 1);
    CHECK_FALSE(engine->setInserts(engine->masterBus(), {b, b}).ok());
}

TEST_CASE("An insert reporting more latency than the engine allows is refused, and nothing changes",
          "[engine][lifecycle]") {
    struct LateNode final : Node {
        int latency = 0;
        const char* typeName() const noexcept override { return "late"; }
        Result<void> prepare(const NodePrepare&) override { return {}; }
        int latencyFrames() const noexcept override { return latency; }
        ProcessStatus process(const ProcessContext&) noexcept override { return ProcessStatus::Continue; }
        void reset() noexcept override {}
    };
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .maxLatencySeconds = 1.0});
    auto huge = std::make_shared<LateNode>();
    huge->latency = 1'000'000'000; // a line of GBs
    auto result = engine->setInserts(engine->masterBus(), {huge});
    REQUIRE_FALSE(result.ok());
    CHECK(result.error().code == ErrorCode::LimitExceeded);
    CHECK(result.error().message.find("48000") != std::string::npos);
    CHECK(engine->outputLatencyFrames() == 0);
    CHECK(engine->usage().nodes == 0);
    auto fine = std::make_shared<LateNode>();
    fine->latency = 480;
    REQUIRE(engine->setInserts(engine->masterBus(), {fine}).ok());
    CHECK(engine->outputLatencyFrames() == 480);
}

TEST_CASE("The output layout follows the channel count unless it is set, and must agree with it",
          "[engine][config]") {
    EngineConfig config;
    config.outputChannels = 1;
    CHECK(outputLayoutOf(config) == spatial::Layout::Mono);
    config.outputChannels = 2;
    CHECK(outputLayoutOf(config) == spatial::Layout::Stereo);
    CHECK(validate(config));
    config.outputLayout = spatial::Layout::Mono;
    const Result<void> mismatch = validate(config);
    REQUIRE_FALSE(mismatch);
    CHECK(mismatch.error().message ==
          "EngineConfig.outputChannels: expected 1 (the channels of outputLayout mono), found 2.000000");
    config.outputChannels = 1;
    CHECK(validate(config));
    CHECK(outputLayoutOf(config) == spatial::Layout::Mono);
}
