// Numerical stress of the mixer and the built-in nodes: every parameter modulated at audio rate at
// extreme settings, the float render against a double-precision model of the same graph, and voice
// positions after a simulated day. The short form runs in CI; -DSEGUE_LONG_TESTS=ON runs 10 minutes of
// audio per modulation pattern.
#include "TestSupport.h"

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"
#include "segue/core/Threading.h"

#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#ifdef __SSE__
#include <xmmintrin.h>
#endif

using namespace segue;
using namespace segue::test;

namespace {

#if SEGUE_LONG_TESTS
constexpr double kStressSeconds = 600.0;
#else
constexpr double kStressSeconds = 10.0;
#endif

enum class Pattern { Sine1k, RandomPerSample, MinMaxSteps };

// A value in [0, 1] for frame `n` of the pattern.
double modulation(Pattern pattern, int64_t n, std::mt19937_64& rng) {
    switch (pattern) {
    case Pattern::Sine1k: return 0.5 + 0.5 * std::sin(2.0 * std::numbers::pi * 1000.0 * double(n) / 48000.0);
    case Pattern::RandomPerSample: return std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    case Pattern::MinMaxSteps: return (n / 64) % 2 ? 1.0 : 0.0;
    }
    return 0.0;
}

std::unique_ptr<Engine> engineOrFail(const EngineConfig& config) {
    auto engine = Engine::create(config);
    REQUIRE(engine.ok());
    return std::move(*engine);
}

} // namespace

TEST_CASE("Every mixer and node parameter modulated at audio rate stays finite and bounded", "[stress]") {
    const std::string dir = makeTempDir("stress");
    writeWav(dir + "/noise.wav", [] {
        std::vector<float> noise(48000 * 2);
        std::mt19937 rng(3);
        for (float& x : noise) x = std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng);
        return noise;
    }(), 2, 48000);
    for (Pattern pattern : {Pattern::Sine1k, Pattern::RandomPerSample, Pattern::MinMaxSteps}) {
        INFO("pattern " << int(pattern));
        auto engine = engineOrFail({.sampleRate = 48000, .blockFrames = 256, .outputChannels = 2,
                                    .commandQueueCapacity = 8192, .virtualThresholdDb = -INFINITY});
        const SoundHandle sound = *engine->loadSound(dir + "/noise.wav");
        auto fx = engine->createBus({.name = "fx", .gainDb = 0.0});
        REQUIRE(fx.ok());
        std::vector<std::shared_ptr<Node>> chain;
        for (const char* type : {"gain", "filter", "delay"}) chain.push_back(*createBuiltinNode({type, {}, ""}, "/stress"));
        REQUIRE(engine->setInserts(*fx, chain).ok());
        REQUIRE(engine->setSend(*fx, engine->masterBus(), 0.0, SendTap::PreFader).ok());
        std::vector<VoiceHandle> voices;
        for (int i = 0; i < 4; ++i)
            voices.push_back(engine->play(sound, {.bus = *fx, .gainDb = 24.0, .loop = LoopMode::Loop, .startFrame = 0}));
        // Peak bound: 4 voices of a full-scale sound at +24 dB (15.85x), bus and send at +24 dB each, the
        // gain node at +24 dB, the filter's resonance (q 20: 26 dB over the input at most for a bounded
        // TPT filter) and the delay's feedback (<= 0.95: 1 / (1 - 0.95) = 20x).
        const double bound = 4.0 * 15.85 * 15.85 * 15.85 * 2.0 * 20.0 * 20.0 * 15.85;
        std::mt19937_64 rng(11);
        const int64_t total = int64_t(kStressSeconds * 48000.0);
        std::vector<float> out(256 * 2);
        int64_t subnormals = 0, nonFinite = 0;
        double peak = 0.0;
        for (int64_t frame = 0; frame < total; frame += 256) {
            // One command per parameter every 4 frames (the queue holds 8192): audio rate for the engine,
            // whose parameter changes ramp per sample anyway.
            for (int64_t k = 0; k < 256; k += 4) {
                const int64_t at = frame + k;
                const double m = modulation(pattern, at, rng);
                const VoiceHandle v = voices[size_t(k / 4) % voices.size()];
                engine->setVoiceGain(v, -144.0 + 168.0 * m, at, 0);
                engine->setVoicePan(v, -1.0 + 2.0 * m, at, 0);
                engine->setVoicePitch(v, -48.0 + 96.0 * m, at, 0);
                engine->setBusGain(*fx, -144.0 + 168.0 * modulation(pattern, at + 17, rng), at, 0);
                for (int node = 0; node < 3; ++node) {
                    const int count = chain[size_t(node)]->parameterCount();
                    for (int p = 0; p < count; ++p) {
                        const ParameterInfo info = chain[size_t(node)]->parameterInfo(p);
                        const double x = modulation(pattern, at + 31 * (p + 1), rng);
                        engine->setInsertParameter(*fx, node, info.id, info.minValue + (info.maxValue - info.minValue) * x, at);
                    }
                }
            }
            {
                ScopedAudioThread audio;
                engine->render(out.data(), 256);
            }
            engine->update();
            for (float x : out) {
                if (!std::isfinite(x)) ++nonFinite;
                else if (x != 0.0f && std::fabs(x) < FLT_MIN) ++subnormals;
                peak = std::max(peak, double(std::fabs(x)));
            }
        }
        INFO("peak " << peak << ", bound " << bound);
        REQUIRE(nonFinite == 0);
        REQUIRE(subnormals == 0);
        REQUIRE(peak < bound);
        REQUIRE(peak > 0.0);
        REQUIRE(engine->stats().commandsDropped == 0);
    }
}

