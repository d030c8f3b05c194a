#pragma once
// The targets of game parameters beyond buses and inserts (docs/parameters.md): the properties of the
// voices of a sound (`{"sound": "engine", "property": "pitch_semitones", ...}`, parameters with
// "scope": "voice") and the targets modules register (`{"music": "intensity", ...}`,
// `{"bank": "coins", "property": "pitch_range_semitones", ...}`). [control]; failures are thrown as
// SceneFailure (SceneJson.h).
#include "segue/core/Scene.h"
#include "segue/core/scene/SceneJson.h"

#include <string>

namespace segue::scene {

// Reads `value` into `target` when it is a voice target or a module's target; false (nothing read) when it
// is a bus or insert target. A parameter of scope Voice accepts voice targets only, a global one no voice
// target.
bool parseVoiceOrModuleTarget(const SceneContext& context, const Json& value, const std::string& pointer,
                              const SceneDesc& desc, const SceneRegistry& registry, ParameterScope scope,
                              SceneParameterTarget& target);

// The property a target drives when it can have one driver only ("car/mute", "car/0/cutoff_hz",
// "bank/coins/rate_limit_max"); "" for targets whose drivers add up (bus and voice gains, pitch, pan).
std::string singleDriverKey(const SceneParameterTarget& target);

// Runs the module checks (SceneRegistry::registerParameterTarget) of every module target of `desc`.
Result<void> checkModuleTargets(const SceneDesc& desc, const SceneRegistry& registry);

} // namespace segue::scene
