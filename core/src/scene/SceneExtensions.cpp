// The registry of scene sections and node types that modules add to the scene format: SceneRegistry
// values, the process-wide one, and the free functions that register into that one.
#include "segue/core/Scene.h"

#include <algorithm>
#include <mutex>

namespace segue {

struct SceneRegistry::State {
    mutable std::mutex mutex;
    std::vector<std::string> sections;
    std::map<std::string, NodeFactory> nodeTypes;
    std::map<std::string, NodeParameterResolver> parameterResolvers;
    std::vector<std::pair<std::string, SceneExtensionFactory>> extensions;
    std::vector<std::pair<std::string, SceneSectionCheck>> checks;
    std::vector<std::pair<std::string, ParameterTargetCheck>> parameterTargets;
};

namespace {
// Replaces the entry of `section`, or appends one (registration order is kept).
template <typename T>
void setEntry(std::vector<std::pair<std::string, T>>& entries, const std::string& section, T value) {
    for (auto& entry : entries)
        if (entry.first == section) {
            entry.second = std::move(value);
            return;
        }
    entries.emplace_back(section, std::move(value));
}
} // namespace

SceneRegistry::SceneRegistry() : m_state(std::make_unique<State>()) {}
SceneRegistry::~SceneRegistry() = default;

SceneRegistry& SceneRegistry::global() {
    static SceneRegistry instance;
    return instance;
}

void SceneRegistry::registerSection(const std::string& key) {
    std::lock_guard lock(m_state->mutex);
    std::vector<std::string>& sections = m_state->sections;
    if (std::find(sections.begin(), sections.end(), key) == sections.end()) sections.push_back(key);
}

void SceneRegistry::registerNodeType(const std::string& type, NodeFactory factory) {
    std::lock_guard lock(m_state->mutex);
    m_state->nodeTypes[type] = std::move(factory);
}

void SceneRegistry::registerNodeParameters(const std::string& type, NodeParameterResolver resolver) {
    std::lock_guard lock(m_state->mutex);
    m_state->parameterResolvers[type] = std::move(resolver);
}

void SceneRegistry::registerExtension(const std::string& section, SceneExtensionFactory factory) {
    registerSection(section);
    std::lock_guard lock(m_state->mutex);
    setEntry(m_state->extensions, section, std::move(factory));
}

void SceneRegistry::registerSectionCheck(const std::string& section, SceneSectionCheck check) {
    registerSection(section);
    std::lock_guard lock(m_state->mutex);
    setEntry(m_state->checks, section, std::move(check));
}

void SceneRegistry::registerParameterTarget(const std::string& key, ParameterTargetCheck check) {
    std::lock_guard lock(m_state->mutex);
    setEntry(m_state->parameterTargets, key, std::move(check));
}

std::vector<std::string> SceneRegistry::sections() const {
    std::lock_guard lock(m_state->mutex);
    return m_state->sections;
}

std::vector<std::string> SceneRegistry::nodeTypes() const {
    std::lock_guard lock(m_state->mutex);
    std::vector<std::string> types;
    for (const auto& entry : m_state->nodeTypes)
        types.push_back(entry.first);
    return types;
}

const NodeFactory* SceneRegistry::findNodeFactory(const std::string& type) const {
    std::lock_guard lock(m_state->mutex);
    const auto it = m_state->nodeTypes.find(type);
    return it == m_state->nodeTypes.end() ? nullptr : &it->second; // map nodes are stable
}

const NodeParameterResolver* SceneRegistry::findNodeParameterResolver(const std::string& type) const {
    std::lock_guard lock(m_state->mutex);
    const auto it = m_state->parameterResolvers.find(type);
    return it == m_state->parameterResolvers.end() ? nullptr : &it->second;
}

std::vector<std::pair<std::string, SceneExtensionFactory>> SceneRegistry::extensions() const {
    std::lock_guard lock(m_state->mutex);
    return m_state->extensions;
}

std::vector<std::pair<std::string, SceneSectionCheck>> SceneRegistry::sectionChecks() const {
    std::lock_guard lock(m_state->mutex);
    return m_state->checks;
}

std::vector<std::pair<std::string, ParameterTargetCheck>> SceneRegistry::parameterTargets() const {
    std::lock_guard lock(m_state->mutex);
    return m_state->parameterTargets;
}

// ---- the process-wide registry ---------------------------------------------------------------------

void registerSceneSection(const std::string& key) {
    SceneRegistry::global().registerSection(key);
}

void registerNodeType(const std::string& type, NodeFactory factory) {
    SceneRegistry::global().registerNodeType(type, std::move(factory));
}

void registerNodeParameters(const std::string& type, NodeParameterResolver resolver) {
    SceneRegistry::global().registerNodeParameters(type, std::move(resolver));
}

const NodeParameterResolver* findNodeParameterResolver(const std::string& type) {
    return SceneRegistry::global().findNodeParameterResolver(type);
}

void registerSceneExtension(const std::string& section, SceneExtensionFactory factory) {
    SceneRegistry::global().registerExtension(section, std::move(factory));
}

std::vector<std::string> registeredSceneSections() {
    return SceneRegistry::global().sections();
}

std::vector<std::string> registeredNodeTypes() {
    return SceneRegistry::global().nodeTypes();
}

const NodeFactory* findNodeFactory(const std::string& type) {
    return SceneRegistry::global().findNodeFactory(type);
}

} // namespace segue