TEST_CASE("The float render matches a double-precision model of the same graph: SNR >= 100 dB", "[stress]") {
    // Graph: 6 voices (cubic, pitched, panned, gained) on two buses with gains, one bus sending into the
    // other. The model computes every voice in double with the same 3rd-order Lagrange kernel at exact
    // rational positions.
    const int rate = 48000;
    const int64_t frames = 48000;
    const std::string dir = makeTempDir("reference");
    const auto source = sine(441.0, 44100, 44100, 1, 0.4);
    std::vector<float> harmonic(source.size());
    for (size_t i = 0; i < source.size(); ++i)
        harmonic[i] = float(0.3 * std::sin(2.0 * std::numbers::pi * 882.0 * double(i) / 44100.0) + 0.5 * source[i]);
    writeWav(dir + "/tone.wav", harmonic, 1, 44100);
    auto engine = engineOrFail({.sampleRate = rate, .blockFrames = 333, .outputChannels = 2,
                                .interpolation = InterpolationTier::Cubic, .gainSmoothingSeconds = 0.0});
    const SoundHandle sound = *engine->loadSound(dir + "/tone.wav");
    auto a = engine->createBus({.name = "a", .gainDb = -3.0});
    auto b = engine->createBus({.name = "b", .gainDb = -5.0});
    REQUIRE(engine->setSend(*a, *b, -9.0).ok());
    struct V { double semitones, gainDb, pan; bool busA; };
    const V params[6] = {{0, -6, 0.0, true}, {3.5, -9, -0.7, true}, {-7.25, -4, 0.4, false},
                         {12, -12, 1.0, false}, {-12, -8, -1.0, true}, {0.01, -10, 0.2, false}};
    for (const V& p : params)
        engine->play(sound, {.bus = p.busA ? *a : *b, .gainDb = p.gainDb, .pan = p.pan, .pitchSemitones = p.semitones,
                             .loop = LoopMode::Loop, .startFrame = 0});
    std::vector<float> out(size_t(frames) * 2);
    engine->render(out.data(), int(frames));

    auto db = [](double g) { return std::pow(10.0, g / 20.0); };
    std::vector<double> model(size_t(frames) * 2, 0.0);
    const int64_t length = int64_t(harmonic.size());
    // Before the first pass the sound is preceded by silence; after it, the loop wraps.
    auto at = [&](int64_t i) { return i < 0 ? 0.0 : double(harmonic[size_t(i % length)]); };
    for (const V& p : params) {
        const double step = std::exp2(p.semitones / 12.0) * 44100.0 / rate;
        const double theta = (p.pan + 1.0) * std::numbers::pi / 4.0;
        const double busGain = p.busA ? db(-3.0) * (db(-5.0) * db(-9.0) + 1.0) : db(-5.0);
        for (int64_t n = 0; n < frames; ++n) {
            const double pos = step * double(n);
            const int64_t i = int64_t(std::floor(pos));
            const double t = pos - double(i);
            // 4-point Lagrange through i-1, i, i+1, i+2 (the loop wraps at its end).
            const double ym1 = at(i - 1), y0 = at(i), y1 = at(i + 1), y2 = at(i + 2);
            const double v = -t * (t - 1) * (t - 2) / 6 * ym1 + (t + 1) * (t - 1) * (t - 2) / 2 * y0 -
                             (t + 1) * t * (t - 2) / 2 * y1 + (t + 1) * t * (t - 1) / 6 * y2;
            const double g = db(p.gainDb) * busGain;
            model[size_t(n) * 2] += v * g * std::cos(theta);
            model[size_t(n) * 2 + 1] += v * g * std::sin(theta);
        }
    }
    double signal = 0.0, noise = 0.0;
    for (size_t i = 0; i < model.size(); ++i) {
        signal += model[i] * model[i];
        noise += (model[i] - double(out[i])) * (model[i] - double(out[i]));
    }
    const double snrDb = 10.0 * std::log10(signal / noise);
    INFO("SNR " << snrDb << " dB");
    REQUIRE(snrDb >= 100.0);
}

