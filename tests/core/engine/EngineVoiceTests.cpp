#include "EngineTestUtil.h"

#include <cmath>

using namespace segue;
using namespace segue::test;

TEST_CASE("A voice at ratio 1 passes samples through bit-exact and starts at its exact frame", "[engine]") {
    for (auto tier : {InterpolationTier::Linear, InterpolationTier::Cubic, InterpolationTier::Sinc}) {
        auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 64, .outputChannels = 1});
        const auto samples = rampSignal(3000);
        const SoundHandle sound = loadSamples(*engine, samples, 1, 48000);
        const int64_t start = 1234; // not a block boundary
        REQUIRE(engine->play(sound, {.startFrame = start, .interpolation = tier}).valid());
        const auto out = renderFrames(*engine, 5000);
        for (int64_t i = 0; i < start; ++i)
            REQUIRE(out[size_t(i)] == 0.0f);
        for (int64_t i = 0; i < 3000; ++i)
            REQUIRE(out[size_t(start + i)] == samples[size_t(i)]);
        for (int64_t i = start + 3000; i < 5000; ++i)
            REQUIRE(out[size_t(i)] == 0.0f);
    }
}

TEST_CASE("A voice stops at its exact frame and reports it", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 100, .outputChannels = 1});
    const auto samples = rampSignal(10000);
    const SoundHandle sound = loadSamples(*engine, samples, 1, 48000);
    const VoiceHandle voice = engine->play(sound, {.startFrame = 10});
    engine->stop(voice, {}, 2345);
    const auto out = renderFrames(*engine, 4000);
    REQUIRE(out[2344] == samples[2334]);
    REQUIRE(out[2345] == 0.0f);
    bool sawEnd = false;
    for (const EngineEvent& e : engine->takeEvents())
        if (e.type == EngineEventType::VoiceEnded && e.voice == voice) {
            REQUIRE(e.frame == 2345);
            sawEnd = true;
        }
    REQUIRE(sawEnd);
    REQUIRE(engine->idle());
}

TEST_CASE("Gain in dB and the equal-power pan law", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .outputChannels = 2});
    const std::vector<float> ones(4800, 0.5f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    SECTION("centre: -3.01 dB in each channel") {
        engine->play(sound, {.gainDb = -6.0});
        const auto out = renderFrames(*engine, 1000);
        const double expected = 0.5 * std::pow(10.0, -6.0 / 20.0) * std::cos(M_PI / 4.0);
        REQUIRE(out[200] == Approx(expected).epsilon(1e-6));
        REQUIRE(out[201] == Approx(expected).epsilon(1e-6));
    }
    SECTION("hard left and the power sum at a quarter") {
        engine->play(sound, {.pan = -1.0});
        engine->play(sound, {.pan = 0.5});
        const auto out = renderFrames(*engine, 1000);
        const double theta = (0.5 + 1.0) * M_PI / 4.0;
        REQUIRE(out[400] == Approx(0.5 + 0.5 * std::cos(theta)).epsilon(1e-6));
        REQUIRE(out[401] == Approx(0.5 * std::sin(theta)).epsilon(1e-6));
    }
}

TEST_CASE("Loop points repeat the loop seamlessly", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 37, .outputChannels = 1});
    const auto samples = rampSignal(2000);
    const SoundHandle sound = loadSamples(*engine, samples, 1, 48000);
    engine->play(sound, {.loop = LoopMode::Loop, .loopStartFrame = 500, .loopEndFrame = 800});
    const auto out = renderFrames(*engine, 5000);
    for (int64_t i = 0; i < 800; ++i)
        REQUIRE(out[size_t(i)] == samples[size_t(i)]);
    for (int64_t i = 800; i < 5000; ++i)
        REQUIRE(out[size_t(i)] == samples[size_t(500 + (i - 800) % 300)]);
}

TEST_CASE("Fades follow their curves to the frame", "[engine]") {
    const std::vector<float> ones(48000, 1.0f);
    for (auto curve : {FadeCurve::Linear, FadeCurve::EqualPower, FadeCurve::SCurve, FadeCurve::Exponential}) {
        auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 128, .outputChannels = 1});
        const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
        const VoiceHandle voice = engine->play(sound, {.startFrame = 0, .fadeIn = {1000, curve}});
        engine->stop(voice, {2000, curve}, 10000);
        const auto out = renderFrames(*engine, 13000);
        for (int64_t k : {0, 250, 500, 999})
            REQUIRE(out[size_t(k)] == Approx(fadeGain(curve, double(k) / 1000.0)).margin(1e-6));
        REQUIRE(out[1000] == 1.0f);
        REQUIRE(out[9999] == 1.0f);
        for (int64_t k : {0, 500, 1000, 1999})
            REQUIRE(out[size_t(10000 + k)] ==
                    Approx(fadeGain(curve, 1.0 - double(k + 1) / 2000.0)).margin(1e-6));
        REQUIRE(out[12000] == 0.0f);
    }
    // Equal power: a fade-out and the mirrored fade-in sum to constant power.
    for (double x : {0.1, 0.3, 0.5, 0.9})
        REQUIRE(std::pow(fadeGain(FadeCurve::EqualPower, x), 2) +
                    std::pow(fadeGain(FadeCurve::EqualPower, 1 - x), 2) ==
                Approx(1.0).epsilon(1e-12));
    REQUIRE(20 * std::log10(fadeGain(FadeCurve::Exponential, 0.5)) == Approx(-40.0).epsilon(1e-9));
}

