#pragma once
// Shared by `segue render` and `segue play`: load a scene file, build an engine for it and apply it.

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"

#include <memory>
#include <string>

namespace segue::cli {

struct SceneOverrides {
    int sampleRate = 0; // 0: the scene's
    int blockFrames = 512;
    std::string interpolation; // empty: the scene's
    RenderMode mode = RenderMode::Offline;
    bool noStreaming = false; // decode every sound into memory, even those the scene streams
    std::string eventsPath;   // a music event script (--events) replacing the scene's own; empty: none
    std::string command;      // "render", "play": the prefix of error messages ("segue render: ...")
};

struct LoadedScene {
    SceneDesc desc;
    std::unique_ptr<Engine> engine;
    SceneInstance instance;
    std::unique_ptr<SceneTimeline> timeline;
};

// [control] Prints the error (naming the file and place) to stderr and returns nullptr on failure (a
// runtime error, exit status 3: the commands check their options, --interpolation included, before).
std::unique_ptr<LoadedScene> loadScene(const std::string& path, const SceneOverrides& overrides);

} // namespace segue::cli
