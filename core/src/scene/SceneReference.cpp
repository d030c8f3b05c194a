// Errors about names in scene files, in one style (segue/core/scene/SceneReference.h).
#include "segue/core/scene/SceneReference.h"

namespace segue::scene {

std::string foundName(const std::string& name, const std::vector<std::string>& candidates) {
    std::string text = "string " + Json(name).dump(); // whole (describeJson shortens long strings)
    const std::string suggestion = closestName(name, candidates);
    if (!suggestion.empty()) text += " (did you mean '" + suggestion + "'?)";
    return text;
}

void failUnknownName(const SceneContext& context, const std::string& pointer, const std::string& what,
                     const std::string& name, const std::vector<std::string>& candidates) {
    context.expected(pointer, what, foundName(name, candidates));
}

void failDuplicateName(const SceneContext& context, const std::string& pointer, const std::string& what,
                       const std::string& name, const std::string& firstAt) {
    context.expected(pointer, "a unique " + what,
                     foundName(name) + " again" + (firstAt.empty() ? "" : " (first at " + firstAt + ")"));
}

} // namespace segue::scene
