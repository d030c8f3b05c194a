#pragma once
// Scene text (SceneText.cpp): JSON text parsed for the scene parser. Internal to segue_core. [control]
#include "segue/core/scene/SceneJson.h"

#include <string>

namespace segue::scene {

// The JSON value of `text` (from `file`, named in messages). Throws SceneFailure: SceneSyntax with line and
// column for malformed JSON, SceneSchema naming the pointer of a key given twice in one object.
Json parseJsonText(const std::string& text, const std::string& file);

} // namespace segue::scene
