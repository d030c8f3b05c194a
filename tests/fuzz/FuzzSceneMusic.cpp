// Fuzz target: the "music" section of a scene on its own. Each input replaces the section of the bundled
// interactive score (content/score.json: its sounds and buses are what the section names) and goes through
// parseScore. Any bytes give a Score or an Error naming the scene file; a Score runs in a MusicEngine over
// made-up sounds (2 s each, no audio) for 8 s of music with a state change, intensity ramps and stingers
// and gives events in frame order.
#include "segue/core/Scene.h"
#include "segue/music/MusicEngine.h"
#include "segue/music/MusicScene.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

namespace {

const segue::SceneDesc& baseScene() {
    static const segue::SceneDesc scene = [] {
        segue::music::registerSceneExtensions();
        auto parsed = segue::loadSceneFile(SEGUE_SOURCE_DIR "/content/score.json");
        if (!parsed) std::abort();
        parsed->path = "/fuzz/music.json";
        return std::move(*parsed);
    }();
    return scene;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    segue::SceneDesc scene = baseScene();
    scene.sections["music"] = std::string(reinterpret_cast<const char*>(data), size);
    auto score = segue::music::parseScore(scene);
    if (!score) {
        if (score.error().message.find("/fuzz/music.json") == std::string::npos) {
            std::fprintf(stderr, "message without the file: %s\n", score.error().message.c_str());
            __builtin_trap();
        }
        return 0;
    }
    const int rate = score->sampleRate;
    std::map<std::string, segue::music::MusicSound> sounds;
    uint32_t handle = 1;
    for (const auto& s : scene.sounds)
        sounds[s.id] = segue::music::MusicSound{segue::SoundHandle{handle++}, rate, int64_t(rate) * 2};
    std::map<std::string, segue::BusHandle> buses{{"master", segue::BusHandle{1}}};
    uint32_t bus = 2;
    for (const auto& b : scene.buses)
        buses[b.id] = segue::BusHandle{bus++};
    segue::music::RecordingMusicOutput output(false);
    auto shared = std::make_shared<const segue::music::Score>(std::move(*score));
    auto engine = segue::music::MusicEngine::create(
        shared, segue::music::MusicEngineConfig{.sampleRate = rate, .seed = 1}, sounds, buses, output);
    if (!engine) {
        if (engine.error().message.empty()) __builtin_trap(); // a refusal says why
        return 0;
    }
    segue::music::MusicEngine& music = **engine;
    int64_t last = 0;
    for (int second = 1; second <= 8; ++second) {
        if (second == 2 && !shared->categories.empty())
            music.setCategory(shared->categories.back().first, -1);
        if (second == 3) music.setIntensity(1.0, rate, -1);
        if (second == 4 && !shared->stingers.empty()) music.triggerStinger(shared->stingers.front().id, -1);
        music.advance(int64_t(rate) * second);
        for (const auto& e : music.takeEvents()) {
            const bool scheduled = e.type == segue::music::MusicEventType::TransitionScheduled ||
                                   e.type == segue::music::MusicEventType::StingerScheduled;
            if (scheduled) { // said when decided, for the frame it will happen at
                if (e.frame < e.requestFrame) __builtin_trap();
                continue;
            }
            if (e.frame < last) {
                std::fprintf(stderr, "event %d at frame %lld after frame %lld\n", int(e.type),
                             (long long)e.frame, (long long)last);
                __builtin_trap();
            }
            last = e.frame;
        }
    }
    return 0;
}
