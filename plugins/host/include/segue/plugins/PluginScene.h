#pragma once
// Scene files with plug-ins: registers the "plugin" insert type with the scene parser
// (segue/core/Scene.h), so a scene insert such as
//   {"type": "plugin", "id": "org.segue.synth", "params": {"cutoff_hz": 1200, "waveform": "saw"},
//    "state": "<base64>", "cc_map": {"74": "cutoff_hz"}, "tempo_bpm": 120}
// creates a PluginNode, and `set param` events name the plug-in's parameters. docs/scene-format.md
// documents the keys.
//
// Threads: [control]. Call registerSceneTypes() before parsing scenes (the CLI does it at start-up).

#include <string>

namespace segue {
class SceneRegistry; // segue/core/Scene.h
} // namespace segue

namespace segue::plugins {

// [control] Idempotent.
void registerSceneTypes(SceneRegistry& registry); // into a registry the caller owns
void registerSceneTypes();                        // into SceneRegistry::global(), once

// [any] RFC 4648 base64 (with padding), for the "state" key.
std::string encodeBase64(const std::string& bytes);
// [any] false on a character outside the alphabet or a bad length.
bool decodeBase64(const std::string& text, std::string& bytes);

} // namespace segue::plugins
