// The "plugin" insert type of scene files (docs/scene-format.md, "Plug-in inserts"). [control].
#include "segue/plugins/PluginScene.h"

#include "segue/core/MessageText.h"
#include "segue/core/Scene.h"
#include "segue/core/scene/SceneReference.h"
#include "segue/plugins/PluginNode.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <mutex>

namespace segue::plugins {

namespace {

using Json = scene::Json; // ordered: parameters are checked in the order the file gives them

const std::vector<std::string> kInsertKeys{"type",       "id",     "params",    "state",
                                           "state_text", "cc_map", "tempo_bpm", "sidechain"};

std::string number(double v) {
    char buffer[64];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    return std::string(buffer, r.ptr);
}

// "string \"...\"" (cut on a character boundary), "integer 3", ...: the scene walker's wording.
std::string describe(const Json& v) {
    return scene::describeJson(v);
}

std::string escape(const std::string& token) {
    std::string out;
    for (char c : token)
        out += c == '~' ? "~0" : (c == '/' ? "~1" : std::string(1, c));
    return out;
}

std::string joined(const std::vector<std::string>& names) {
    return scene::joinNames(names);
}

Error schema(const std::string& pointer, const std::string& message) {
    return makeError(ErrorCode::SceneSchema, pointer + ": " + message);
}

// The value of a parameter written in a scene: a number, or for an enum the name of a value.
Result<double> paramValue(const PluginInstance& instance, const ParamDesc& p, const Json& v,
                          const std::string& pointer) {
    const std::string range =
        number(p.minValue) + " to " + number(p.maxValue) + (p.unit.empty() ? "" : " (" + p.unit + ")");
    if (v.is_string() && p.isEnum()) {
        std::vector<std::string> names;
        // At most 1,024 names: a hostile range (-1e300 .. 1e300, where x + 1 == x) would never end.
        for (double x = p.minValue; x <= p.maxValue && names.size() < 1024; x += 1.0) {
            const std::string name = instance.valueToText(p.id, x);
            if (name == v.get<std::string>()) return x;
            names.push_back(name);
        }
        return schema(pointer,
                      "expected one of " + joined(names) + " for '" + p.name + "', found " + describe(v));
    }
    if (!v.is_number())
        return schema(pointer, "expected " + std::string(p.stepped() ? "integer" : "number") + " from " +
                                   range + " for '" + p.name + "', found " + describe(v));
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < p.minValue || x > p.maxValue || (p.stepped() && x != std::floor(x)))
        return schema(pointer, "expected " + std::string(p.stepped() ? "integer" : "number") + " from " +
                                   range + " for '" + p.name + "', found " + describe(v));
    return x;
}

Result<Json> parseInsertJson(const SceneInsert& insert, const std::string& where) {
    Json root;
    try {
        root = Json::parse(insert.json);
    } catch (const std::exception& e) {
        return schema(where,
                      std::string("expected a plug-in insert object, found malformed JSON: ") + e.what());
    }
    if (!root.is_object())
        return schema(where, "expected a plug-in insert (object), found " + describe(root));
    for (const auto& item : root.items())
        if (std::find(kInsertKeys.begin(), kInsertKeys.end(), item.key()) == kInsertKeys.end())
            return schema(where + "/" + escape(item.key()),
                          "unknown key '" + item.key() + "'; expected one of " + joined(kInsertKeys));
    const auto id = root.find("id");
    if (id == root.end())
        return schema(where + "/id", "expected the id of a plug-in (required key 'id'), found nothing");
    if (!id->is_string())
        return schema(where + "/id", "expected the id of a plug-in (string), found " + describe(*id));
    return root;
}

Result<std::string> pluginIdOf(const Json& root, const std::string& where) {
    const std::string id = root["id"].get<std::string>();
    if (PluginRegistry::global().find(id)) return id;
    std::vector<std::string> ids;
    for (const PluginInfo& info : PluginRegistry::global().plugins())
        ids.push_back(info.id);
    return schema(where + "/id", "expected the id of an installed plug-in (one of " + joined(ids) +
                                     "), found " + scene::foundName(id, ids));
}

Result<std::shared_ptr<Node>> createPluginNode(const SceneInsert& insert, const std::string& where) {
    Result<Json> parsed = parseInsertJson(insert, where);
    if (!parsed) return std::move(parsed).error();
    const Json& root = *parsed;
    Result<std::string> id = pluginIdOf(root, where);
    if (!id) return std::move(id).error();
    Result<std::shared_ptr<PluginNode>> created = PluginNode::create(*id);
    if (!created) return makeError(created.error().code, where + "/id: " + created.error().message);
    PluginNode& node = **created;
    PluginInstance& instance = node.instance();

    if (root.contains("state") && root.contains("state_text"))
        return schema(where + "/state_text", "expected only one of 'state' and 'state_text', found both");
    if (const auto s = root.find("state"); s != root.end()) {
        std::string bytes;
        if (!s->is_string() || !decodeBase64(s->get<std::string>(), bytes))
            return schema(where + "/state", "expected the plug-in's state in base64 (string), found " +
                                                (s->is_string() ? "text that is not base64" : describe(*s)));
        if (Result<void> r = node.loadState(bytes); !r) return schema(where + "/state", r.error().message);
    }
    if (const auto s = root.find("state_text"); s != root.end()) {
        if (!s->is_string())
            return schema(where + "/state_text",
                          "expected the plug-in's state as text (string), found " + describe(*s));
        if (Result<void> r = node.loadState(s->get<std::string>()); !r)
            return schema(where + "/state_text", r.error().message);
    }
    if (const auto params = root.find("params"); params != root.end()) {
        if (!params->is_object())
            return schema(where + "/params",
                          "expected an object of parameter values, found " + describe(*params));
        std::vector<std::string> names;
        for (const ParamDesc& p : instance.params())
            names.push_back(p.name);
        for (const auto& item : params->items()) {
            const std::string pointer = where + "/params/" + escape(item.key());
            const ParamDesc* p = instance.findParam(item.key());
            if (!p)
                return schema(pointer, "unknown parameter '" + item.key() + "' of '" + *id +
                                           "'; expected one of " + joined(names));
            Result<double> value = paramValue(instance, *p, item.value(), pointer);
            if (!value) return std::move(value).error();
            (void)node.setParameter(p->name, *value);
        }
    }
    if (const auto map = root.find("cc_map"); map != root.end()) {
        if (!map->is_object())
            return schema(where + "/cc_map",
                          "expected an object of CC number -> parameter name, found " + describe(*map));
        for (const auto& item : map->items()) {
            const std::string pointer = where + "/cc_map/" + escape(item.key());
            int cc = -1;
            const auto r = std::from_chars(item.key().data(), item.key().data() + item.key().size(), cc);
            if (r.ec != std::errc() || r.ptr != item.key().data() + item.key().size() || cc < 0 || cc > 119)
                return schema(pointer, "expected a CC number 0..119 as the key, found '" + item.key() + "'");
            if (!item.value().is_string() || !instance.findParam(item.value().get<std::string>()))
                return schema(pointer, "expected the name of a parameter of '" + *id + "', found " +
                                           describe(item.value()));
            (void)node.mapCc(-1, cc, item.value().get<std::string>());
        }
    }
    if (const auto tempo = root.find("tempo_bpm"); tempo != root.end()) {
        if (!tempo->is_number() || !(tempo->get<double>() >= 20.0 && tempo->get<double>() <= 999.0))
            return schema(where + "/tempo_bpm",
                          "expected number from 20 to 999 (bpm), found " + describe(*tempo));
        node.setTempo(tempo->get<double>());
    }
    return std::shared_ptr<Node>(std::move(*created));
}

Result<NodeParameterRef> resolvePluginParameter(const SceneInsert& insert, const std::string& name,
                                                const std::string& where) {
    Result<Json> parsed = parseInsertJson(insert, where);
    if (!parsed) return std::move(parsed).error();
    Result<std::string> id = pluginIdOf(*parsed, where);
    if (!id)
        return schema(where,
                      "the insert names no installed plug-in ('" + (*parsed)["id"].get<std::string>() + "')");
    Result<std::vector<ParamDesc>> params = PluginRegistry::global().parameters(*id);
    if (!params) return schema(where, params.error().message);
    std::vector<std::string> names;
    for (const ParamDesc& p : *params) {
        names.push_back(p.name);
        if (p.name != name) continue;
        NodeParameterRef ref;
        ref.id = p.id;
        ref.unit = p.unit;
        ref.minValue = p.minValue;
        ref.maxValue = p.maxValue;
        ref.integer = p.stepped();
        ref.initialValue = p.defaultValue;
        const Json& root = *parsed;
        if (root.contains("params") && root["params"].is_object() && root["params"].contains(name) &&
            root["params"][name].is_number())
            ref.initialValue = root["params"][name].get<double>();
        return ref;
    }
    return schema(where,
                  "unknown parameter '" + name + "' of '" + *id + "'; expected one of " + joined(names));
}

const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

} // namespace

