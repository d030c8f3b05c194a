#pragma once
// Private view of the scene registry (SceneExtensions.cpp) for applyScene.
#include "segue/core/Scene.h"

#include <string>
#include <utility>
#include <vector>

namespace segue {
std::vector<std::pair<std::string, SceneExtensionFactory>> registeredSceneExtensions();
} // namespace segue
