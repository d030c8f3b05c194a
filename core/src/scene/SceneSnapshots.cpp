// The "snapshots" section (docs/parameters.md#snapshots). Each snapshot:
//   {"id": "pause_menu", "mode": "override", "priority": 10, "fade_in_s": 0.3, "fade_out_s": 0.5,
//    "targets": [{"bus": "world", "property": "gain_db", "value": -18},
//                {"bus": "music", "insert": 0, "param": "cutoff_hz", "value": 800}]}
#include "scene/SceneParameters.h"

#include "segue/core/scene/SceneReference.h"

#include <algorithm>
#include <limits>

namespace segue::scene {

namespace {

constexpr double kMinGainDb = -144.0, kMaxGainDb = 24.0;
const std::vector<std::string> kSnapshotKeys{"id",         "mode",   "priority", "fade_in_s",
                                             "fade_out_s", "active", "targets"};
const std::vector<std::string> kTargetKeys{"bus", "send", "property", "insert", "param", "value"};
const std::vector<std::string> kModes{"override", "offset"};

SceneSnapshotTarget parseTarget(const SceneContext& context, const Json& value, const std::string& pointer,
                                SnapshotMode mode, const SceneDesc& desc, const SceneRegistry& registry) {
    const ObjectView view(context, value, pointer, kTargetKeys, "a snapshot target");
    SceneSnapshotTarget t;
    t.pointer = pointer;
    const SceneBus& bus = targetBus(context, view, desc);
    t.bus = bus.id;
    const Json* v = view.find("value");
    if (!v) context.expected(view.child("value"), "a value (required key 'value')", "nothing");
    const auto gainValue = [&] {
        return mode == SnapshotMode::Override
                   ? numberValue(context, *v, view.child("value"), kMinGainDb, kMaxGainDb, "dB")
                   : numberValue(context, *v, view.child("value"), kMinGainDb - kMaxGainDb,
                                 kMaxGainDb - kMinGainDb, "dB");
    };
    if (view.has("send")) {
        for (const char* key : {"property", "insert", "param"})
            if (view.has(key))
                context.expected(view.child(key), "no '" + std::string(key) + "' in a send target",
                                 describeJson(*view.find(key)));
        t.kind = SnapshotTargetKind::SendGain;
        const SceneSend& send = targetSend(context, view, bus);
        t.send = send.to;
        t.initialValue = send.gainDb;
        t.value = gainValue();
        return t;
    }
    if (view.has("param") || view.has("insert")) {
        if (view.has("property"))
            context.expected(view.child("property"), "either 'property' or 'insert' and 'param'", "both");
        t.kind = SnapshotTargetKind::InsertParameter;
        const NodeParameterRef ref = targetInsertParameter(context, view, bus, registry, t.insert, t.param);
        t.parameterId = ref.id;
        t.initialValue = ref.initialValue;
        t.minValue = ref.minValue;
        t.maxValue = ref.maxValue;
        const std::string unit = ref.unit.empty() ? "" : " " + ref.unit;
        if (mode == SnapshotMode::Override) {
            t.value = numberValue(context, *v, view.child("value"), ref.minValue, ref.maxValue, ref.unit);
        } else {
            const double span = ref.maxValue - ref.minValue;
            t.value = numberValue(context, *v, view.child("value"), -span, span, ref.unit);
        }
    } else {
        const std::string property = view.requiredString("property", "\"gain_db\" (or 'insert' and 'param')");
        if (property != "gain_db")
            failUnknownName(context, view.child("property"), "a bus property of a snapshot (\"gain_db\")",
                            property, {"gain_db"});
        t.kind = SnapshotTargetKind::BusGain;
        t.value = gainValue();
    }
    return t;
}

} // namespace

void parseSnapshots(const SceneContext& context, const Json& list, SceneDesc& desc,
                    const SceneRegistry& registry) {
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string pointer = "/snapshots/" + std::to_string(i);
        const ObjectView view(context, list[i], pointer, kSnapshotKeys, "a snapshot");
        SceneSnapshot s;
        s.pointer = pointer;
        s.id = view.requiredString("id", "a snapshot id");
        for (size_t j = 0; j < desc.snapshots.size(); ++j)
            if (desc.snapshots[j].id == s.id)
                failDuplicateName(context, view.child("id"), "snapshot id", s.id,
                                  "/snapshots/" + std::to_string(j) + "/id");
        s.mode = SnapshotMode(view.choice("mode", 0, kModes));
        s.priority = int(view.integer("priority", 0, -1000000, 1000000));
        s.fadeInSeconds = view.number("fade_in_s", 0.0, 0.0, 3600.0, "seconds");
        s.fadeOutSeconds = view.number("fade_out_s", 0.0, 0.0, 3600.0, "seconds");
        s.active = view.boolean("active", false);
        if (const Json* targets = view.array("targets", "a list of snapshot targets"))
            for (size_t t = 0; t < targets->size(); ++t) {
                SceneSnapshotTarget target =
                    parseTarget(context, (*targets)[t], view.child("targets") + "/" + std::to_string(t),
                                s.mode, desc, registry);
                // One entry per property in a snapshot: a second would be ambiguous.
                for (const SceneSnapshotTarget& other : s.targets)
                    if (other.kind == target.kind && other.bus == target.bus && other.send == target.send &&
                        (target.kind != SnapshotTargetKind::InsertParameter ||
                         (other.insert == target.insert && other.parameterId == target.parameterId)))
                        context.expected(target.pointer, "a property this snapshot does not set yet",
                                         "a second entry for it (first at " + other.pointer + ")");
                s.targets.push_back(std::move(target));
            }
        desc.snapshots.push_back(std::move(s));
    }
}

} // namespace segue::scene