TEST_CASE("A looped voice is on the exact frame after 24 simulated hours", "[stress]") {
    // The voice is inaudible (virtual, frozen) for a day, then made audible: the frames it plays must be
    // the ones the closed form predicts.
    const std::string dir = makeTempDir("day");
    std::vector<float> ramp(48000);
    for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = float(i + 1) / 65536.0f;
    writeWav(dir + "/ramp.wav", ramp, 1, 48000);
    auto engine = engineOrFail({.sampleRate = 48000, .blockFrames = 8192, .outputChannels = 1});
    const SoundHandle sound = *engine->loadSound(dir + "/ramp.wav");
    auto bus = engine->createBus({.name = "quiet", .gainDb = -200.0});
    const double ratio = 1.5; // 1.5 source frames per output frame: exact in 32.32 fixed point
    engine->play(sound, {.bus = *bus, .pitchRatio = ratio, .loop = LoopMode::Loop, .loopStartFrame = 1000,
                         .loopEndFrame = 47001, .startFrame = 0, .interpolation = InterpolationTier::Linear});
    const int64_t day = int64_t(24) * 3600 * 48000;
    engine->setBusGain(*bus, 0.0, day, 0);
    std::vector<float> block(8192);
    const int64_t blocks = day / 8192 + 2;
    for (int64_t b = 0; b < blocks; ++b) engine->render(block.data(), 8192);
    // The last block covers frames [(blocks - 1) * 8192, blocks * 8192), all after `day`.
    const int64_t blockStart = (blocks - 1) * 8192;
    REQUIRE(blockStart >= day);
    for (int64_t f = blockStart; f < blocks * 8192; f += 97) {
        // Source position 1.5 f (exact integer or half): integer positions play the sample itself.
        const int64_t twice = 3 * f; // 2 x position
        if (twice % 2 != 0) continue;
        const int64_t pos = twice / 2;
        const int64_t loopLength = 47001 - 1000;
        const int64_t wrapped = pos < 47001 ? pos : 1000 + (pos - 47001) % loopLength;
        REQUIRE(block[size_t(f - blockStart)] == ramp[size_t(wrapped)]);
    }
    REQUIRE(engine->renderedFrames() == blocks * 8192);
}

TEST_CASE("Rendering threads run with flush-to-zero and denormals-are-zero", "[stress]") {
#ifdef __SSE__
    struct ProbeNode : Node {
        unsigned mxcsr = 0;
        Result<void> prepare(const NodePrepare&) override { return {}; }
        ProcessStatus process(const ProcessContext& context) noexcept override {
            mxcsr = _mm_getcsr();
            for (int c = 0; c < context.channels; ++c)
                for (int i = 0; i < context.frames; ++i) context.outputs[c][i] *= 1e-30f; // would be subnormal
            return ProcessStatus::Continue;
        }
        void reset() noexcept override {}
        const char* typeName() const noexcept override { return "probe"; }
    };
    auto engine = engineOrFail({.sampleRate = 48000, .blockFrames = 64, .outputChannels = 1});
    auto probe = std::make_shared<ProbeNode>();
    REQUIRE(engine->setInserts(engine->masterBus(), {probe}).ok());
    const std::string dir = makeTempDir("ftz");
    writeWav(dir + "/one.wav", std::vector<float>(512, 1e-9f), 1, 48000);
    engine->play(*engine->loadSound(dir + "/one.wav"));
    std::vector<float> out(512);
    {
        ScopedAudioThread audio; // what every driver does on its rendering thread
        engine->render(out.data(), 512);
    }
    REQUIRE((probe->mxcsr & 0x8040u) == 0x8040u); // FTZ (bit 15) and DAZ (bit 6)
    for (float x : out) REQUIRE(x == 0.0f);        // 1e-9 * 1e-30 flushed to zero, not subnormal
#endif
}
