// The "parameters" section (docs/parameters.md). Each parameter:
//   {"id": "speed", "min": 0, "max": 200, "default": 0, "seek_per_s": 100,
//    "targets": [{"bus": "engine", "property": "gain_db", "curve": [[0, -30], [200, 0]]},
//                {"bus": "engine", "property": "mute", "curve": [[0, 1], [1, 0, "constant"]]},
//                {"bus": "engine", "insert": 0, "param": "cutoff_hz", "curve": [...]}]}
#include "scene/SceneParameters.h"

#include "nodes/BuiltinNodes.h"
#include "scene/SceneParameterTargets.h"
#include "segue/core/MessageText.h"
#include "segue/core/scene/SceneCurve.h"
#include "segue/core/scene/SceneReference.h"

#include <algorithm>
#include <cmath>

namespace segue::scene {

namespace {

constexpr double kMinGainDb = -144.0, kMaxGainDb = 24.0;
const std::vector<std::string> kParameterKeys{"id",         "min",     "max",  "default",
                                              "seek_per_s", "targets", "scope"};
const std::vector<std::string> kScopes{"global", "voice"};
const std::vector<std::string> kTargetKeys{"bus", "snapshot", "send", "property", "insert", "param", "curve"};
const std::vector<std::string> kProperties{"gain_db", "mute"};

std::string suggestion(const std::string& name, const std::vector<std::string>& candidates) {
    const std::string s = closestName(name, candidates);
    return s.empty() ? "" : " (did you mean '" + s + "'?)";
}

// Every y of the curve within [low, high]: the shapes are monotone between points, so the points bound it.
void checkCurveRange(const SceneContext& context, const mix::Curve& curve, const std::string& pointer,
                     double low, double high, const std::string& what) {
    const auto& points = curve.points();
    for (size_t i = 0; i < points.size(); ++i)
        if (!(points[i].y >= low && points[i].y <= high))
            context.expected(pointer + "/" + std::to_string(i), what, "y " + describeJson(Json(points[i].y)));
}

SceneParameterTarget parseTarget(const SceneContext& context, const Json& value, const std::string& pointer,
                                 const SceneDesc& desc, const SceneRegistry& registry, ParameterScope scope) {
    if (SceneParameterTarget t; parseVoiceOrModuleTarget(context, value, pointer, desc, registry, scope, t))
        return t; // SceneParameterTargets.cpp
    const ObjectView view(context, value, pointer, kTargetKeys, "a parameter target");
    SceneParameterTarget t;
    t.pointer = pointer;
    if (view.has("snapshot")) {
        for (const char* key : {"bus", "insert", "param"})
            if (view.has(key))
                context.expected(view.child(key), "no '" + std::string(key) + "' in a snapshot target",
                                 describeJson(*view.find(key)));
        t.kind = ParameterTargetKind::SnapshotIntensity;
        t.snapshot = view.requiredString("snapshot", "the id of a snapshot in /snapshots");
        std::vector<std::string> ids;
        for (const SceneSnapshot& s : desc.snapshots)
            ids.push_back(s.id);
        if (std::find(ids.begin(), ids.end(), t.snapshot) == ids.end())
            failUnknownName(context, view.child("snapshot"), "the id of a snapshot in /snapshots", t.snapshot,
                            ids);
        const std::string property = view.requiredString("property", "\"intensity\"");
        if (property != "intensity")
            failUnknownName(context, view.child("property"), "a snapshot property (\"intensity\")", property,
                            {"intensity"});
        const Json* curve = view.find("curve");
        if (!curve) context.expected(view.child("curve"), "a curve (required key 'curve')", "nothing");
        t.curve = parseCurve(context, *curve, view.child("curve"));
        checkCurveRange(context, t.curve, view.child("curve"), 0.0, 1.0, "intensities (0 to 1)");
        return t;
    }
    const SceneBus& target = targetBus(context, view, desc);
    const SceneBus* bus = &target;
    t.bus = bus->id;
    const Json* curve = view.find("curve");
    if (!curve) context.expected(view.child("curve"), "a curve (required key 'curve')", "nothing");
    t.curve = parseCurve(context, *curve, view.child("curve"));
    if (view.has("send")) {
        for (const char* key : {"property", "insert", "param"})
            if (view.has(key))
                context.expected(view.child(key), "no '" + std::string(key) + "' in a send target",
                                 describeJson(*view.find(key)));
        t.kind = ParameterTargetKind::SendGain;
        const SceneSend& send = targetSend(context, view, *bus);
        t.send = send.to;
        t.initialValue = send.gainDb;
        checkCurveRange(context, t.curve, view.child("curve"), -2.0 * kMaxGainDb + kMinGainDb,
                        kMaxGainDb - kMinGainDb, "gain offsets in dB (-192 to 168)");
        return t;
    }
    if (view.has("param") || view.has("insert")) {
        if (view.has("property"))
            context.expected(view.child("property"), "either 'property' or 'insert' and 'param'", "both");
        t.kind = ParameterTargetKind::InsertParameter;
        const NodeParameterRef ref = targetInsertParameter(context, view, *bus, registry, t.insert, t.param);
        t.parameterId = ref.id;
        t.initialValue = ref.initialValue;
        t.minValue = ref.minValue;
        t.maxValue = ref.maxValue;
        checkCurveRange(context, t.curve, view.child("curve"), ref.minValue, ref.maxValue,
                        "values of '" + t.param + "' (" + describeJson(Json(ref.minValue)) + " to " +
                            describeJson(Json(ref.maxValue)) + (ref.unit.empty() ? "" : " " + ref.unit) +
                            ")");
        return t;
    }
    const std::string property =
        view.requiredString("property", "\"gain_db\" or \"mute\" (or 'insert' and 'param')");
    if (property == "gain_db") {
        t.kind = ParameterTargetKind::BusGain;
        checkCurveRange(context, t.curve, view.child("curve"), -2.0 * kMaxGainDb + kMinGainDb,
                        kMaxGainDb - kMinGainDb, "gain offsets in dB (-192 to 168)");
    } else if (property == "mute") {
        t.kind = ParameterTargetKind::BusMute;
    } else {
        failUnknownName(context, view.child("property"), "a bus property (\"gain_db\" or \"mute\")", property,
                        kProperties);
    }
    return t;
}

} // namespace

const SceneBus& targetBus(const SceneContext& context, const ObjectView& view, const SceneDesc& desc) {
    const std::string id = view.requiredString("bus", "the id of a bus in /buses or \"master\"");
    std::vector<std::string> busIds;
    const SceneBus* bus = nullptr;
    for (const SceneBus& b : desc.buses) {
        busIds.push_back(b.id);
        if (b.id == id) bus = &b;
    }
    if (id == "master" && !bus) {
        static const SceneBus master{.id = "master", .parent = ""};
        bus = &master;
    }
    if (std::find(busIds.begin(), busIds.end(), "master") == busIds.end()) busIds.push_back("master");
    if (!bus)
        failUnknownName(context, view.child("bus"), "the id of a bus in /buses or \"master\"", id, busIds);
    return *bus;
}

const SceneSend& targetSend(const SceneContext& context, const ObjectView& view, const SceneBus& bus) {
    const std::string to = view.requiredString("send", "the target bus of a send of bus '" + bus.id + "'");
    std::vector<std::string> targets;
    for (const SceneSend& s : bus.sends) {
        if (s.to == to) return s;
        targets.push_back(s.to);
    }
    if (targets.empty())
        context.expected(view.child("send"), "the target bus of a send of bus '" + bus.id + "'",
                         quotedText(to) + " (the bus has no sends)");
    failUnknownName(context, view.child("send"), "the target bus of a send of bus '" + bus.id + "'", to,
                    targets);
}

NodeParameterRef targetInsertParameter(const SceneContext& context, const ObjectView& view,
                                       const SceneBus& bus, const SceneRegistry& registry, int& insertIndex,
                                       std::string& param) {
    const Json* insert = view.find("insert");
    if (!insert) context.expected(view.child("insert"), "an insert index (required with 'param')", "nothing");
    if (bus.inserts.empty())
        context.expected(view.child("insert"), "the index of an insert of bus '" + bus.id + "'",
                         describeJson(*insert) + " (the bus has no inserts)");
    insertIndex =
        int(integerValue(context, *insert, view.child("insert"), 0, int64_t(bus.inserts.size()) - 1));
    param = view.requiredString("param", "a parameter name");
    return resolveInsertParameter(context, bus.inserts[size_t(insertIndex)], param, view.child("param"),
                                  registry);
}

NodeParameterRef resolveInsertParameter(const SceneContext& context, const SceneInsert& target,
                                        const std::string& name, const std::string& pointer,
                                        const SceneRegistry& registry) {
    const std::vector<nodes::BuiltinParameter> params = nodes::builtinParameters(target.type);
    NodeParameterRef ref;
    if (params.empty()) {
        const NodeParameterResolver* resolver = registry.findNodeParameterResolver(target.type);
        if (!resolver)
            context.fail(pointer, "unknown parameter '" + name + "' of '" + target.type +
                                      "' (the node type has no parameters)");
        Result<NodeParameterRef> resolved = (*resolver)(target, name, pointer);
        if (!resolved)
            throw SceneFailure{
                makeError(ErrorCode::SceneSchema, context.file() + ": " + resolved.error().message)};
        return *resolved;
    }
    std::vector<std::string> names;
    for (const nodes::BuiltinParameter& p : params)
        names.push_back(p.info.name);
    const auto found = std::find(names.begin(), names.end(), name);
    if (found == names.end())
        context.fail(pointer, "unknown parameter '" + name + "' of '" + target.type + "'; expected one of " +
                                  joinNames(names) + suggestion(name, names));
    const nodes::BuiltinParameter& p = params[size_t(found - names.begin())];
    ref.id = p.info.id;
    ref.unit = p.info.unit;
    ref.minValue = p.info.minValue;
    ref.maxValue = p.info.maxValue;
    ref.integer = p.integer;
    const auto initial = target.params.find(p.info.name);
    ref.initialValue = initial != target.params.end() ? initial->second : p.info.defaultValue;
    return ref;
}

void parseParameters(const SceneContext& context, const Json& list, SceneDesc& desc,
                     const SceneRegistry& registry) {
    // Who drives a single-driver property (an insert parameter, a mute), for the duplicate check.
    std::vector<std::pair<std::string, std::string>> drivenBy; // key -> pointer of the first target
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string pointer = "/parameters/" + std::to_string(i);
        const ObjectView view(context, list[i], pointer, kParameterKeys, "a game parameter");
        SceneParameter p;
        p.pointer = pointer;
        p.id = view.requiredString("id", "a parameter id");
        p.scope = ParameterScope(view.choice("scope", 0, kScopes));
        for (size_t j = 0; j < desc.parameters.size(); ++j)
            if (desc.parameters[j].id == p.id)
                failDuplicateName(context, view.child("id"), "parameter id", p.id,
                                  "/parameters/" + std::to_string(j) + "/id");
        p.minValue = view.number("min", 0.0, -1e9, 1e9, "");
        p.maxValue = view.number("max", 1.0, -1e9, 1e9, "");
        if (!(p.maxValue > p.minValue))
            context.expected(view.child("max"),
                             "a number greater than min (" + describeJson(Json(p.minValue)) + ")",
                             describeJson(Json(p.maxValue)));
        p.defaultValue = view.number("default", p.minValue, p.minValue, p.maxValue, "");
        p.seekPerSecond = view.number("seek_per_s", 0.0, 0.0, 1e12, "per second");
        if (const Json* targets = view.array("targets", "a list of parameter targets"))
            for (size_t t = 0; t < targets->size(); ++t) {
                SceneParameterTarget target =
                    parseTarget(context, (*targets)[t], view.child("targets") + "/" + std::to_string(t), desc,
                                registry, p.scope);
                if (const std::string key = singleDriverKey(target); !key.empty()) {
                    for (const auto& [driven, first] : drivenBy)
                        if (driven == key)
                            context.expected(target.pointer, "a property no other parameter drives",
                                             "a second driver of " + key + " (first at " + first + ")");
                    drivenBy.emplace_back(key, target.pointer);
                }
                p.targets.push_back(std::move(target));
            }
        desc.parameters.push_back(std::move(p));
    }
}

} // namespace segue::scene
