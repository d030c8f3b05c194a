// The 3D parts of a scene file (docs/spatial.md#scene-files):
//   "listeners": [{"position": [0, 1.7, 0], "forward": [0, 0, -1], "up": [0, 1, 0]}]
//   "attenuations": [{"id": "car", "model": "inverse_clamped", "reference_m": 2, "max_m": 80,
//                     "rolloff": 1, "cone": {"inner_deg": 90, "outer_deg": 220, "outer_gain_db": -9,
//                     "outer_lowpass_hz": 3000}, "doppler": 1, "spread": 0.1}]
//   play: "spatial": {"attenuation": "car", "position": [-40, 0, -5], "velocity": [40, 0, 0]}
//   {"time_s": 1, "move": "car", "position": [0, 0, -5]}           (velocity: to the next move)
//   {"time_s": 1, "listener": 0, "position": [0, 0, 0], "forward": [1, 0, 0]}
//   {"time_s": 2, "occlude": "radio", "occlusion": 0.8, "obstruction": 0, "ramp_s": 0.25}
#include "scene/SceneSpatial.h"

#include "nodes/BuiltinNodes.h"
#include "segue/core/scene/SceneReference.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace segue::scene {

namespace {

constexpr double kMaxCoordinateMetres = 1e6;
constexpr double kMaxSpeedMetresPerSecond = 300.0; // below the speed of sound (doppler needs |v| < c)
const std::vector<std::string> kListenerKeys{"position", "velocity", "forward", "up", "enabled"};
const std::vector<std::string> kDescriptionKeys{"model",       "reference_m",       "max_m",  "rolloff",
                                                "cone",        "doppler",           "spread", "occlusion",
                                                "obstruction", "occlusion_response"};
const std::vector<std::string> kConeKeys{"inner_deg", "outer_deg", "outer_gain_db", "outer_lowpass_hz"};
const std::vector<std::string> kResponseKeys{"occluded_gain_db", "occluded_lowpass_hz", "obstructed_gain_db",
                                             "obstructed_lowpass_hz"};

std::vector<std::string> with(std::vector<std::string> keys, const std::vector<std::string>& more) {
    keys.insert(keys.end(), more.begin(), more.end());
    return keys;
}

const std::vector<std::string> kAttenuationKeys = with({"id"}, kDescriptionKeys);
const std::vector<std::string> kSpatialKeys =
    with({"attenuation", "position", "velocity", "direction"}, kDescriptionKeys);
const std::vector<std::string> kModelNames{"none",           "inverse",  "inverse_clamped", "linear",
                                           "linear_clamped", "exponent", "exponent_clamped"};

// [x, y, z] in metres (or metres per second, or a direction of any length).
spatial::Vec3 vec3(const SceneContext& context, const Json& value, const std::string& pointer, double limit,
                   const std::string& unit) {
    if (!value.is_array() || value.size() != 3)
        context.expected(pointer, "[x, y, z] (" + unit + ")", describeJson(value));
    double c[3];
    for (size_t i = 0; i < 3; ++i)
        c[i] = numberValue(context, value[i], pointer + "/" + std::to_string(i), -limit, limit, unit);
    return {c[0], c[1], c[2]};
}

spatial::Vec3 vec3Of(const ObjectView& view, const std::string& key, const spatial::Vec3& fallback,
                     double limit, const std::string& unit) {
    const Json* v = view.find(key);
    return v ? vec3(view.context(), *v, view.child(key), limit, unit) : fallback;
}

double dbToGain(double db) {
    return std::pow(10.0, db / 20.0);
}

// The keys shared by an attenuation preset and a play's "spatial": each one written replaces the value
// in `voice`.
void parseDescription(const ObjectView& view, Voice3D& voice) {
    const SceneContext& context = view.context();
    if (view.has("model")) {
        const int model = view.choice("model", 0, kModelNames);
        spatial::parseDistanceModel(kModelNames[size_t(model)], voice.distanceModel);
    }
    voice.distance.referenceDistance =
        view.number("reference_m", voice.distance.referenceDistance, 1e-6, kMaxCoordinateMetres, "metres");
    voice.distance.maxDistance =
        view.number("max_m", voice.distance.maxDistance, 1e-6, kMaxCoordinateMetres, "metres");
    if (voice.distance.maxDistance < voice.distance.referenceDistance)
        context.expected(view.has("max_m") ? view.child("max_m") : view.child("reference_m"),
                         "max_m >= reference_m (" + nodes::formatNumber(voice.distance.referenceDistance) +
                             ")",
                         nodes::formatNumber(voice.distance.maxDistance));
    voice.distance.rolloff = view.number("rolloff", voice.distance.rolloff, 0.0, 100.0, "");
    if (const Json* cone = view.find("cone")) {
        const ObjectView c(context, *cone, view.child("cone"), kConeKeys, "a cone");
        voice.cone.innerAngleDeg = c.number("inner_deg", voice.cone.innerAngleDeg, 0.0, 360.0, "degrees");
        voice.cone.outerAngleDeg = c.number("outer_deg", voice.cone.outerAngleDeg, 0.0, 360.0, "degrees");
        if (voice.cone.outerAngleDeg < voice.cone.innerAngleDeg)
            context.expected(c.has("outer_deg") ? c.child("outer_deg") : c.child("inner_deg"),
                             "outer_deg >= inner_deg (" + nodes::formatNumber(voice.cone.innerAngleDeg) + ")",
                             nodes::formatNumber(voice.cone.outerAngleDeg));
        if (c.has("outer_gain_db"))
            voice.cone.outerGain = dbToGain(c.number("outer_gain_db", 0.0, -120.0, 0.0, "dB"));
        voice.coneOuterLowpassHz = c.number("outer_lowpass_hz", voice.coneOuterLowpassHz, 0.0, 96000.0, "Hz");
    }
    voice.dopplerFactor = view.number("doppler", voice.dopplerFactor, 0.0, 10.0, "");
    voice.spread = view.number("spread", voice.spread, 0.0, 1.0, "");
    voice.occlusion = view.number("occlusion", voice.occlusion, 0.0, 1.0, "");
    voice.obstruction = view.number("obstruction", voice.obstruction, 0.0, 1.0, "");
    if (const Json* response = view.find("occlusion_response")) {
        const ObjectView r(context, *response, view.child("occlusion_response"), kResponseKeys,
                           "an occlusion response");
        OcclusionResponse& o = voice.occlusionResponse;
        o.occludedGainDb = r.number("occluded_gain_db", o.occludedGainDb, -120.0, 0.0, "dB");
        o.occludedLowpassHz = r.number("occluded_lowpass_hz", o.occludedLowpassHz, 0.0, 96000.0, "Hz");
        o.obstructedGainDb = r.number("obstructed_gain_db", o.obstructedGainDb, -120.0, 0.0, "dB");
        o.obstructedLowpassHz = r.number("obstructed_lowpass_hz", o.obstructedLowpassHz, 0.0, 96000.0, "Hz");
    }
}

// An orientation: forward and up must not be zero or parallel.
void checkOrientation(const ObjectView& view, const spatial::Vec3& forward, const spatial::Vec3& up) {
    if (spatial::length(forward) < 1e-9)
        view.context().expected(view.child("forward"), "a direction that is not zero", "[0, 0, 0]");
    if (spatial::length(up) < 1e-9)
        view.context().expected(view.child("up"), "a direction that is not zero", "[0, 0, 0]");
    const spatial::Vec3 side = spatial::cross(forward, up);
    if (spatial::length(side) < 1e-9 * spatial::length(forward) * spatial::length(up))
        view.context().expected(view.has("up") ? view.child("up") : view.child("forward"),
                                "'forward' and 'up' that are not parallel", "parallel directions");
}

} // namespace

