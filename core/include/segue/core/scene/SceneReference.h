#pragma once
// The one style of the errors about names in scene files, written by every part of the format (the core's
// sounds, buses and inserts, the music section, the banks, plug-in ids, event scripts):
//
//   <file>: <pointer>: expected <what>, found string "<name>" (did you mean '<closest>'?)
//   <file>: <pointer>: expected a unique <what>, found string "<name>" again (first at <pointer>)
//
// The name is shown like every other value (as describeJson does: a JSON string, escaped; never shortened),
// the suggestion only when a candidate is within edit distance 2. `<what>` may list the candidates
// ("a cue id (one of a, b)").
//
// Threads: [any] (functions of their arguments); failures are thrown as SceneFailure, as by SceneContext.
#include "segue/core/scene/SceneJson.h"

#include <string>
#include <vector>

namespace segue::scene {

// `string "<name>"`, and ` (did you mean '<closest>'?)` when one of `candidates` is close.
std::string foundName(const std::string& name, const std::vector<std::string>& candidates = {});

// "<pointer>: expected <what>, found string "<name>" (did you mean ...)".
[[noreturn]] void failUnknownName(const SceneContext& context, const std::string& pointer,
                                  const std::string& what, const std::string& name,
                                  const std::vector<std::string>& candidates);

// "<pointer>: expected a unique <what>, found string "<name>" again" (+ " (first at <firstAt>)").
[[noreturn]] void failDuplicateName(const SceneContext& context, const std::string& pointer,
                                    const std::string& what, const std::string& name,
                                    const std::string& firstAt = "");

} // namespace segue::scene
