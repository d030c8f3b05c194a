#pragma once
// The score parser's reading of script actions, for the event-script reader (EventScript.cpp).
//
// Threads: [control]. Throws scene::SceneFailure (caught by the caller).
#include "segue/core/scene/SceneJson.h"
#include "segue/music/Score.h"

#include <string>
#include <vector>

namespace segue::music {

// The actions of `events` (a JSON array at `pointer`), names checked against `score`, at `sampleRate`.
std::vector<ScriptAction> parseScriptActions(const scene::SceneContext& context, const scene::Json& events,
                                             const std::string& pointer, const Score& score, int sampleRate);

} // namespace segue::music