void registerSceneTypes(SceneRegistry& registry) {
    registry.registerNodeType("plugin", &createPluginNode);
    registry.registerNodeParameters("plugin", &resolvePluginParameter);
}

void registerSceneTypes() {
    static std::once_flag once;
    std::call_once(once, [] { registerSceneTypes(SceneRegistry::global()); });
}

std::string encodeBase64(const std::string& bytes) {
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t b0 = uint8_t(bytes[i]);
        const uint32_t b1 = i + 1 < bytes.size() ? uint8_t(bytes[i + 1]) : 0;
        const uint32_t b2 = i + 2 < bytes.size() ? uint8_t(bytes[i + 2]) : 0;
        const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
        out += kAlphabet[(v >> 18) & 63];
        out += kAlphabet[(v >> 12) & 63];
        out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
    }
    return out;
}

bool decodeBase64(const std::string& text, std::string& bytes) {
    if (text.size() % 4 != 0) return false;
    bytes.clear();
    const auto value = [](char c) -> int {
        const char* p = std::strchr(kAlphabet, c);
        return c != '\0' && p ? int(p - kAlphabet) : -1;
    };
    for (size_t i = 0; i < text.size(); i += 4) {
        int v[4];
        int pad = 0;
        for (int k = 0; k < 4; ++k) {
            const char c = text[i + size_t(k)];
            if (c == '=' && i + 4 == text.size() && k >= 2) {
                v[k] = 0;
                ++pad;
                continue;
            }
            if (pad > 0) return false;
            v[k] = value(c);
            if (v[k] < 0) return false;
        }
        const uint32_t x = uint32_t(v[0] << 18 | v[1] << 12 | v[2] << 6 | v[3]);
        bytes += char((x >> 16) & 0xFF);
        if (pad < 2) bytes += char((x >> 8) & 0xFF);
        if (pad < 1) bytes += char(x & 0xFF);
    }
    return true;
}

} // namespace segue::plugins
