#pragma once
// The "ducking" section of a scene and the "sidechain" key of inserts (docs/parameters.md#ducking-and-
// sidechain): both are order edges of the render plan (a source bus before the bus it ducks or whose
// insert reads it). [control]; failures are thrown as SceneFailure (SceneJson.h).
#include "segue/core/Scene.h"
#include "segue/core/scene/SceneJson.h"

namespace segue::scene {

// Parses `list` (null: the scene has no "ducking") into desc.ducking, then checks every order edge, the
// inserts' sidechains first (bus by bus), then the rules: each bus exists, none is its own source, and
// none closes a cycle with the routing and the edges before it. desc.buses must be complete.
void parseDucking(const SceneContext& context, const Json* list, SceneDesc& desc, int sampleRate);

} // namespace segue::scene