TEST_CASE("Pitch in semitones plays at the exact rate", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 512, .outputChannels = 1});
    const auto samples = rampSignal(48000);
    const SoundHandle sound = loadSamples(*engine, samples, 1, 48000);
    engine->play(sound, {.pitchSemitones = 12.0, .interpolation = InterpolationTier::Linear});
    const auto out = renderFrames(*engine, 30000);
    // An octave up reads every second frame: output frame i is source frame 2i exactly.
    for (int64_t i = 0; i < 20000; i += 7)
        REQUIRE(out[size_t(i)] == samples[size_t(2 * i)]);
    // ...and ends after exactly 24000 frames.
    REQUIRE(out[23999] != 0.0f);
    REQUIRE(out[24000] == 0.0f);
}

TEST_CASE("Voice stealing respects the capacity and fades the stolen voice", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 64,
                              .outputChannels = 1,
                              .voiceCapacity = 4,
                              .stealPolicy = StealPolicy::Oldest,
                              .stealFadeFrames = 96});
    const std::vector<float> ones(48000, 0.25f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    std::vector<VoiceHandle> voices;
    for (int i = 0; i < 6; ++i)
        voices.push_back(engine->play(sound, {.startFrame = 100 * i}));
    const auto out = renderFrames(*engine, 2000);
    const EngineStats stats = engine->stats();
    REQUIRE(stats.voicesStolen == 2);
    REQUIRE(stats.peakVoices == 4);
    // Never more than 4 full voices plus the fading ones; the largest step stays small (no click).
    double largestStep = 0.0;
    for (size_t i = 1; i < out.size(); ++i)
        largestStep = std::max(largestStep, double(std::fabs(out[i] - out[i - 1])));
    REQUIRE(largestStep <= 0.25 + 1e-6);             // a new voice's onset is the largest step
    REQUIRE(out[1000] == Approx(1.0).epsilon(1e-6)); // 4 voices of 0.25
    int stolen = 0;
    for (const EngineEvent& e : engine->takeEvents())
        if (e.type == EngineEventType::VoiceStolen) {
            REQUIRE((e.voice == voices[0] || e.voice == voices[1]));
            ++stolen;
        }
    REQUIRE(stolen == 2);
}

TEST_CASE("Reject policy refuses voices beyond capacity", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 64,
                              .outputChannels = 1,
                              .voiceCapacity = 2,
                              .stealPolicy = StealPolicy::Reject});
    const std::vector<float> ones(4800, 0.25f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    for (int i = 0; i < 5; ++i)
        engine->play(sound);
    renderFrames(*engine, 64);
    REQUIRE(engine->stats().voicesRejected == 3);
    REQUIRE(engine->stats().peakVoices == 2);
}

TEST_CASE("A full command queue defers, then drops and counts, never blocks", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 64,
                              .outputChannels = 1,
                              .voiceCapacity = 8,
                              .commandQueueCapacity = 16,
                              .commandOverflowCapacity = 8});
    const std::vector<float> ones(480, 0.25f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    int accepted = 0;
    for (int i = 0; i < 40; ++i)
        accepted += engine->play(sound, {.startFrame = 1000000}).valid() ? 1 : 0;
    REQUIRE(accepted == 16 + 8);
    REQUIRE(engine->stats().commandsDeferred == 8);
    REQUIRE(engine->stats().commandsDropped == 16);
    REQUIRE(engine->usage().liveVoiceIds == 24); // a dropped play leaves nothing behind
}

TEST_CASE("Stale and unknown handles are harmless", "[engine]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 64, .outputChannels = 1});
    const std::vector<float> ones(64, 0.25f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    const VoiceHandle voice = engine->play(sound);
    renderFrames(*engine, 256); // the voice has ended
    engine->stop(voice);
    engine->setVoiceGain(voice, -6.0);
    engine->stop(VoiceHandle{987654});
    REQUIRE_FALSE(engine->play(SoundHandle{4242}).valid());
    const auto out = renderFrames(*engine, 256);
    for (float x : out)
        REQUIRE(x == 0.0f);
}

TEST_CASE("Engine configuration is checked", "[engine]") {
    REQUIRE(Engine::create({.sampleRate = 4000}).error().code == ErrorCode::InvalidArgument);
    REQUIRE(Engine::create({.sampleRate = 200000}).error().code == ErrorCode::InvalidArgument);
    REQUIRE(Engine::create({.blockFrames = 0}).error().code == ErrorCode::InvalidArgument);
    REQUIRE(Engine::create({.blockFrames = 8193}).error().code == ErrorCode::InvalidArgument);
    REQUIRE(Engine::create({.outputChannels = 3}).error().message.find("outputChannels") !=
            std::string::npos);
    for (int block : {1, 7, 479, 8192})
        REQUIRE(Engine::create({.sampleRate = 8000, .blockFrames = block}).ok());
    REQUIRE(Engine::create({.sampleRate = 192000}).ok());
}