const std::vector<std::string> kMoveEventKeys{"time_s", "frame", "move", "position", "velocity", "direction"};
const std::vector<std::string> kListenerEventKeys{"time_s",   "frame",   "listener", "position",
                                                  "velocity", "forward", "up",       "enabled"};
const std::vector<std::string> kOccludeEventKeys{"time_s",      "frame",  "occlude",    "occlusion",
                                                 "obstruction", "ramp_s", "ramp_frames"};

void parseListeners(const SceneContext& context, const Json& list, SceneDesc& desc) {
    if (list.size() > size_t(kMaxListeners))
        context.expected("/listeners", "at most " + std::to_string(kMaxListeners) + " listeners",
                         std::to_string(list.size()));
    for (size_t i = 0; i < list.size(); ++i) {
        const ObjectView view(context, list[i], "/listeners/" + std::to_string(i), kListenerKeys,
                              "a listener");
        SceneListener l;
        l.position = vec3Of(view, "position", {}, kMaxCoordinateMetres, "metres");
        l.velocity = vec3Of(view, "velocity", {}, kMaxSpeedMetresPerSecond, "metres per second");
        l.forward = vec3Of(view, "forward", l.forward, kMaxCoordinateMetres, "a direction");
        l.up = vec3Of(view, "up", l.up, kMaxCoordinateMetres, "a direction");
        checkOrientation(view, l.forward, l.up);
        l.enabled = view.boolean("enabled", true);
        desc.listeners.push_back(l);
    }
}

