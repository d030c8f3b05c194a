#pragma once
// The music module's part of scene files: the "music" section (docs/music.md) and event scripts.
//
//   registerSceneExtensions(registry)  registers the "music" section in a SceneRegistry the caller owns:
//                              parseScene checks it (parseScore; a bad score refuses the scene), and
//                              the extension it creates parses the section, builds a MusicEngine over
//                              the scene's Engine and drives it before each block.
//   registerSceneExtensions()  the same into SceneRegistry::global(), once (the convenience the CLI and
//                              the tests call: module code in a static library is only linked when
//                              referenced).
//   parseScore                 the section into a Score, all or nothing; messages read
//                              "<scene file>: /music/cues/3/tempo_bpm: expected ..., found ...".
//   parseEventScript           a JSON timeline of game actions ({"segue_music_script": 1, "events": [...]}).
//   attachEventScript          replaces the script of the music extension of an applied scene
//                              (`segue render SCENE --events SCRIPT`).
//
// Threads: [control].

#include "segue/core/Scene.h"
#include "segue/music/MusicEngine.h"
#include "segue/music/Score.h"

#include <memory>
#include <string>

namespace segue::music {

constexpr int kMusicScriptVersion = 1;

void registerSceneExtensions(SceneRegistry& registry);
void registerSceneExtensions();

Result<Score> parseScore(const SceneDesc& scene);
// `text` from the file `path` (named in messages), converted at `sampleRate`; names checked against `score`.
Result<std::vector<ScriptAction>> parseEventScript(const std::string& text, const std::string& path,
                                                   const Score& score, int sampleRate,
                                                   double* durationSeconds = nullptr);
Result<std::vector<ScriptAction>> loadEventScript(const std::string& path, const Score& score, int sampleRate,
                                                  double* durationSeconds = nullptr);

// The music extension of a running scene (null when the scene has none).
MusicEngine* findMusicEngine(const SceneInstance& instance);
Result<void> attachEventScript(const SceneInstance& instance, const std::string& scriptPath);

} // namespace segue::music
