#pragma once
// segue.h's 3D descriptions in the C++ API's terms. [any]
#include "segue/core/Spatial3D.h"
#include "segue/segue.h"

namespace segue::capi {

// A segue_voice_3d as a Voice3D, checked (struct_size, the model, every range); the message starts with
// `function` and names the field.
Result<Voice3D> toVoice3D(const segue_voice_3d& spatial, const char* function);

} // namespace segue::capi
