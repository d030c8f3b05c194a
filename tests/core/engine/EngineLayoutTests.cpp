// Output layouts in the engine (EngineConfig::outputLayout): buses of 1 to 8 channels, 2D voices on the
// front pair, inserts, sends, latency lines, ducking and meters over every channel, and bit-identical
// renders at any block size.
#include "EngineTestUtil.h"
#include "LatencyNode.h"

#include "segue/core/Scene.h"

#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <optional>
#include <tuple>

using namespace segue;
using namespace segue::test;

namespace {

// A stateless test insert that gives every channel past the front pair its own mix of the front pair
// (channel c = a_c L + b_c R), so the surround channels of a bus carry distinct signals.
class SpreadNode final : public Node {
public:
    Result<void> prepare(const NodePrepare&) override { return {}; }
    ProcessStatus process(const ProcessContext& context) noexcept override {
        for (int c = 2; c < context.channels; ++c) {
            const float a = 0.9f - 0.1f * float(c), b = 0.05f * float(c);
            for (int k = 0; k < context.frames; ++k)
                context.outputs[c][k] = a * context.inputs[0][k] + b * context.inputs[1][k];
        }
        return ProcessStatus::Continue;
    }
    void reset() noexcept override {}
    const char* typeName() const noexcept override { return "test-spread"; }
};

// A stateless test insert that moves channel 0 into channel `to` and silences every other channel.
class MoveNode final : public Node {
public:
    explicit MoveNode(int to) : m_to(to) {}
    Result<void> prepare(const NodePrepare&) override { return {}; }
    ProcessStatus process(const ProcessContext& context) noexcept override {
        for (int k = 0; k < context.frames; ++k) {
            const float x = context.inputs[0][k];
            for (int c = 0; c < context.channels; ++c)
                context.outputs[c][k] = c == m_to ? x : 0.0f;
        }
        return ProcessStatus::Continue;
    }
    void reset() noexcept override {}
    const char* typeName() const noexcept override { return "test-move"; }

private:
    int m_to;
};

std::shared_ptr<Node> builtin(const char* type, std::map<std::string, double> params) {
    auto node = createBuiltinNode(SceneInsert{.type = type, .params = std::move(params)}, "/test");
    REQUIRE(node.ok());
    return *node;
}

EngineConfig layoutConfig(std::optional<spatial::Layout> layout, int blockFrames) {
    return EngineConfig{.sampleRate = 48000,
                        .blockFrames = blockFrames,
                        .outputChannels = layout ? spatial::speakerLayout(*layout).channels : 2,
                        .outputLayout = layout,
                        .voiceCapacity = 24};
}

// A busy graph: framed voices with pan, pitch and gain motion on three buses; filter, delay and gain
// inserts; a latency insert (so every other path goes through a compensation line); a pre-fader send; a
// level-triggered ducking rule; bus gain ramps, mutes and insert automation. With `spread`, SpreadNode
// inserts fill the channels past the front pair (in a layout that has them).
std::vector<float> renderBusyGraph(std::optional<spatial::Layout> layout, int blockFrames, bool spread,
                                   int64_t frames = 30000) {
    auto engine = makeEngine(layoutConfig(layout, blockFrames));
    const SoundHandle tone = loadSamples(*engine, sine(330.0, 44100, 30000, 2, 0.3), 2, 44100);
    const SoundHandle ramp = loadSamples(*engine, rampSignal(7000), 1, 22050);
    auto fx = engine->createBus({.name = "fx", .gainDb = -3.0});
    auto wide = engine->createBus({.name = "wide", .gainDb = -6.0});
    auto late = engine->createBus({.name = "late"});
    REQUIRE((fx.ok() && wide.ok() && late.ok()));
    std::vector<std::shared_ptr<Node>> fxChain, wideChain;
    if (spread) fxChain.push_back(std::make_shared<SpreadNode>());
    fxChain.push_back(builtin("filter", {{"cutoff_hz", 1500.0}, {"q", 2.0}}));
    if (spread) wideChain.push_back(std::make_shared<SpreadNode>());
    wideChain.push_back(builtin("delay", {{"time_s", 0.0131}, {"feedback", 0.4}, {"mix", 0.5}}));
    wideChain.push_back(builtin("gain", {{"gain_db", -2.0}}));
    REQUIRE(engine->setInserts(*fx, fxChain).ok());
    REQUIRE(engine->setInserts(*wide, wideChain).ok());
    REQUIRE(engine->setInserts(*late, {std::make_shared<LatencyNode>(97)}).ok());
    REQUIRE(engine->setSend(*fx, *wide, -9.0, SendTap::PreFader).ok());
    REQUIRE(engine
                ->addDuckRule({.target = *late,
                               .source = *fx,
                               .trigger = DuckTrigger::Level,
                               .depthDb = -9.0,
                               .thresholdDb = -30.0,
                               .attackFrames = 300,
                               .releaseFrames = 2000})
                .ok());
    uint32_t seed = 11;
    auto random = [&] { return (seed = seed * 1664525u + 1013904223u) >> 8; };
    const BusHandle buses[4] = {*fx, *wide, *late, engine->masterBus()};
    for (int i = 0; i < 30; ++i) {
        const int64_t at = int64_t(random() % 22000);
        const VoiceHandle v = engine->play((i % 3) ? tone : ramp,
                                           {.bus = buses[i % 4],
                                            .gainDb = -double(random() % 18),
                                            .pan = double(int(random() % 200) - 100) / 100.0,
                                            .pitchSemitones = double(int(random() % 25) - 12) / 3.0,
                                            .loop = (i % 4 == 0) ? LoopMode::Loop : LoopMode::Once,
                                            .loopStartFrame = 100,
                                            .loopEndFrame = 5000,
                                            .startFrame = at,
                                            .fadeIn = {int64_t(random() % 900), FadeCurve(random() % 4)}});
        engine->setVoicePan(v, double(int(random() % 200) - 100) / 100.0, at + int64_t(random() % 3000), 700);
        engine->setVoicePitch(v, 2.0, at + 500 + int64_t(random() % 3000), int64_t(random() % 4000));
        engine->stop(v, {int64_t(random() % 2000), FadeCurve::EqualPower},
                     at + 2000 + int64_t(random() % 6000));
    }
    engine->setBusGain(*fx, -12.0, 10007, 3001);
    engine->setBusMute(*wide, true, 14011);
    engine->setBusMute(*wide, false, 17013);
    engine->setInsertParameter(*fx, spread ? 1 : 0, 1, 400.0, 15017);
    return renderFrames(*engine, frames, blockFrames);
}

// Channel c of interleaved `frames`.
std::vector<float> channel(const std::vector<float>& interleaved, int channels, int c) {
    std::vector<float> out(interleaved.size() / size_t(channels));
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = interleaved[i * size_t(channels) + size_t(c)];
    return out;
}

double energy(const std::vector<float>& x) {
    double sum = 0.0;
    for (const float v : x)
        sum += double(v) * double(v);
    return sum;
}

// A constant mono or stereo sound of 48000 frames.
SoundHandle constantSound(Engine& engine, std::vector<float> frameValues) {
    const int channels = int(frameValues.size());
    std::vector<float> samples(size_t(48000) * size_t(channels));
    for (size_t i = 0; i < samples.size(); ++i)
        samples[i] = frameValues[i % size_t(channels)];
    auto sound = engine.loadSoundFromMemory(std::move(samples), channels, 48000, "constant");
    REQUIRE(sound.ok());
    return *sound;
}

} // namespace

