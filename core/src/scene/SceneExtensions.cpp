// The registry of scene sections and node types that modules add to the scene format.
#include "segue/core/Scene.h"
#include "scene/SceneRegistry.h"

#include <algorithm>
#include <mutex>

namespace segue {

namespace {

struct Registry {
    std::mutex mutex;
    std::vector<std::string> sections;
    std::map<std::string, NodeFactory> nodeTypes;
    std::map<std::string, NodeParameterResolver> parameterResolvers;
    std::vector<std::pair<std::string, SceneExtensionFactory>> extensions;
};

Registry& registry() {
    static Registry instance;
    return instance;
}

} // namespace

void registerSceneSection(const std::string& key) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    if (std::find(r.sections.begin(), r.sections.end(), key) == r.sections.end()) r.sections.push_back(key);
}

void registerNodeType(const std::string& type, NodeFactory factory) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    r.nodeTypes[type] = std::move(factory);
}

void registerNodeParameters(const std::string& type, NodeParameterResolver resolver) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    r.parameterResolvers[type] = std::move(resolver);
}

const NodeParameterResolver* findNodeParameterResolver(const std::string& type) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    const auto it = r.parameterResolvers.find(type);
    return it == r.parameterResolvers.end() ? nullptr : &it->second;
}

void registerSceneExtension(const std::string& section, SceneExtensionFactory factory) {
    registerSceneSection(section);
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    for (auto& entry : r.extensions)
        if (entry.first == section) {
            entry.second = std::move(factory);
            return;
        }
    r.extensions.emplace_back(section, std::move(factory));
}

std::vector<std::pair<std::string, SceneExtensionFactory>> registeredSceneExtensions() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    return r.extensions;
}

std::vector<std::string> registeredSceneSections() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    return r.sections;
}

std::vector<std::string> registeredNodeTypes() {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    std::vector<std::string> types;
    for (const auto& entry : r.nodeTypes) types.push_back(entry.first);
    return types;
}

const NodeFactory* findNodeFactory(const std::string& type) {
    Registry& r = registry();
    std::lock_guard lock(r.mutex);
    const auto it = r.nodeTypes.find(type);
    return it == r.nodeTypes.end() ? nullptr : &it->second; // map nodes are stable
}

} // namespace segue
