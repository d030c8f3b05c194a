#pragma once
// The one way the commands load a scene (render, play, music report, music bank-report, bench music,
// bench banks): readScene registers every module's part of the format and reads the file, all sections
// checked; loadScene then builds an engine for it and applies it.

#include "segue/core/Engine.h"
#include "segue/core/Scene.h"

#include <memory>
#include <optional>
#include <string>

namespace segue::cli {

// [control] The music and banks sections and plug-in inserts, in SceneRegistry::global(), once.
void registerSceneModules();

// [control] registerSceneModules(), then loadSceneFile: a scene with a mistake anywhere, a module's
// section included, is refused whichever command reads it, with one message. `command` prefixes the
// message ("segue music report: ..."); prints it to stderr and returns nullopt on failure (a runtime
// error, exit status 3; the benchmarks exit 2).
std::optional<SceneDesc> readScene(const std::string& path, const std::string& command,
                                   int sampleRateOverride = 0);

struct SceneOverrides {
    int sampleRate = 0; // 0: the scene's
    int blockFrames = 512;
    std::string interpolation; // empty: the scene's
    RenderMode mode = RenderMode::Offline;
    bool noStreaming = false; // decode every sound into memory, even those the scene streams
    std::string eventsPath;   // a music event script (--events) replacing the scene's own; empty: none
    // An output layout replacing the scene's (--layout): a spatial::Layout name or "binaural" (stereo
    // rendered binaurally with the scene's "hrtf"); empty: the scene's. The caller checked the word.
    std::string layout;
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
