// Voice targets and module targets of game parameters (SceneParameterTargets.h).
#include "scene/SceneParameterTargets.h"

#include "segue/core/scene/SceneCurve.h"
#include "segue/core/scene/SceneReference.h"

#include <algorithm>

namespace segue::scene {

namespace {

const std::vector<std::string> kVoiceTargetKeys{"sound", "property", "curve"};
const std::vector<std::string> kVoiceProperties{"gain_db", "pitch_semitones", "pan", "occlusion",
                                                "obstruction"};

struct VoiceRange {
    double low, high;
    const char* what;
};
// Offsets: the sum with the voice's own value is clamped to the voice's range when it is sent.
constexpr VoiceRange kVoiceRanges[] = {
    {-192.0, 168.0, "gain offsets in dB (-192 to 168)"},
    {-96.0, 96.0, "pitch offsets in semitones (-96 to 96)"},
    {-2.0, 2.0, "pan offsets (-2 to 2)"},
    {-1.0, 1.0, "occlusion offsets (-1 to 1)"},
    {-1.0, 1.0, "obstruction offsets (-1 to 1)"},
};

const mix::Curve& requiredCurve(const SceneContext& context, const ObjectView& view, mix::Curve& out) {
    const Json* curve = view.find("curve");
    if (!curve) context.expected(view.child("curve"), "a curve (required key 'curve')", "nothing");
    out = parseCurve(context, *curve, view.child("curve"));
    return out;
}

void parseVoiceTarget(const SceneContext& context, const Json& value, const std::string& pointer,
                      const SceneDesc& desc, SceneParameterTarget& t) {
    const ObjectView view(context, value, pointer, kVoiceTargetKeys, "a voice target");
    t.sound = view.requiredString("sound", "the id of a sound in /sounds");
    std::vector<std::string> soundIds;
    for (const SceneSound& s : desc.sounds)
        soundIds.push_back(s.id);
    if (std::find(soundIds.begin(), soundIds.end(), t.sound) == soundIds.end())
        failUnknownName(context, view.child("sound"), "the id of a sound in /sounds", t.sound, soundIds);
    const std::string property = view.requiredString(
        "property",
        "a voice property (\"gain_db\", \"pitch_semitones\", \"pan\", \"occlusion\" or \"obstruction\")");
    const auto found = std::find(kVoiceProperties.begin(), kVoiceProperties.end(), property);
    if (found == kVoiceProperties.end())
        failUnknownName(
            context, view.child("property"),
            "a voice property (\"gain_db\", \"pitch_semitones\", \"pan\", \"occlusion\" or \"obstruction\")",
            property, kVoiceProperties);
    const size_t index = size_t(found - kVoiceProperties.begin());
    constexpr ParameterTargetKind kinds[] = {
        ParameterTargetKind::VoiceGain, ParameterTargetKind::VoicePitch, ParameterTargetKind::VoicePan,
        ParameterTargetKind::VoiceOcclusion, ParameterTargetKind::VoiceObstruction};
    t.kind = kinds[index];
    requiredCurve(context, view, t.curve);
    const auto& points = t.curve.points();
    for (size_t i = 0; i < points.size(); ++i)
        if (!(points[i].y >= kVoiceRanges[index].low && points[i].y <= kVoiceRanges[index].high))
            context.expected(view.child("curve") + "/" + std::to_string(i), kVoiceRanges[index].what,
                             "y " + describeJson(Json(points[i].y)));
}

} // namespace

bool parseVoiceOrModuleTarget(const SceneContext& context, const Json& value, const std::string& pointer,
                              const SceneDesc& desc, const SceneRegistry& registry, ParameterScope scope,
                              SceneParameterTarget& target) {
    if (!value.is_object()) return false; // the bus target's view says what was expected
    target.pointer = pointer;
    if (value.contains("sound")) {
        if (scope != ParameterScope::Voice)
            context.expected(pointer + "/sound",
                             "a bus, insert or module target (voice targets need \"scope\": \"voice\" on "
                             "the parameter)",
                             "a voice target");
        parseVoiceTarget(context, value, pointer, desc, target);
        return true;
    }
    if (scope == ParameterScope::Voice)
        context.expected(pointer,
                         "a voice target {\"sound\": ..., \"property\": ..., \"curve\": ...} (a parameter "
                         "with \"scope\": \"voice\" drives the voices of sounds)",
                         describeJson(value));
    for (const auto& [key, check] : registry.parameterTargets()) {
        if (!value.contains(key)) continue;
        const ObjectView view(context, value, pointer, {key, "property", "curve"}, "a " + key + " target");
        target.kind = ParameterTargetKind::Extension;
        target.module = key;
        target.name = view.requiredString(key, "the name of a " + key + " target");
        target.property = view.string("property", "", "a property name");
        requiredCurve(context, view, target.curve);
        return true;
    }
    return false;
}

std::string singleDriverKey(const SceneParameterTarget& target) {
    switch (target.kind) {
    case ParameterTargetKind::BusMute:
        return target.bus + "/mute";
    case ParameterTargetKind::InsertParameter:
        return target.bus + "/" + std::to_string(target.insert) + "/" + target.param;
    case ParameterTargetKind::Extension:
        return target.module + "/" + target.name + (target.property.empty() ? "" : "/" + target.property);
    case ParameterTargetKind::SnapshotIntensity:
        return "the intensity of snapshot '" + target.snapshot + "'";
    default:
        return "";
    }
}

Result<void> checkModuleTargets(const SceneDesc& desc, const SceneRegistry& registry) {
    const auto checks = registry.parameterTargets();
    for (const SceneParameter& p : desc.parameters)
        for (const SceneParameterTarget& t : p.targets) {
            if (t.kind != ParameterTargetKind::Extension) continue;
            for (const auto& [key, check] : checks)
                if (key == t.module)
                    if (auto checked = check(desc, t); !checked) return std::move(checked).error();
        }
    return {};
}

} // namespace segue::scene