TEST_CASE("Output layouts: 1 to 8 channels, a layout required above 2 and agreeing with the count",
          "[engine][layout][config]") {
    EngineConfig config;
    config.outputChannels = 6;
    Result<void> result = validate(config);
    REQUIRE_FALSE(result);
    CHECK(result.error().message ==
          "EngineConfig.outputChannels: expected 1 or 2 without an outputLayout (more "
          "channels need one: quad 4, 5.1 6, 7.1 8), found 6.000000");
    config.outputChannels = 9;
    config.outputLayout = spatial::Layout::Surround71;
    result = validate(config);
    REQUIRE_FALSE(result);
    CHECK(result.error().message == "EngineConfig.outputChannels: expected 1..8, found 9.000000");
    config.outputChannels = 6;
    result = validate(config);
    REQUIRE_FALSE(result);
    CHECK(result.error().message ==
          "EngineConfig.outputChannels: expected 8 (the channels of outputLayout 7.1), found 6.000000");
    auto refused = Engine::create(config);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().code == ErrorCode::InvalidArgument);
    for (const auto layout : {spatial::Layout::Mono, spatial::Layout::Stereo, spatial::Layout::Quad,
                              spatial::Layout::Surround51, spatial::Layout::Surround71}) {
        config.outputLayout = layout;
        config.outputChannels = spatial::speakerLayout(layout).channels;
        INFO(spatial::toString(layout));
        CHECK(validate(config));
        CHECK(outputLayoutOf(config) == layout);
        auto engine = makeEngine(config);
        // Every bus carries the layout's channels: one block of silence has them all.
        std::vector<float> out(size_t(config.blockFrames) * size_t(config.outputChannels), 1.0f);
        engine->render(out.data(), config.blockFrames);
        CHECK(energy(out) == 0.0);
    }
}

