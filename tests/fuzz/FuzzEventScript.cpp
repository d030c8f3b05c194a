// Fuzz target: music event scripts ({"segue_music_script": 1, "events": [...]}) against the bundled
// interactive score. Any bytes give actions or an Error naming the script; actions carry frames >= 0.
#include "segue/music/MusicScene.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

const segue::music::Score& score() {
    static const segue::music::Score s = [] {
        segue::music::registerSceneExtensions();
        auto scene = segue::loadSceneFile(SEGUE_SOURCE_DIR "/content/score.json");
        if (!scene) std::abort();
        auto parsed = segue::music::parseScore(*scene);
        if (!parsed) std::abort();
        return std::move(*parsed);
    }();
    return s;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    double duration = 0.0;
    auto actions = segue::music::parseEventScript(text, "/fuzz/script.json", score(), 48000, &duration);
    if (!actions) {
        if (actions.error().message.find("/fuzz/script.json") == std::string::npos) __builtin_trap();
    } else if (!(duration >= 0.0)) {
        __builtin_trap();
    }
    return 0;
}
