#pragma once
// The 3D parts of a scene file (docs/spatial.md#scene-files): the "listeners" and "attenuations"
// sections, a play event's "spatial" object, and the "move", "listener" and "occlude" events.
// [control]; failures are thrown as SceneFailure (SceneJson.h).
#include "segue/core/Scene.h"
#include "segue/core/scene/SceneJson.h"

#include <string>
#include <vector>

namespace segue::scene {

// The top-level sections, parsed before the events.
void parseListeners(const SceneContext& context, const Json& list, SceneDesc& desc);
void parseAttenuations(const SceneContext& context, const Json& list, SceneDesc& desc);

// A play event's "spatial" value at `pointer`: a preset named by "attenuation" (or the defaults), then
// the keys written here on top of it.
Voice3D parsePlaySpatial(const SceneContext& context, const Json& value, const std::string& pointer,
                         const SceneDesc& desc);

// The keys of the 3D events, for the event parser's lists of known keys.
extern const std::vector<std::string> kMoveEventKeys, kListenerEventKeys, kOccludeEventKeys;

// A "move", "listener" or "occlude" event (its time already read into event.frame). `voicePointer` gets
// the pointer of the voice name, for the check that a play names it first.
void parseMoveEvent(const ObjectView& view, SceneEvent& event, std::string& voicePointer);
void parseListenerEvent(const ObjectView& view, SceneEvent& event);
void parseOccludeEvent(const ObjectView& view, SceneEvent& event, std::string& voicePointer, int rate);

// After the events are sorted: a move without "velocity" moves at the velocity that reaches the voice's
// next move (of a 3D voice) on time, or stands still after its last one; a play without one starts at the
// velocity that reaches the voice's first move. Fails where a move names a voice that is not 3D.
void completeSpatialEvents(const SceneContext& context, SceneDesc& desc, int rate);

} // namespace segue::scene
