#pragma once
// Helpers for the music tests: a scene text with a "music" section parsed into a Score, and a
// MusicEngine over a RecordingMusicOutput with made-up sounds (no audio needed).
#include "segue/core/Scene.h"
#include "segue/music/MusicEngine.h"
#include "segue/music/MusicScene.h"

#include <catch2/catch.hpp>

#include <map>
#include <memory>
#include <string>

namespace segue::music::test {

// `sounds` and `music` are JSON fragments: the sounds array's elements and the music object.
inline std::shared_ptr<const Score> scoreFrom(const std::string& sounds, const std::string& music, int rate,
                                              const std::string& path = "/tmp/music-test.json") {
    registerSceneExtensions();
    const std::string text = "{\"segue_scene\": 1, \"sample_rate\": " + std::to_string(rate) + ", \"sounds\": [" + sounds +
                             "], \"music\": " + music + "}";
    auto scene = parseScene(text, path);
    if (!scene) FAIL(scene.error().describe());
    auto score = parseScore(*scene);
    if (!score) FAIL(score.error().describe());
    return std::make_shared<const Score>(std::move(*score));
}

struct SimulatedMusic {
    RecordingMusicOutput output;
    std::unique_ptr<MusicEngine> engine;
};

// Every sound is `frames` long at `soundRate` (default: the engine's rate); handles are 1, 2, ... in id order.
inline std::unique_ptr<SimulatedMusic> simulate(std::shared_ptr<const Score> score, const std::vector<std::string>& soundIds,
                                                int64_t frames, uint64_t seed = 1, bool beatEvents = true, bool keep = true) {
    auto sim = std::make_unique<SimulatedMusic>();
    sim->output = RecordingMusicOutput(keep);
    std::map<std::string, MusicSound> sounds;
    uint32_t id = 1;
    for (const auto& s : soundIds) sounds[s] = MusicSound{SoundHandle{id++}, score->sampleRate, frames};
    auto engine = MusicEngine::create(score,
                                      MusicEngineConfig{.sampleRate = score->sampleRate, .seed = seed, .beatEvents = beatEvents},
                                      sounds, {{"master", BusHandle{1}}}, sim->output);
    if (!engine) FAIL(engine.error().describe());
    sim->engine = std::move(*engine);
    return sim;
}

} // namespace segue::music::test
