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

// The "snapshots" section (docs/parameters.md#snapshots), parsed before "parameters" (whose targets may
// name snapshots). The buses must be in desc already. SceneSnapshots.cpp.
void parseSnapshots(const SceneContext& context, const Json& list, SceneDesc& desc,
                    const SceneRegistry& registry);

// The bus that `view`'s required "bus" key names: one of desc.buses or "master" (with a suggestion).
const SceneBus& targetBus(const SceneContext& context, const ObjectView& view, const SceneDesc& desc);
// The send of `bus` that `view`'s "send" key names (by its target bus).
const SceneSend& targetSend(const SceneContext& context, const ObjectView& view, const SceneBus& bus);
// The insert parameter that `view`'s "insert" (index) and "param" (name) keys name on `bus`; sets
// `insertIndex` and `param`.
NodeParameterRef targetInsertParameter(const SceneContext& context, const ObjectView& view,
                                       const SceneBus& bus, const SceneRegistry& registry, int& insertIndex,
                                       std::string& param);

// Parameter `name` of `insert` (built-in or a module's type); errors name `pointer` and the names there are.
NodeParameterRef resolveInsertParameter(const SceneContext& context, const SceneInsert& insert,
                                        const std::string& name, const std::string& pointer,
                                        const SceneRegistry& registry);

} // namespace segue::scene
