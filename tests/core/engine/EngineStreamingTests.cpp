#include "EngineTestUtil.h"

#include <cstring>

using namespace segue;
using namespace segue::test;

TEST_CASE("A streamed sound renders exactly like the same sound in memory", "[engine][stream]") {
    const auto samples = rampSignal(200000, 2);
    for (auto loop : {LoopMode::Once, LoopMode::Loop}) {
        auto render = [&](StreamMode mode) {
            auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 256, .outputChannels = 2,
                                      .streamRingFrames = 8192, .renderMode = RenderMode::Offline});
            const SoundHandle sound = loadSamples(*engine, samples, 2, 44100, mode);
            REQUIRE(engine->soundInfo(sound)->streamed == (mode == StreamMode::Stream));
            const VoiceHandle v = engine->play(sound, {.gainDb = -3.0, .pitchSemitones = 1.5, .loop = loop,
                                                      .loopStartFrame = 1000, .loopEndFrame = 150001,
                                                      .offsetFrames = 321, .startFrame = 77});
            engine->setVoicePitch(v, -2.0, 100000, 30000);
            auto out = renderFrames(*engine, 400000);
            REQUIRE(engine->stats().streamStarvedFrames == 0);
            return out;
        };
        const auto memory = render(StreamMode::Memory);
        const auto streamed = render(StreamMode::Stream);
        REQUIRE(std::memcmp(memory.data(), streamed.data(), memory.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("A starved real-time stream plays silence, keeps its position and is counted", "[engine][stream]") {
    auto engine = makeEngine({.sampleRate = 48000, .blockFrames = 512, .outputChannels = 1,
                              .streamRingFrames = 4096, .renderMode = RenderMode::RealTime});
    const auto samples = rampSignal(480000);
    const SoundHandle sound = loadSamples(*engine, samples, 1, 48000, StreamMode::Stream);
    engine->play(sound, {.startFrame = 0});
    // Render far faster than the loader can be scheduled, without waiting for it.
    std::vector<float> out(48000 * 4);
    for (size_t done = 0; done < out.size(); done += 512) engine->render(out.data() + done, 512);
    engine->update();
    const EngineStats stats = engine->stats();
    INFO("starved frames " << stats.streamStarvedFrames);
    // Whatever was heard is the right frame of the sound: the position advanced through the starvation.
    int64_t heard = 0;
    for (size_t i = 0; i < out.size(); ++i) {
        if (out[i] == 0.0f) continue;
        REQUIRE(out[i] == samples[i]);
        ++heard;
    }
    REQUIRE(heard + stats.streamStarvedFrames >= int64_t(out.size()) - 512);
}

TEST_CASE("Sound files are hostile input: clean errors, nothing half-loaded", "[engine][stream]") {
    auto engine = makeEngine({});
    const std::string dir = makeTempDir("bad-sounds");
    auto missing = engine->loadSound(dir + "/missing.wav");
    REQUIRE(missing.error().code == ErrorCode::FileNotFound);
    REQUIRE(missing.error().message.find("missing.wav") != std::string::npos);
    writeBytes(dir + "/noise.wav", std::string(4096, '\x5a'));
    auto noise = engine->loadSound(dir + "/noise.wav");
    REQUIRE(noise.error().code == ErrorCode::UnsupportedFormat);
    writeWav(dir + "/six.wav", std::vector<float>(600, 0.1f), 3, 48000);
    REQUIRE(engine->loadSound(dir + "/six.wav").error().code == ErrorCode::LimitExceeded);
    // The engine still works.
    const SoundHandle ok = loadSamples(*engine, std::vector<float>(100, 0.5f), 1, 48000);
    REQUIRE(engine->play(ok).valid());
}
