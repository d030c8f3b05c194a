#pragma once
// Helpers for engine tests: build an engine, load a synthetic sound, render N frames.

#include "TestSupport.h"

#include "segue/core/Engine.h"

#include <catch2/catch.hpp>

#include <memory>
#include <string>
#include <vector>

namespace segue::test {

inline std::unique_ptr<Engine> makeEngine(EngineConfig config = {}) {
    auto engine = Engine::create(config);
    REQUIRE(engine.ok());
    return std::move(*engine);
}

// Writes `samples` to a float WAV in a temp folder and loads it.
inline SoundHandle loadSamples(Engine& engine, const std::vector<float>& samples, int channels, int sampleRate,
                               StreamMode mode = StreamMode::Memory) {
    const std::string dir = makeTempDir("engine-sound");
    const std::string path = dir + "/sound.wav";
    writeWav(path, samples, channels, sampleRate);
    auto sound = engine.loadSound(path, LoadOptions{.stream = mode});
    REQUIRE(sound.ok());
    return *sound;
}

// Renders `frames` in calls of `block` frames; returns interleaved output.
inline std::vector<float> renderFrames(Engine& engine, int64_t frames, int block = 0) {
    const int channels = engine.config().outputChannels;
    if (block <= 0) block = engine.config().blockFrames;
    std::vector<float> out(size_t(frames) * size_t(channels));
    for (int64_t done = 0; done < frames;) {
        const int n = int(std::min<int64_t>(block, frames - done));
        engine.waitForStreams(n);
        engine.render(out.data() + size_t(done) * size_t(channels), n);
        engine.update();
        done += n;
    }
    return out;
}

// A deterministic ramp-ish test signal with no repeated values (so off-by-one frames show).
inline std::vector<float> rampSignal(int64_t frames, int channels = 1) {
    std::vector<float> out(size_t(frames) * size_t(channels));
    for (int64_t i = 0; i < frames; ++i)
        for (int c = 0; c < channels; ++c)
            out[size_t(i) * size_t(channels) + size_t(c)] = float((i % 1000) + 1) / 2000.0f * (c ? -1.0f : 1.0f);
    return out;
}

} // namespace segue::test
