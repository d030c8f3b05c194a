#include "EngineTestUtil.h"

#include <cmath>
#include <cstring>
#include <limits>

using namespace segue;
using namespace segue::test;

TEST_CASE("An inaudible voice plays virtually and resumes on the right frame", "[engine][virtual]") {
    const auto samples = rampSignal(48000);
    auto render = [&](double thresholdDb) {
        auto engine = makeEngine({.sampleRate = 48000,
                                  .blockFrames = 100,
                                  .outputChannels = 1,
                                  .virtualThresholdDb = thresholdDb});
        const SoundHandle sound = loadSamples(*engine, samples, 1, 48000);
        auto quiet = engine->createBus({.name = "quiet"});
        REQUIRE(quiet.ok());
        engine->play(sound, {.bus = *quiet, .pitchSemitones = 0.5, .loop = LoopMode::Loop, .startFrame = 0});
        engine->setBusGain(*quiet, -120.0, 1000, 0); // inaudible from frame 1000
        engine->setBusGain(*quiet, 0.0, 20000, 0);   // audible again at 20000
        auto out = renderFrames(*engine, 30000);
        return std::make_pair(out, engine->stats());
    };
    const auto [virtualOut, virtualStats] = render(-80.0);
    const auto [realOut, realStats] = render(-INFINITY);
    REQUIRE(virtualStats.virtualVoiceFrames > 15000);
    REQUIRE(realStats.virtualVoiceFrames == 0);
    // Before and after the quiet stretch the outputs are identical: the virtual voice kept its time.
    // (Frames 1000..20000 differ only by the -120 dB voice, which the virtual render leaves out; the
    // voice is mixed again from frame 20000, where the gain rises.)
    for (int64_t i = 0; i < 1000; ++i)
        REQUIRE(virtualOut[size_t(i)] == realOut[size_t(i)]);
    for (int64_t i = 1000; i < 20000; ++i)
        REQUIRE(std::fabs(virtualOut[size_t(i)] - realOut[size_t(i)]) <= 1e-6f);
    for (int64_t i = 20000; i < 30000; ++i)
        REQUIRE(virtualOut[size_t(i)] == realOut[size_t(i)]);
}

TEST_CASE("The real-voice budget mixes the loudest and virtualises the rest", "[engine][virtual]") {
    auto engine = makeEngine({.sampleRate = 48000,
                              .blockFrames = 256,
                              .outputChannels = 1,
                              .voiceCapacity = 64,
                              .realVoiceBudget = 4});
    const std::vector<float> ones(48000, 1.0f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    for (int i = 0; i < 10; ++i)
        engine->play(sound, {.gainDb = -40.0 + 2.0 * i, .loop = LoopMode::Loop, .startFrame = 0});
    const auto out = renderFrames(*engine, 4096);
    REQUIRE(engine->stats().virtualVoices == 6);
    // The four loudest (-22, -24, -26, -28 dB) are mixed once the others have faded out.
    double expected = 0.0;
    for (int i = 6; i < 10; ++i)
        expected += std::pow(10.0, (-40.0 + 2.0 * i) / 20.0);
    REQUIRE(out[4000] == Approx(expected).epsilon(1e-5));
    double largestStep = 0.0;
    for (size_t i = 1; i < out.size(); ++i)
        largestStep = std::max(largestStep, double(std::fabs(out[i] - out[i - 1])));
    REQUIRE(largestStep < 0.01); // the budget fades voices out over 64 frames: no click
}

TEST_CASE("Virtual modes: stop and restart", "[engine][virtual]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 64, .outputChannels = 1});
    const auto samples = rampSignal(48000);
    const SoundHandle sound = loadSamples(*engine, samples, 1, 48000);
    auto bus = engine->createBus({.name = "b"});
    const VoiceHandle stopper = engine->play(sound, {.bus = *bus, .whenVirtual = VirtualMode::Stop});
    engine->play(sound, {.bus = *bus, .offsetFrames = 100, .whenVirtual = VirtualMode::Restart});
    engine->setBusMute(*bus, true, 1000);
    engine->setBusMute(*bus, false, 9000);
    const auto out = renderFrames(*engine, 12000);
    bool stopped = false;
    for (const EngineEvent& e : engine->takeEvents())
        if (e.type == EngineEventType::VoiceEnded && e.voice == stopper) stopped = true;
    REQUIRE(stopped);
    // The restarting voice starts over from its offset on the unmute's frame (the 5 ms unmute ramp is its
    // fade); the stopped voice does not come back.
    REQUIRE(out[9000 + 500] == samples[100 + 500]);
    REQUIRE(out[9000 + 2000] == samples[100 + 2000]);
}

TEST_CASE("Virtual voices keep the render block-size independent", "[engine][virtual]") {
    auto render = [](int block) {
        auto engine = makeEngine({.sampleRate = 48000,
                                  .blockFrames = block,
                                  .outputChannels = 2,
                                  .voiceCapacity = 32,
                                  .realVoiceBudget = 3});
        const SoundHandle sound = loadSamples(*engine, sine(300.0, 44100, 20000, 1, 0.3), 1, 44100);
        for (int i = 0; i < 12; ++i)
            engine->play(sound, {.gainDb = -double(i * 7 % 30),
                                 .pitchSemitones = i * 0.25,
                                 .loop = LoopMode::Loop,
                                 .startFrame = i * 733,
                                 .priority = i % 3});
        engine->setBusGain(engine->masterBus(), -90.0, 20011, 2000);
        engine->setBusGain(engine->masterBus(), 0.0, 30011, 100);
        return renderFrames(*engine, 40000);
    };
    const auto reference = render(512);
    for (int block : {1, 77, 4096}) {
        const auto out = render(block);
        REQUIRE(std::memcmp(out.data(), reference.data(), out.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("A virtual voice with fades and ramps of INT64_MAX frames freezes without overflow",
          "[engine][virtual]") {
    // Found by the capi fuzz target under UBSan: freezing a voice computed frame + INT64_MAX (its
    // deadline), a signed overflow. The sanitize preset runs this test with -fno-sanitize-recover.
    auto engine = makeEngine(
        {.sampleRate = 48000, .blockFrames = 256, .outputChannels = 1, .virtualThresholdDb = -80.0});
    const std::vector<float> ones(48000, 1.0f);
    const SoundHandle sound = loadSamples(*engine, ones, 1, 48000);
    auto quiet = engine->createBus({.name = "quiet"});
    REQUIRE(quiet.ok());
    REQUIRE(engine->setBusGain(*quiet, -120.0, 0, 0));
    const int64_t kForever = std::numeric_limits<int64_t>::max();
    const VoiceHandle voice = engine->play(
        sound, {.bus = *quiet, .loop = LoopMode::Loop, .startFrame = 0, .fadeIn = {.frames = kForever}});
    auto out = renderFrames(*engine, 4096);
    CHECK(engine->stats().virtualVoices == 1);
    REQUIRE(engine->stop(voice, {.frames = kForever}));
    out = renderFrames(*engine, 4096);
    CHECK(engine->stats().virtualVoices == 1); // still fading out, for ever, virtually
    for (float x : out)
        REQUIRE(std::isfinite(x));
}