TEST_CASE("A 5.1 engine renders bit-identically at block sizes 1, 64, 479 and 4096", "[engine][layout]") {
    const auto layout = spatial::Layout::Surround51;
    const auto reference = renderBusyGraph(layout, 512, true);
    // Every channel carries signal except the ones no insert writes (none here: the spread fills 2..5).
    for (int c = 0; c < 6; ++c) {
        INFO("channel " << c);
        CHECK(energy(channel(reference, 6, c)) > 10.0);
    }
    for (const int block : {1, 64, 479, 4096}) {
        INFO("block " << block);
        const auto out = renderBusyGraph(layout, block, true);
        REQUIRE(out.size() == reference.size());
        REQUIRE(std::memcmp(out.data(), reference.data(), out.size() * sizeof(float)) == 0);
    }
    // 7.1 and quad as well, at two block sizes each.
    for (const auto other : {spatial::Layout::Surround71, spatial::Layout::Quad}) {
        const int channels = spatial::speakerLayout(other).channels;
        const auto a = renderBusyGraph(other, 479, true, 12000);
        const auto b = renderBusyGraph(other, 64, true, 12000);
        INFO(spatial::toString(other));
        CHECK(energy(channel(a, channels, channels - 1)) > 1.0);
        REQUIRE(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("2D voices play on the front pair of every layout, bit-identical to the stereo engine's L and R",
          "[engine][layout]") {
    const auto stereo = renderBusyGraph(std::nullopt, 479, false);
    const std::vector<float> left = channel(stereo, 2, 0), right = channel(stereo, 2, 1);
    REQUIRE(energy(left) > 10.0);
    REQUIRE(energy(right) > 10.0);
    for (const auto layout : {spatial::Layout::Stereo, spatial::Layout::Quad, spatial::Layout::Surround51,
                              spatial::Layout::Surround71}) {
        INFO(spatial::toString(layout));
        const int channels = spatial::speakerLayout(layout).channels;
        const auto out = renderBusyGraph(layout, 479, false);
        REQUIRE(out.size() == stereo.size() / 2 * size_t(channels));
        CHECK(channel(out, channels, 0) == left);
        CHECK(channel(out, channels, 1) == right);
        for (int c = 2; c < channels; ++c) {
            INFO("channel " << c << " (" << spatial::speakerLayout(layout).names[size_t(c)] << ")");
            CHECK(energy(channel(out, channels, c)) == 0.0);
        }
    }
}

TEST_CASE("2D voices keep the stereo pan law on a 5.1 engine: constant power on L and R, nothing elsewhere",
          "[engine][layout]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 256,
                              .outputChannels = 6,
                              .outputLayout = spatial::Layout::Surround51,
                              .gainSmoothingSeconds = 0.0});
    const SoundHandle mono = constantSound(*engine, {0.5f});
    const SoundHandle stereo = constantSound(*engine, {0.5f, -0.25f});
    for (int step = -4; step <= 4; ++step) {
        const double pan = step / 4.0;
        const VoiceHandle v = engine->play(mono, {.pan = pan});
        const auto out = renderFrames(*engine, 1024);
        engine->stop(v);
        (void)renderFrames(*engine, 512);
        const float* frame = out.data() + 600 * 6;
        const double theta = (pan + 1.0) * std::numbers::pi / 4.0;
        INFO("pan " << pan);
        CHECK(frame[0] == Approx(0.5 * std::cos(theta)).margin(1e-7));
        CHECK(frame[1] == Approx(0.5 * std::sin(theta)).margin(1e-7));
        // Power: a mono source at unit level sums to unit power on the pair, at every pan.
        CHECK(double(frame[0]) * frame[0] + double(frame[1]) * frame[1] == Approx(0.25).margin(1e-7));
        for (int c = 2; c < 6; ++c)
            CHECK(frame[c] == 0.0f);
    }
    // A stereo source: balance, unity at the centre, each side alone at the ends.
    for (const auto& [pan, l, r] : std::vector<std::tuple<double, float, float>>{
             {0.0, 0.5f, -0.25f}, {-1.0, 0.5f, 0.0f}, {1.0, 0.0f, -0.25f}}) {
        const VoiceHandle v = engine->play(stereo, {.pan = pan});
        const auto out = renderFrames(*engine, 1024);
        engine->stop(v);
        (void)renderFrames(*engine, 512);
        const float* frame = out.data() + 600 * 6;
        INFO("stereo source, pan " << pan);
        CHECK(frame[0] == Approx(l).margin(1e-7));
        CHECK(frame[1] == Approx(r).margin(1e-7));
        for (int c = 2; c < 6; ++c)
            CHECK(frame[c] == 0.0f);
    }
}

TEST_CASE("A mono layout is the mono engine of before layouts, bit for bit", "[engine][layout]") {
    auto a = makeEngine({.sampleRate = 48000, .blockFrames = 333, .outputChannels = 1});
    auto b = makeEngine({.sampleRate = 48000,
                         .blockFrames = 333,
                         .outputChannels = 1,
                         .outputLayout = spatial::Layout::Mono});
    for (Engine* e : {a.get(), b.get()}) {
        const SoundHandle tone = loadSamples(*e, sine(440.0, 44100, 20000, 2, 0.4), 2, 44100);
        e->play(tone, {.pan = 0.3, .pitchSemitones = 1.5});
        e->play(tone, {.gainDb = -6.0, .pan = -0.7, .startFrame = 1234});
    }
    const auto outA = renderFrames(*a, 20000), outB = renderFrames(*b, 20000);
    REQUIRE(energy(outA) > 10.0);
    CHECK(outA == outB);
}

TEST_CASE("Meters, sends and level ducking see every channel of a 5.1 bus", "[engine][layout]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 240,
                              .outputChannels = 6,
                              .outputLayout = spatial::Layout::Surround51,
                              .gainSmoothingSeconds = 0.0});
    const SoundHandle dc = constantSound(*engine, {0.5f});
    SECTION("the meter: peak and RMS over the six channels") {
        engine->play(dc); // L = R = 0.5 cos(pi/4), the other four silent
        (void)renderFrames(*engine, 4800);
        const BusMeter meter = engine->busMeter(engine->masterBus());
        const double side = 0.5 * std::cos(std::numbers::pi / 4.0);
        CHECK(meter.peak == Approx(side).margin(1e-7));
        CHECK(meter.rms == Approx(std::sqrt(2.0 * side * side / 6.0)).margin(1e-6));
    }
    SECTION("a pre-fader send carries the surround channels; a level rule hears the LFE alone") {
        auto source = engine->createBus({.name = "source", .gainDb = -144.0}); // post-fader: silent
        auto returns = engine->createBus({.name = "returns"});
        auto lfe = engine->createBus({.name = "lfe"});
        auto target = engine->createBus({.name = "target"});
        REQUIRE((source.ok() && returns.ok() && lfe.ok() && target.ok()));
        REQUIRE(engine->setInserts(*source, {std::make_shared<MoveNode>(4)}).ok()); // all of it on Ls
        REQUIRE(engine->setSend(*source, *returns, -6.0, SendTap::PreFader).ok());
        REQUIRE(engine->setInserts(*lfe, {std::make_shared<MoveNode>(3)}).ok()); // all of it on the LFE
        REQUIRE(engine
                    ->addDuckRule({.target = *target,
                                   .source = *lfe,
                                   .trigger = DuckTrigger::Level,
                                   .depthDb = -12.0,
                                   .thresholdDb = -40.0,
                                   .attackFrames = 0,
                                   .releaseFrames = 48000})
                    .ok());
        engine->play(dc, {.bus = *source, .pan = -1.0});                  // 0.5 on L, moved to Ls
        engine->play(dc, {.bus = *lfe, .pan = -1.0, .startFrame = 2400}); // 0.5 on L, moved to the LFE
        engine->play(dc, {.bus = *target, .pan = -1.0});                  // hard left: 0.5 on L
        const auto out = renderFrames(*engine, 4800);
        const float* before = out.data() + 2000 * 6;
        const float* after = out.data() + 4000 * 6;
        const double send = 0.5 * std::pow(10.0, -6.0 / 20.0);
        CHECK(before[4] == Approx(send).margin(1e-6)); // Ls: the send, the source's own output at -144 dB
        CHECK(after[4] == Approx(send).margin(1e-6));
        CHECK(before[3] == 0.0f);
        CHECK(after[3] == Approx(0.5).margin(1e-7));
        CHECK(before[0] == Approx(0.5).margin(1e-7));                               // not ducked yet
        CHECK(after[0] == Approx(0.5 * std::pow(10.0, -12.0 / 20.0)).margin(1e-6)); // ducked by the LFE
        for (const int c : {1, 2, 5}) {
            CHECK(before[c] == 0.0f);
            CHECK(after[c] == 0.0f);
        }
    }
}
