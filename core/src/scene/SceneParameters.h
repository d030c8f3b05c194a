#pragma once
// The "parameters" section of a scene (docs/parameters.md) and the resolution of an insert's parameter by
// name, shared with `set param` events. [control]; failures are thrown as SceneFailure (SceneJson.h).
#include "segue/core/Scene.h"
#include "segue/core/scene/SceneJson.h"

#include <string>

namespace segue::scene {

// Parses `list` into desc.parameters. The buses (and their inserts) must be in desc already.
void parseParameters(const SceneContext& context, const Json& list, SceneDesc& desc,
                     const SceneRegistry& registry);

// Parameter `name` of `insert` (built-in or a module's type); errors name `pointer` and the names there are.
NodeParameterRef resolveInsertParameter(const SceneContext& context, const SceneInsert& insert,
                                        const std::string& name, const std::string& pointer,
                                        const SceneRegistry& registry);

} // namespace segue::scene
