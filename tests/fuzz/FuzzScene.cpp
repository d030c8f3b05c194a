// Fuzz target: the scene parser. Any bytes must give a SceneDesc or an Error, never a crash, hang or
// sanitizer report.
#include "segue/core/Scene.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    auto scene = segue::parseScene(text, "/fuzz/scene.json");
    if (!scene) {
        // Messages always name the file.
        if (scene.error().message.find("/fuzz/scene.json") == std::string::npos) __builtin_trap();
    }
    return 0;
}