void parseAttenuations(const SceneContext& context, const Json& list, SceneDesc& desc) {
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string pointer = "/attenuations/" + std::to_string(i);
        const ObjectView view(context, list[i], pointer, kAttenuationKeys, "an attenuation preset");
        SceneAttenuation a;
        a.id = view.requiredString("id", "a name for the preset");
        a.pointer = pointer;
        for (const SceneAttenuation& other : desc.attenuations)
            if (other.id == a.id)
                failDuplicateName(context, view.child("id"), "attenuation id", a.id, other.pointer + "/id");
        parseDescription(view, a.voice);
        desc.attenuations.push_back(std::move(a));
    }
}

Voice3D parsePlaySpatial(const SceneContext& context, const Json& value, const std::string& pointer,
                         const SceneDesc& desc) {
    const ObjectView view(context, value, pointer, kSpatialKeys, "a 3D description");
    Voice3D voice;
    if (view.has("attenuation")) {
        const std::string id = view.requiredString("attenuation", "the id of a preset in /attenuations");
        std::vector<std::string> ids;
        const SceneAttenuation* preset = nullptr;
        for (const SceneAttenuation& a : desc.attenuations) {
            ids.push_back(a.id);
            if (a.id == id) preset = &a;
        }
        if (!preset)
            context.expected(view.child("attenuation"), "the id of a preset in /attenuations",
                             foundName(id, ids));
        voice = preset->voice;
    }
    voice.position = vec3Of(view, "position", {}, kMaxCoordinateMetres, "metres");
    voice.velocity = vec3Of(view, "velocity", {}, kMaxSpeedMetresPerSecond, "metres per second");
    voice.direction = vec3Of(view, "direction", {}, kMaxCoordinateMetres, "a direction");
    parseDescription(view, voice);
    return voice;
}

void parseMoveEvent(const ObjectView& view, SceneEvent& event, std::string& voicePointer) {
    event.action = SceneAction::MoveEmitter;
    event.voice = view.requiredString("move", "the name of a 3D voice");
    voicePointer = view.child("move");
    if (!view.has("position"))
        view.context().expected(view.child("position"), "[x, y, z] (required key 'position')", "nothing");
    event.spatial.position = vec3Of(view, "position", {}, kMaxCoordinateMetres, "metres");
    event.spatial.velocityGiven = view.has("velocity");
    event.spatial.velocity = vec3Of(view, "velocity", {}, kMaxSpeedMetresPerSecond, "metres per second");
    event.spatial.direction = vec3Of(view, "direction", {}, kMaxCoordinateMetres, "a direction");
}

