#include "nodes/BuiltinNodes.h"

#include "nodes/DelayNode.h"
#include "nodes/FilterNode.h"
#include "nodes/GainNode.h"
#include "segue/core/Scene.h"

#include <charconv>
#include <cmath>

namespace segue::nodes {

const std::vector<std::string>& builtinNodeTypes() {
    static const std::vector<std::string> types{"gain", "filter", "delay"};
    return types;
}

std::unique_ptr<BuiltinNode> makeBuiltinNode(const std::string& type) {
    if (type == "gain") return std::make_unique<GainNode>();
    if (type == "filter") return std::make_unique<FilterNode>();
    if (type == "delay") return std::make_unique<DelayNode>();
    return nullptr;
}

std::vector<BuiltinParameter> builtinParameters(const std::string& type) {
    const BuiltinParameter* table = nullptr;
    int count = 0;
    if (type == "gain") table = GainNode::parameters(), count = GainNode::parameterTableSize();
    if (type == "filter") table = FilterNode::parameters(), count = FilterNode::parameterTableSize();
    if (type == "delay") table = DelayNode::parameters(), count = DelayNode::parameterTableSize();
    return table ? std::vector<BuiltinParameter>(table, table + count) : std::vector<BuiltinParameter>{};
}

std::string escapePointerToken(const std::string& token) {
    std::string out;
    out.reserve(token.size());
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::string formatNumber(double value) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    return std::string(buffer, result.ptr);
}

Result<uint32_t> checkBuiltinParameter(const std::string& type, const std::string& name, double value,
                                       const std::string& where) {
    const std::vector<BuiltinParameter> table = builtinParameters(type);
    const std::string pointer = where + "/params/" + escapePointerToken(name);
    for (const BuiltinParameter& p : table) {
        if (p.info.name != name) continue;
        const std::string range = formatNumber(p.info.minValue) + " to " + formatNumber(p.info.maxValue);
        const std::string unit = p.info.unit.empty() ? "" : " (" + p.info.unit + ")";
        const std::string kind = p.integer ? "integer" : "number";
        if (!std::isfinite(value) || value < p.info.minValue || value > p.info.maxValue ||
            (p.integer && value != std::floor(value)))
            return makeError(ErrorCode::SceneSchema, pointer + ": expected " + kind + " from " + range +
                                                         unit + " for '" + name + "' of '" + type +
                                                         "', found number " + formatNumber(value));
        return p.info.id;
    }
    std::string names;
    for (const BuiltinParameter& p : table)
        names += (names.empty() ? "" : ", ") + p.info.name;
    return makeError(ErrorCode::SceneSchema, pointer + ": unknown parameter '" + name + "' of '" + type +
                                                 "'; expected one of " + names);
}

} // namespace segue::nodes

namespace segue {

Result<std::shared_ptr<Node>> createBuiltinNode(const SceneInsert& insert, const std::string& where) {
    return createBuiltinNode(insert, where, SceneRegistry::global());
}

Result<std::shared_ptr<Node>> createBuiltinNode(const SceneInsert& insert, const std::string& where,
                                                const SceneRegistry& registry) {
    if (const NodeFactory* factory = registry.findNodeFactory(insert.type)) return (*factory)(insert, where);
    std::unique_ptr<nodes::BuiltinNode> node = nodes::makeBuiltinNode(insert.type);
    if (!node) {
        std::string types;
        for (const std::string& t : nodes::builtinNodeTypes())
            types += (types.empty() ? "" : ", ") + t;
        return makeError(ErrorCode::SceneSchema,
                         where + "/type: unknown node type '" + insert.type + "'; expected one of " + types);
    }
    for (const auto& [name, value] : insert.params) {
        Result<uint32_t> id = nodes::checkBuiltinParameter(insert.type, name, value, where);
        if (!id) return std::move(id).error();
        node->setInitialParameter(*id, value);
    }
    return std::shared_ptr<Node>(std::move(node));
}

} // namespace segue
