// Errors about names in scene files, in one style (segue/core/scene/SceneReference.h).
#include "segue/core/scene/SceneReference.h"

#include "segue/core/MessageText.h"

namespace segue::scene {

std::string foundName(const std::string& name, const std::vector<std::string>& candidates) {
    // Whole (describeJson shortens long strings), escaped as JSON, bytes that are not UTF-8 as \xNN: the
    // message stays valid UTF-8 and writing it cannot throw.
    std::string text = "string " + quotedText(name);
    const std::string suggestion = closestName(name, candidates);
    if (!suggestion.empty()) text += " (did you mean '" + printableText(suggestion) + "'?)";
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
