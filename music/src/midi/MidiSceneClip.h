#pragma once
// MIDI clips written in a scene's "music" section (docs/scene-format.md, "MIDI cues"), parsed with the
// core scene parser's JSON walker: failures throw SceneFailure with "<file>: <pointer>: expected ...".
//
// Threads: [control].
#include "segue/core/scene/SceneJson.h"
#include "segue/music/MusicClock.h"
#include "segue/music/midi/MidiClip.h"

#include <memory>
#include <string>

namespace segue::music::midi {

// {"notes": [...], "cc": [...], "bend": [...], "end_beat": N}. Positions are the cue's beats from the
// entry marker ("beat": number, may be negative in the pickup) or "at": "bar:beat" (1-based, bar 0 is the
// pickup bar, the beat may be fractional) counted with `meter`.
std::shared_ptr<const MidiClip> parseInlineClip(const scene::SceneContext& context, const scene::Json& value,
                                                const std::string& pointer, const MeterMap& meter,
                                                double pickupBeats);

} // namespace segue::music::midi