void parseListenerEvent(const ObjectView& view, SceneEvent& event) {
    event.action = SceneAction::SetListener;
    const Json* index = view.find("listener");
    event.spatial.listener =
        int(integerValue(view.context(), *index, view.child("listener"), 0, kMaxListeners - 1));
    event.spatial.position = vec3Of(view, "position", {}, kMaxCoordinateMetres, "metres");
    event.spatial.velocity = vec3Of(view, "velocity", {}, kMaxSpeedMetresPerSecond, "metres per second");
    event.spatial.forward =
        vec3Of(view, "forward", event.spatial.forward, kMaxCoordinateMetres, "a direction");
    event.spatial.up = vec3Of(view, "up", event.spatial.up, kMaxCoordinateMetres, "a direction");
    checkOrientation(view, event.spatial.forward, event.spatial.up);
    event.spatial.enabled = view.boolean("enabled", true);
}

void parseOccludeEvent(const ObjectView& view, SceneEvent& event, std::string& voicePointer, int rate) {
    event.action = SceneAction::SetOcclusion;
    event.voice = view.requiredString("occlude", "the name of a 3D voice");
    voicePointer = view.child("occlude");
    event.spatial.occlusion = view.number("occlusion", 0.0, 0.0, 1.0, "");
    event.spatial.obstruction = view.number("obstruction", 0.0, 0.0, 1.0, "");
    const Json* seconds = view.find("ramp_s");
    const Json* frames = view.find("ramp_frames");
    if (seconds && frames)
        view.context().fail(view.child("ramp_frames"),
                            "expected only one of 'ramp_s' and 'ramp_frames', found both");
    if (seconds)
        event.rampFrames = int64_t(std::llround(
            numberValue(view.context(), *seconds, view.child("ramp_s"), 0.0, 3600.0, "seconds") * rate));
    if (frames)
        event.rampFrames =
            integerValue(view.context(), *frames, view.child("ramp_frames"), 0, int64_t(3600) * rate);
}

void completeSpatialEvents(const SceneContext& context, SceneDesc& desc, int rate) {
    // The 3D voices by name (a later play of the same name replaces the earlier one from its frame on).
    std::map<std::string, size_t> playOf;
    std::map<std::string, size_t> lastMoveOf; // the voice's latest move (or play) waiting for a velocity
    const auto velocityTo = [&](const SceneEvent& from, const spatial::Vec3& fromPosition,
                                const SceneEvent& to) {
        const double seconds = double(to.frame - from.frame) / double(rate);
        if (seconds <= 0.0) return spatial::Vec3{};
        const spatial::Vec3 v = (to.spatial.position - fromPosition) * (1.0 / seconds);
        if (spatial::length(v) > kMaxSpeedMetresPerSecond)
            context.expected(to.pointer + "/position",
                             "a position the voice can reach at most " +
                                 nodes::formatNumber(kMaxSpeedMetresPerSecond) + " m/s from its last one",
                             nodes::formatNumber(spatial::length(v)) + " m/s");
        return v;
    };
    for (size_t i = 0; i < desc.events.size(); ++i) {
        SceneEvent& e = desc.events[i];
        if (e.action == SceneAction::Play && !e.voice.empty()) {
            playOf[e.voice] = i;
            lastMoveOf.erase(e.voice);
            if (e.play.spatial && !e.spatial.velocityGiven) lastMoveOf[e.voice] = i;
            continue;
        }
        if (e.action != SceneAction::MoveEmitter && e.action != SceneAction::SetOcclusion) continue;
        const auto play = playOf.find(e.voice);
        if (play != playOf.end() && !desc.events[play->second].play.spatial)
            context.expected(e.pointer + (e.action == SceneAction::MoveEmitter ? "/move" : "/occlude"),
                             "the name of a 3D voice (a play with \"spatial\")",
                             "\"" + e.voice + "\", played at " + desc.events[play->second].pointer +
                                 " without \"spatial\"");
        if (e.action != SceneAction::MoveEmitter) continue;
        if (const auto waiting = lastMoveOf.find(e.voice); waiting != lastMoveOf.end()) {
            SceneEvent& from = desc.events[waiting->second];
            if (from.action == SceneAction::Play)
                from.play.spatial->velocity = velocityTo(from, from.play.spatial->position, e);
            else
                from.spatial.velocity = velocityTo(from, from.spatial.position, e);
            lastMoveOf.erase(waiting);
        }
        if (!e.spatial.velocityGiven) lastMoveOf[e.voice] = i;
    }
}

} // namespace segue::scene
