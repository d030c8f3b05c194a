#include "EngineTestUtil.h"

#include "segue/core/Drivers.h"
#include "segue/core/Scene.h"

#include <cstring>
#include <fstream>

using namespace segue;
using namespace segue::test;

namespace {

// A busy graph driven entirely by framed commands: loops, pitch ramps, fades, pans, stops, bus gain
// ramps, mutes and a filter whose cutoff is automated.
std::vector<float> renderBusyGraph(int blockFrames, int callFrames) {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = blockFrames, .outputChannels = 2,
                              .voiceCapacity = 24});
    const SoundHandle tone = loadSamples(*engine, sine(330.0, 44100, 30000, 2, 0.3), 2, 44100);
    const SoundHandle ramp = loadSamples(*engine, rampSignal(7000), 1, 22050);
    auto fx = engine->createBus({.name = "fx", .gainDb = -3.0});
    REQUIRE(fx.ok());
    auto filter = createBuiltinNode({"filter", {{"cutoff_hz", 1500.0}, {"q", 2.0}}}, "/test");
    REQUIRE(filter.ok());
    REQUIRE(engine->setInserts(*fx, {*filter}).ok());
    uint32_t seed = 7;
    auto random = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
    const InterpolationTier tiers[3] = {InterpolationTier::Linear, InterpolationTier::Cubic, InterpolationTier::Sinc};
    for (int i = 0; i < 40; ++i) {
        const int64_t at = int64_t(random() % 40000);
        const VoiceHandle v = engine->play((i % 3) ? tone : ramp,
                                           {.bus = (i % 2) ? *fx : engine->masterBus(),
                                            .gainDb = -double(random() % 18),
                                            .pan = double(int(random() % 200) - 100) / 100.0,
                                            .pitchSemitones = double(int(random() % 25) - 12) / 3.0,
                                            .loop = (i % 4 == 0) ? LoopMode::Loop : LoopMode::Once,
                                            .loopStartFrame = 100, .loopEndFrame = 5000, .startFrame = at,
                                            .fadeIn = {int64_t(random() % 900), FadeCurve(random() % 4)},
                                            .interpolation = tiers[i % 3]});
        engine->setVoicePitch(v, 2.0, at + 500 + int64_t(random() % 3000), int64_t(random() % 4000));
        engine->setVoicePan(v, -0.3, at + int64_t(random() % 3000), 700);
        engine->stop(v, {int64_t(random() % 2000), FadeCurve::EqualPower}, at + 2000 + int64_t(random() % 9000));
    }
    engine->setBusGain(*fx, -12.0, 10007, 3001);
    engine->setBusMute(*fx, true, 20011);
    engine->setBusMute(*fx, false, 25013);
    engine->setInsertParameter(*fx, 0, 1, 400.0, 15017);
    return renderFrames(*engine, 52000, callFrames);
}

} // namespace

TEST_CASE("The same commands render bit-identically at any block size", "[engine][determinism]") {
    const auto reference = renderBusyGraph(512, 512);
    double energy = 0.0;
    for (float x : reference) energy += double(x) * x;
    REQUIRE(energy > 100.0); // the graph really plays
    for (const auto& [block, call] : std::vector<std::pair<int, int>>{{1, 1}, {64, 64}, {479, 479}, {4096, 4096},
                                                                       {512, 333}, {8192, 10000}}) {
        INFO("block " << block << ", render calls of " << call);
        const auto out = renderBusyGraph(block, call);
        REQUIRE(out.size() == reference.size());
        REQUIRE(std::memcmp(out.data(), reference.data(), out.size() * sizeof(float)) == 0);
    }
    const auto again = renderBusyGraph(512, 512);
    REQUIRE(std::memcmp(again.data(), reference.data(), again.size() * sizeof(float)) == 0);
}
