#include "EngineTestUtil.h"

#include <cmath>

using namespace segue;
using namespace segue::test;

namespace {
std::unique_ptr<Engine> monoEngine() {
    return makeEngine({.sampleRate = 48000, .blockFrames = 64, .outputChannels = 1, .gainSmoothingSeconds = 0.0});
}
} // namespace

TEST_CASE("Bus gains multiply down the tree and sends add", "[engine][bus]") {
    auto engine = monoEngine();
    const std::vector<float> ones(4800, 0.5f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    auto music = engine->createBus({.name = "music", .gainDb = -6.0});
    REQUIRE(music.ok());
    auto stems = engine->createBus({.name = "stems", .parent = *music, .gainDb = -6.0});
    auto fx = engine->createBus({.name = "fx", .gainDb = 0.0});
    REQUIRE((stems.ok() && fx.ok()));
    REQUIRE(engine->setSend(*stems, *fx, -12.0, SendTap::PostFader).ok());
    engine->play(sound, {.bus = *stems});
    const auto out = renderFrames(*engine, 256);
    const double g = [](double db) { return std::pow(10.0, db / 20.0); }(-6.0);
    const double expected = 0.5 * g * g + 0.5 * g * std::pow(10.0, -12.0 / 20.0);
    REQUIRE(out[100] == Approx(expected).epsilon(1e-6));
    REQUIRE(engine->findBus("stems")->id == stems->id);
}

TEST_CASE("Routing cycles are rejected with a clear error and change nothing", "[engine][bus]") {
    auto engine = monoEngine();
    auto a = engine->createBus({.name = "a"});
    auto b = engine->createBus({.name = "b", .parent = *a});
    auto c = engine->createBus({.name = "c", .parent = *b});
    REQUIRE((a.ok() && b.ok() && c.ok()));
    auto cycle = engine->setBusParent(*a, *c);
    REQUIRE_FALSE(cycle.ok());
    REQUIRE(cycle.error().code == ErrorCode::RoutingCycle);
    REQUIRE(cycle.error().message.find("'a'") != std::string::npos);
    REQUIRE(cycle.error().message.find("'c'") != std::string::npos);
    REQUIRE(engine->setSend(*c, *a, -6.0).ok()); // c feeds a through b already: a send adds no cycle
    auto sendCycle = engine->setSend(*a, *c, -6.0);
    REQUIRE_FALSE(sendCycle.ok());
    REQUIRE(sendCycle.error().code == ErrorCode::RoutingCycle);
    REQUIRE(engine->setSend(*a, *a, 0.0).error().code == ErrorCode::RoutingCycle);
    REQUIRE(engine->setSend(*a, *engine->createBus({.name = "d"}), -3.0).ok());
    REQUIRE(engine->createBus({.name = "a"}).error().code == ErrorCode::InvalidArgument);
}

TEST_CASE("Mute and solo ramp at their frame without a click", "[engine][bus]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 50, .outputChannels = 1,
                              .gainSmoothingSeconds = 0.005});
    const std::vector<float> ones(48000, 0.5f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    auto a = engine->createBus({.name = "a"});
    auto b = engine->createBus({.name = "b"});
    engine->play(sound, {.bus = *a});
    engine->play(sound, {.bus = *b, .gainDb = -6.0});
    engine->setBusMute(*a, true, 1000);
    engine->setBusSolo(*a, true, 5000); // a is muted and soloed: b is silenced by the solo
    engine->setBusMute(*a, false, 9000);
    const auto out = renderFrames(*engine, 12000);
    const double bGain = 0.5 * std::pow(10.0, -6.0 / 20.0);
    REQUIRE(out[999] == Approx(0.5 + bGain).epsilon(1e-6));
    REQUIRE(out[1000 + 240] == Approx(bGain).epsilon(1e-6)); // a faded out over 5 ms (240 frames)
    REQUIRE(out[5000 + 240] == Approx(0.0).margin(1e-7));   // b silenced by the solo of a
    REQUIRE(out[9000 + 240] == Approx(0.5).epsilon(1e-6));  // a unmuted, still soloed
    double largestStep = 0.0;
    for (size_t i = 1; i < out.size(); ++i) largestStep = std::max(largestStep, double(std::fabs(out[i] - out[i - 1])));
    REQUIRE(largestStep < 0.5 / 240 * 1.01 + 1e-6); // only the 5 ms ramps move the level
}

TEST_CASE("A bus gain change at a frame ramps from that frame", "[engine][bus]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 64, .outputChannels = 1});
    const std::vector<float> ones(48000, 1.0f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    engine->play(sound);
    engine->setBusGain(engine->masterBus(), -20.0, 1000, 100);
    const auto out = renderFrames(*engine, 2000);
    REQUIRE(out[1000] == 1.0f);
    REQUIRE(out[1050] == Approx(1.0 + (0.1 - 1.0) * 50.0 / 100.0).epsilon(1e-6));
    REQUIRE(out[1100] == Approx(0.1).epsilon(1e-6));
}

TEST_CASE("Bus meters report peak and RMS", "[engine][bus]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 480, .outputChannels = 1});
    const SoundHandle sound = loadSamples(*engine, sine(1000.0, 48000, 48000, 1, 0.5), 1, 48000);
    engine->play(sound, {.loop = LoopMode::Loop});
    renderFrames(*engine, 9600);
    const BusMeter meter = engine->busMeter(engine->masterBus());
    REQUIRE(meter.peak == Approx(0.5).epsilon(1e-3));
    REQUIRE(meter.rms == Approx(0.5 / std::sqrt(2.0)).epsilon(1e-3));
}
