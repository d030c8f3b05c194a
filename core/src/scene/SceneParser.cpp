// parseScene: JSON text -> a validated SceneDesc (format: docs/scene-format.md); the file and its JSON
// are read by SceneText.cpp.
//
// The walk is strict: every object lists its keys, every value is type- and range-checked, every
// reference (sound, bus, parent, send target, voice, insert, parameter) is resolved before the scene is
// returned. The first problem found ends the walk with "<file>: <pointer>: expected ..., found ...".
//
// Threads: [control].

#include "nodes/BuiltinNodes.h"
#include "scene/SceneDucking.h"
#include "scene/SceneParameterTargets.h"
#include "scene/SceneParameters.h"
#include "scene/SceneSpatial.h"
#include "scene/SceneText.h"
#include "segue/core/MessageText.h"
#include "segue/core/Scene.h"
#include "segue/core/scene/SceneJson.h"
#include "segue/core/scene/SceneReference.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <tuple>

namespace segue {

namespace {

using scene::describeJson;
using scene::joinNames;
using scene::Json;
using scene::ObjectView;
using scene::SceneContext;
using scene::SceneFailure;

constexpr int kMinSampleRate = 8000;
constexpr int kMaxSampleRate = 192000;
constexpr double kMinGainDb = -144.0;
constexpr double kMaxGainDb = 24.0;
constexpr double kMaxPitchSemitones = 48.0;
constexpr double kMinPitchRatio = 1.0 / 16.0;
constexpr double kMaxPitchRatio = 16.0;
constexpr int64_t kMaxFrame = int64_t{1} << 53; // beyond this a frame count stops being exact in a double
constexpr int kMaxInsertsPerBus = 16;           // the Engine's limit (Engine::setInserts)

const std::vector<std::string> kInterpolationNames{"linear", "cubic", "sinc"};
// spatial::Layout's names, in its order (SpeakerLayout.h owns them).
const std::vector<std::string> kLayoutNames = [] {
    std::vector<std::string> names;
    for (const auto layout : {spatial::Layout::Mono, spatial::Layout::Stereo, spatial::Layout::Quad,
                              spatial::Layout::Surround51, spatial::Layout::Surround71})
        names.push_back(spatial::toString(layout));
    return names;
}();
const std::vector<std::string> kStreamNames{"auto", "memory", "stream"};
const std::vector<std::string> kCurveNames{"linear", "equal_power", "s_curve", "exponential"};
const std::vector<std::string> kTapNames{"post", "pre"};
const std::vector<std::string> kSetNames{"gain_db",  "pan",   "pitch_semitones", "bus_gain_db",
                                         "bus_mute", "param", "parameter"};

// "channels" and "layout" (docs/scene-format.md): the layout sets the channel count; "channels" alone is 1
// or 2 (mono or stereo), and with a layout it must agree with it.
void parseOutputLayout(const SceneContext& context, const ObjectView& top, SceneDesc& desc) {
    const bool hasChannels = top.has("channels");
    const int64_t channels = top.integer("channels", 2, 1, spatial::kMaxSpeakers);
    if (!top.has("layout")) {
        if (channels > 2)
            context.expected("/channels",
                             "1 or 2 without a \"layout\" (" + std::to_string(channels) +
                                 " channels need one: \"quad\" 4, \"5.1\" 6, \"7.1\" 8)",
                             "integer " + std::to_string(channels));
        desc.outputChannels = int(channels);
        return;
    }
    // "binaural": a stereo output whose 3D voices are rendered for headphones (EngineConfig::hrtf).
    std::vector<std::string> layoutNames = kLayoutNames;
    layoutNames.push_back("binaural");
    const int chosen = top.choice("layout", 1, layoutNames);
    desc.binaural = chosen == int(kLayoutNames.size());
    const auto layout = desc.binaural ? spatial::Layout::Stereo : spatial::Layout(chosen);
    const int layoutChannels = spatial::speakerLayout(layout).channels;
    if (hasChannels && channels != layoutChannels)
        context.expected("/channels",
                         std::to_string(layoutChannels) + " (the channels of /layout \"" +
                             (desc.binaural ? std::string("binaural") : spatial::toString(layout)) +
                             "\"), or no \"channels\"",
                         "integer " + std::to_string(channels));
    desc.outputChannels = layoutChannels;
    desc.outputLayout = layout;
}

// "hrtf": the SOFA file of a binaural render, relative to the scene's folder; the default is Debian's MIT
// KEMAR. Kept for any scene (segue render --layout binaural renders a scene binaurally); loadSceneHrtf
// reads it.
void parseHrtfPath(const SceneContext& context, const ObjectView& top, const std::string& scenePath,
                   SceneDesc& desc) {
    namespace fs = std::filesystem;
    if (!top.has("hrtf")) {
        desc.hrtfPath = kDefaultHrtfPath;
        return;
    }
    const std::string what = "a path to a SOFA file (AES69 HRIRs), relative to the scene's folder";
    const std::string file = top.requiredString("hrtf", what);
    if (file.empty() || file.find('\0') != std::string::npos || file.back() == '/')
        context.expected("/hrtf", what, describeJson(Json(file)));
    const fs::path relative(file);
    const fs::path base = fs::path(scenePath).parent_path();
    desc.hrtfPath =
        (relative.is_absolute() || base.empty() ? relative : base / relative).lexically_normal().string();
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
}

const std::vector<std::string> kTimeKeys{"time_s", "frame"};
const std::vector<std::string> kPlayKeys = concat(
    kTimeKeys, {"play", "bus", "voice", "gain_db", "pan", "pitch_semitones", "pitch_ratio", "loop",
                "loop_start", "loop_end", "offset", "fade_in", "priority", "interpolation", "spatial"});
const std::vector<std::string> kStopKeys = concat(kTimeKeys, {"stop", "fade_out"});
const std::vector<std::string> kSetVoiceKeys =
    concat(kTimeKeys, {"set", "voice", "value", "ramp_s", "ramp_frames"});
const std::vector<std::string> kSetBusGainKeys =
    concat(kTimeKeys, {"set", "bus", "value", "ramp_s", "ramp_frames"});
const std::vector<std::string> kSetBusMuteKeys = concat(kTimeKeys, {"set", "bus", "value"});
const std::vector<std::string> kSetParamKeys =
    concat(kTimeKeys, {"set", "bus", "insert", "param", "value", "ramp_s", "ramp_frames", "curve"});
const std::vector<std::string> kSetParameterKeys = concat(kTimeKeys, {"set", "parameter", "voice", "value"});
const std::vector<std::string> kSnapshotEventKeys = concat(kTimeKeys, {"snapshot", "action"});
const std::vector<std::string> kSnapshotActions{"start", "stop"};
const std::vector<std::string> kMidiKeys = concat(kTimeKeys, {"midi", "bus", "insert"});
const std::vector<std::string> kNoteKeys =
    concat(kTimeKeys, {"note", "velocity", "length_s", "length_frames", "channel", "bus", "insert"});
const std::vector<std::string> kParamCurveNames{"linear", "exponential", "s_curve"};

std::vector<std::string> allEventKeys() {
    std::vector<std::string> all;
    for (const auto* list : {&kPlayKeys, &kStopKeys, &kSetVoiceKeys, &kSetBusGainKeys, &kSetParamKeys,
                             &kSetParameterKeys, &kSnapshotEventKeys, &kMidiKeys, &kNoteKeys,
                             &scene::kMoveEventKeys, &scene::kListenerEventKeys, &scene::kOccludeEventKeys})
        for (const std::string& k : *list)
            if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
    return all;
}

// A string value as messages show it after "found": string "kick".
std::string jsonQuoted(const std::string& text) {
    return "string " + quotedText(text);
}

std::string didYouMean(const std::string& name, const std::vector<std::string>& candidates) {
    const std::string s = scene::closestName(name, candidates);
    return s.empty() ? "" : " (did you mean '" + s + "'?)";
}

// ---- values ---------------------------------------------------------------------------------------------

int64_t secondsToFrames(const SceneContext& context, const Json& value, const std::string& pointer,
                        int rate) {
    const std::string what = "number >= 0 (seconds)";
    if (!value.is_number()) context.expected(pointer, what, describeJson(value));
    const double seconds = value.get<double>();
    if (!(seconds >= 0.0)) context.expected(pointer, what, describeJson(value));
    const double frames = std::round(seconds * double(rate));
    if (!(frames <= double(kMaxFrame)))
        context.expected(pointer, "number of seconds below " + nodes::formatNumber(double(kMaxFrame) / rate),
                         describeJson(value));
    return int64_t(frames);
}

// Exactly one of `secondsKey` (converted at `rate`) and `framesKey`; `required` false returns -1 when
// neither.
int64_t framesOf(const ObjectView& object, const std::string& secondsKey, const std::string& framesKey,
                 int rate, bool required, const std::string& what) {
    const Json* seconds = object.find(secondsKey);
    const Json* frames = object.find(framesKey);
    if (seconds && frames)
        object.context().fail(object.child(framesKey), "expected only one of '" + secondsKey + "' and '" +
                                                           framesKey + "', found both");
    if (seconds) return secondsToFrames(object.context(), *seconds, object.child(secondsKey), rate);
    if (frames) return scene::integerValue(object.context(), *frames, object.child(framesKey), 0, kMaxFrame);
    if (required)
        object.context().expected(object.child(secondsKey),
                                  what + " (key '" + secondsKey + "' in seconds or '" + framesKey + "')",
                                  "neither");
    return -1;
}

Fade parseFade(const SceneContext& context, const Json& value, const std::string& pointer, int rate) {
    const ObjectView fade(context, value, pointer, {"seconds", "frames", "curve"}, "a fade");
    Fade out;
    out.frames = framesOf(fade, "seconds", "frames", rate, true, "a fade length");
    out.curve = FadeCurve(fade.choice("curve", 0, kCurveNames));
    return out;
}

// ---- sounds ---------------------------------------------------------------------------------------------

std::string resolveSoundPath(const ObjectView& sound, const std::string& file, const std::string& scenePath) {
    namespace fs = std::filesystem;
    const std::string pointer = sound.child("file");
    const std::string what = "a path to an audio file, relative to the scene's folder";
    if (file.find("://") != std::string::npos)
        sound.context().expected(pointer, what, describeJson(Json(file)) + " (a URL)");
    if (file.find('\0') != std::string::npos)
        sound.context().expected(pointer, what, "a string with a NUL character");
    const fs::path relative(file);
    const std::string name = relative.filename().string();
    if (file.back() == '/' || file.back() == '\\' || name.empty() || name == "." || name == "..")
        sound.context().expected(pointer, what, describeJson(Json(file)) + " (a folder)");
    if (relative.is_absolute()) return relative.lexically_normal().string();
    const fs::path base = fs::path(scenePath).parent_path();
    return (base.empty() ? relative : (base / relative)).lexically_normal().string();
}

// ---- buses ----------------------------------------------------------------------------------------------

struct BusPointers {
    std::string bus;
    std::string parent;
    std::vector<std::string> sendTargets;
};

std::vector<SceneInsert> parseInserts(const ObjectView& owner, const SceneRegistry& registry) {
    std::vector<SceneInsert> inserts;
    const Json* list = owner.array("inserts", "a list of inserts");
    if (!list) return inserts;
    const SceneContext& context = owner.context();
    if (list->size() > size_t(kMaxInsertsPerBus))
        context.expected(owner.child("inserts"), "at most 16 inserts per bus", describeJson(*list));
    for (size_t i = 0; i < list->size(); ++i) {
        const std::string pointer = owner.child("inserts") + "/" + std::to_string(i);
        const Json& raw = (*list)[i];
        if (raw.is_object()) {
            const auto type = raw.find("type");
            if (type != raw.end() && type->is_string() &&
                registry.findNodeFactory(type->get<std::string>())) {
                // A module's node type: its factory checks the rest when the scene is applied.
                SceneInsert insert;
                insert.type = type->get<std::string>();
                insert.json = raw.dump();
                if (const auto sidechain = raw.find("sidechain"); sidechain != raw.end()) {
                    // The bus it names is checked with the ducking rules (SceneDucking.cpp); whether the
                    // node takes a sidechain, when it is created (applyScene).
                    insert.sidechainPointer = pointer + "/sidechain";
                    if (!sidechain->is_string())
                        context.expected(insert.sidechainPointer, "the id of a bus (a string)",
                                         describeJson(*sidechain));
                    insert.sidechain = sidechain->get<std::string>();
                }
                inserts.push_back(std::move(insert));
                continue;
            }
        }
        const ObjectView item(context, raw, pointer, {"type", "params", "sidechain"}, "an insert");
        SceneInsert insert;
        insert.type = item.requiredString("type", "a node type");
        if (const Json* sidechain = item.find("sidechain"))
            context.expected(item.child("sidechain"),
                             "no 'sidechain' on a '" + insert.type + "' insert (it has no sidechain input)",
                             describeJson(*sidechain));
        insert.json = raw.dump();
        std::vector<std::string> types = nodes::builtinNodeTypes();
        for (const std::string& t : registry.nodeTypes())
            types.push_back(t);
        if (std::find(types.begin(), types.end(), insert.type) == types.end())
            context.fail(item.child("type"), "unknown node type '" + insert.type + "'; expected one of " +
                                                 joinNames(types) + didYouMean(insert.type, types));
        if (const Json* params = item.find("params")) {
            std::vector<std::string> names;
            for (const nodes::BuiltinParameter& p : nodes::builtinParameters(insert.type))
                names.push_back(p.info.name);
            const ObjectView paramView(context, *params, item.child("params"), names,
                                       "parameters of '" + insert.type + "'");
            for (const auto& entry : params->items()) {
                const std::string paramPointer = paramView.child(entry.key());
                if (!entry.value().is_number())
                    context.expected(paramPointer, "number", describeJson(entry.value()));
                const double value = entry.value().get<double>();
                Result<uint32_t> checked =
                    nodes::checkBuiltinParameter(insert.type, entry.key(), value, pointer);
                if (!checked)
                    throw SceneFailure{
                        makeError(ErrorCode::SceneSchema, context.file() + ": " + checked.error().message)};
                insert.params[entry.key()] = value;
            }
        }
        inserts.push_back(std::move(insert));
    }
    return inserts;
}

SceneBus parseBus(const ObjectView& bus, BusPointers& pointers, const SceneRegistry& registry) {
    SceneBus out;
    out.id = bus.requiredString("id", "a bus id");
    if (out.id == "master")
        bus.context().expected(bus.child("id"),
                               "a bus id other than the reserved \"master\" (set it in /master)",
                               "string \"master\"");
    out.parent = bus.string("parent", "master", "a parent bus id");
    out.gainDb = bus.number("gain_db", 0.0, kMinGainDb, kMaxGainDb, "dB");
    out.muted = bus.boolean("muted", false);
    out.soloed = bus.boolean("solo", false);
    pointers.bus = bus.pointer();
    pointers.parent = bus.child("parent");
    if (const Json* sends = bus.array("sends", "a list of sends")) {
        for (size_t i = 0; i < sends->size(); ++i) {
            const std::string pointer = bus.child("sends") + "/" + std::to_string(i);
            const ObjectView send(bus.context(), (*sends)[i], pointer, {"to", "gain_db", "tap"}, "a send");
            SceneSend s;
            s.to = send.requiredString("to", "the id of the bus to send to");
            s.gainDb = send.number("gain_db", 0.0, kMinGainDb, kMaxGainDb, "dB");
            s.tap = send.choice("tap", 0, kTapNames) == 0 ? SendTap::PostFader : SendTap::PreFader;
            for (size_t j = 0; j < out.sends.size(); ++j)
                if (out.sends[j].to == s.to)
                    bus.context().expected(send.child("to"), "one send per target bus",
                                           jsonQuoted(s.to) + " again (first at " + pointers.sendTargets[j] +
                                               ")");
            out.sends.push_back(std::move(s));
            pointers.sendTargets.push_back(send.child("to"));
        }
    }
    out.inserts = parseInserts(bus, registry);
    return out;
}

// Checks parents and send targets and that routing (parents and sends together) has no cycle.
void checkRouting(const SceneContext& context, const std::vector<SceneBus>& buses,
                  const std::vector<BusPointers>& pointers) {
    std::vector<std::string> ids{"master"};
    for (size_t i = 0; i < pointers.size(); ++i)
        ids.push_back(buses[i].id);
    const auto indexOf = [&](const std::string& id) -> int {
        for (size_t i = 0; i < pointers.size(); ++i)
            if (buses[i].id == id) return int(i);
        return -1; // master (or unknown)
    };
    const auto known = [&](const std::string& id) { return id == "master" || indexOf(id) >= 0; };

    for (size_t i = 0; i < pointers.size(); ++i) {
        const SceneBus& bus = buses[i];
        if (!known(bus.parent))
            context.expected(pointers[i].parent, "the id of a bus in /buses or \"master\"",
                             scene::foundName(bus.parent, ids));
        for (size_t j = 0; j < bus.sends.size(); ++j) {
            const std::string& to = bus.sends[j].to;
            if (!known(to))
                context.expected(pointers[i].sendTargets[j], "the id of a bus in /buses or \"master\"",
                                 scene::foundName(to, ids));
            if (to == bus.id)
                context.expected(pointers[i].sendTargets[j], "another bus than the sender",
                                 jsonQuoted(to) + " (a bus cannot send to itself)");
        }
    }
    // Parent cycles: walk up from each bus; the first bus in file order that lies on a cycle is named.
    for (size_t i = 0; i < pointers.size(); ++i) {
        std::string path = buses[i].id;
        int at = int(i);
        for (size_t steps = 0; steps <= pointers.size(); ++steps) {
            const int parent = indexOf(buses[size_t(at)].parent);
            if (parent < 0) break;
            path += " -> " + buses[size_t(parent)].id;
            if (parent == int(i))
                context.expected(pointers[i].parent,
                                 "a parent that does not lead back to '" + buses[i].id + "'",
                                 "the cycle " + path);
            at = parent;
        }
    }
    // Routing cycles through sends: depth-first search over parent and send edges in file order.
    enum class Mark { None, Active, Done };
    std::vector<Mark> marks(pointers.size(), Mark::None);
    std::vector<int> stack;
    const auto visit = [&](auto& self, int bus) -> void {
        marks[size_t(bus)] = Mark::Active;
        stack.push_back(bus);
        std::vector<std::pair<std::string, const std::string*>> edges;
        edges.push_back({buses[size_t(bus)].parent, &pointers[size_t(bus)].parent});
        for (size_t j = 0; j < buses[size_t(bus)].sends.size(); ++j)
            edges.push_back({buses[size_t(bus)].sends[j].to, &pointers[size_t(bus)].sendTargets[j]});
        for (const auto& [target, pointer] : edges) {
            const int next = indexOf(target);
            if (next < 0) continue;
            if (marks[size_t(next)] == Mark::Active) {
                std::string path;
                const auto from = std::find(stack.begin(), stack.end(), next);
                for (auto it = from; it != stack.end(); ++it)
                    path += buses[size_t(*it)].id + " -> ";
                context.expected(*pointer, "routing without a cycle",
                                 "the cycle " + path + buses[size_t(next)].id);
            }
            if (marks[size_t(next)] == Mark::None) self(self, next);
        }
        stack.pop_back();
        marks[size_t(bus)] = Mark::Done;
    };
    for (size_t i = 0; i < pointers.size(); ++i)
        if (marks[i] == Mark::None) visit(visit, int(i));
}

// ---- events ---------------------------------------------------------------------------------------------

struct EventSource {
    std::string voicePointer; // where the voice name was written (stop / set events)
};

class EventParser {
public:
    EventParser(const SceneContext& context, const SceneDesc& desc, int rate, const SceneRegistry& registry)
        : m_context(context), m_desc(desc), m_registry(registry), m_rate(rate) {
        m_busIds.push_back("master");
        for (const SceneBus& b : desc.buses)
            if (b.id != "master") m_busIds.push_back(b.id);
        for (const SceneSound& s : desc.sounds)
            m_soundIds.push_back(s.id);
    }

    SceneEvent parse(const Json& value, const std::string& pointer, std::string& voicePointer) {
        if (!value.is_object()) m_context.expected(pointer, "an event (object)", describeJson(value));
        const char* kinds[] = {"play", "stop", "set",      "snapshot", "midi",
                               "note", "move", "listener", "occlude"};
        const std::string kindList =
            "'play', 'stop', 'set', 'snapshot', 'midi', 'note', 'move', 'listener', 'occlude'";
        std::vector<std::string> present;
        for (const char* k : kinds)
            if (value.contains(k)) present.push_back(k);
        if (present.empty()) {
            const ObjectView any(m_context, value, pointer, allEventKeys(), "an event");
            m_context.expected(pointer, "an event with one of the keys " + kindList, "none of them");
        }
        if (present.size() > 1)
            m_context.expected(pointer, "exactly one of the keys " + kindList,
                               "both '" + present[0] + "' and '" + present[1] + "'");
        SceneEvent event;
        event.pointer = pointer;
        if (present[0] == "play") {
            const ObjectView view(m_context, value, pointer, kPlayKeys, "a play event");
            event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
            parsePlay(view, event);
        } else if (present[0] == "stop") {
            const ObjectView view(m_context, value, pointer, kStopKeys, "a stop event");
            event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
            event.action = SceneAction::Stop;
            event.voice = view.requiredString("stop", "the name of the voice to stop");
            voicePointer = view.child("stop");
            if (const Json* fade = view.find("fade_out"))
                event.fade = parseFade(m_context, *fade, view.child("fade_out"), m_rate);
        } else if (present[0] == "move" || present[0] == "listener" || present[0] == "occlude") {
            const std::vector<std::string>& keys = present[0] == "move"       ? scene::kMoveEventKeys
                                                   : present[0] == "listener" ? scene::kListenerEventKeys
                                                                              : scene::kOccludeEventKeys;
            const ObjectView view(m_context, value, pointer, keys, "a " + present[0] + " event");
            event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
            if (present[0] == "move")
                scene::parseMoveEvent(view, event, voicePointer);
            else if (present[0] == "listener")
                scene::parseListenerEvent(view, event);
            else
                scene::parseOccludeEvent(view, event, voicePointer, m_rate);
        } else if (present[0] == "snapshot") {
            const ObjectView view(m_context, value, pointer, kSnapshotEventKeys, "a snapshot event");
            event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
            event.param = view.requiredString("snapshot", "the id of a snapshot in /snapshots");
            std::vector<std::string> ids;
            for (const SceneSnapshot& s : m_desc.snapshots)
                ids.push_back(s.id);
            if (std::find(ids.begin(), ids.end(), event.param) == ids.end())
                m_context.expected(view.child("snapshot"), "the id of a snapshot in /snapshots",
                                   scene::foundName(event.param, ids));
            if (!view.has("action"))
                m_context.expected(view.child("action"), "\"start\" or \"stop\" (required key 'action')",
                                   "nothing");
            event.action = view.choice("action", 0, kSnapshotActions) == 0 ? SceneAction::StartSnapshot
                                                                           : SceneAction::StopSnapshot;
        } else if (present[0] == "midi") {
            const ObjectView view(m_context, value, pointer, kMidiKeys, "a midi event");
            event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
            event.action = SceneAction::Midi;
            event.bus = busReference(view, "bus", true);
            event.insert = insertIndex(view, event.bus);
            parseMidiBytes(view, event);
        } else if (present[0] == "note") {
            const ObjectView view(m_context, value, pointer, kNoteKeys, "a note event");
            event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
            event.action = SceneAction::Midi;
            event.bus = busReference(view, "bus", true);
            event.insert = insertIndex(view, event.bus);
            const Json* noteValue = view.find("note");
            const int note = int(scene::integerValue(m_context, *noteValue, view.child("note"), 0, 127));
            const int velocity = int(view.integer("velocity", 100, 1, 127));
            const int channel = int(view.integer("channel", 0, 0, 15));
            const int64_t length =
                framesOf(view, "length_s", "length_frames", m_rate, true, "the note's length");
            if (length < 1)
                m_context.expected(view.has("length_s") ? view.child("length_s")
                                                        : view.child("length_frames"),
                                   "a note length of at least one frame", "0 frames");
            event.midi[0] = uint8_t(0x90 | channel);
            event.midi[1] = uint8_t(note);
            event.midi[2] = uint8_t(velocity);
            SceneEvent off = event;
            off.frame = event.frame + length;
            off.midi[0] = uint8_t(0x80 | channel);
            off.midi[2] = 0;
            m_noteOff = off;
        } else {
            const Json& set = value["set"];
            const std::string setPointer = pointer + "/set";
            if (!set.is_string() ||
                std::find(kSetNames.begin(), kSetNames.end(), set.get<std::string>()) == kSetNames.end())
                m_context.expected(setPointer, "one of " + joinNames(kSetNames), describeJson(set));
            parseSet(value, pointer, set.get<std::string>(), event, voicePointer);
        }
        return event;
    }

private:
    std::string busReference(const ObjectView& view, const std::string& key, bool required) const {
        const std::string id =
            required ? view.requiredString(key, "a bus id") : view.string(key, "master", "a bus id");
        if (std::find(m_busIds.begin(), m_busIds.end(), id) == m_busIds.end())
            m_context.expected(view.child(key), "the id of a bus in /buses or \"master\"",
                               scene::foundName(id, m_busIds));
        return id;
    }

    // The `insert` index of an event that targets an insert of `busId`.
    int insertIndex(const ObjectView& view, const std::string& busId) const {
        const SceneBus* bus = nullptr;
        for (const SceneBus& b : m_desc.buses)
            if (b.id == busId) bus = &b;
        const size_t insertCount = bus ? bus->inserts.size() : 0;
        const Json* insert = view.find("insert");
        if (!insert)
            m_context.expected(view.child("insert"), "an insert index (required key 'insert')", "nothing");
        if (insertCount == 0)
            m_context.expected(view.child("insert"), "the index of an insert of bus '" + busId + "'",
                               describeJson(*insert) + " (the bus has no inserts)");
        return int(
            scene::integerValue(m_context, *insert, view.child("insert"), 0, int64_t(insertCount) - 1));
    }

    // "midi": [status, data1, data2]: one MIDI 1.0 channel voice message.
    void parseMidiBytes(const ObjectView& view, SceneEvent& event) const {
        const Json& bytes = *view.find("midi");
        const std::string pointer = view.child("midi");
        const std::string what = "a MIDI 1.0 channel message [status 128..239, data 0..127 ...]";
        if (!bytes.is_array() || bytes.empty() || bytes.size() > 3)
            m_context.expected(pointer, what, describeJson(bytes));
        const int status = int(scene::integerValue(m_context, bytes[0], pointer + "/0", 0x80, 0xEF));
        const size_t needed = ((status & 0xF0) == 0xC0 || (status & 0xF0) == 0xD0) ? 2 : 3;
        if (bytes.size() != needed)
            m_context.expected(pointer,
                               std::to_string(needed) + " bytes for status " + std::to_string(status),
                               describeJson(bytes));
        event.midi[0] = uint8_t(status);
        for (size_t i = 1; i < needed; ++i)
            event.midi[i] =
                uint8_t(scene::integerValue(m_context, bytes[i], pointer + "/" + std::to_string(i), 0, 127));
    }

    void parsePlay(const ObjectView& view, SceneEvent& event) const {
        event.action = SceneAction::Play;
        event.sound = view.requiredString("play", "the id of a sound in /sounds");
        if (std::find(m_soundIds.begin(), m_soundIds.end(), event.sound) == m_soundIds.end())
            m_context.expected(view.child("play"), "the id of a sound in /sounds",
                               scene::foundName(event.sound, m_soundIds));
        event.bus = busReference(view, "bus", false);
        event.voice = view.string("voice", "", "a voice name");
        PlayParams& p = event.play;
        p.gainDb = view.number("gain_db", 0.0, kMinGainDb, kMaxGainDb, "dB");
        p.pan = view.number("pan", 0.0, -1.0, 1.0, "");
        p.pitchSemitones =
            view.number("pitch_semitones", 0.0, -kMaxPitchSemitones, kMaxPitchSemitones, "semitones");
        p.pitchRatio = view.number("pitch_ratio", 1.0, kMinPitchRatio, kMaxPitchRatio, "");
        p.loop = view.boolean("loop", false) ? LoopMode::Loop : LoopMode::Once;
        p.loopStartFrame = view.integer("loop_start", 0, 0, kMaxFrame);
        p.loopEndFrame = view.integer("loop_end", -1, 1, kMaxFrame);
        if (p.loopEndFrame >= 0 && p.loopEndFrame <= p.loopStartFrame)
            m_context.expected(view.child("loop_end"),
                               "a source frame after loop_start (" + std::to_string(p.loopStartFrame) + ")",
                               "integer " + std::to_string(p.loopEndFrame));
        p.offsetFrames = view.integer("offset", 0, 0, kMaxFrame);
        if (const Json* fade = view.find("fade_in"))
            p.fadeIn = parseFade(m_context, *fade, view.child("fade_in"), m_rate);
        p.priority = int(
            view.integer("priority", 0, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
        if (view.has("interpolation"))
            p.interpolation = InterpolationTier(view.choice("interpolation", 0, kInterpolationNames));
        p.startFrame = event.frame;
        if (const Json* spatial = view.find("spatial")) {
            p.spatial = scene::parsePlaySpatial(m_context, *spatial, view.child("spatial"), m_desc);
            event.spatial.velocityGiven = spatial->contains("velocity");
        }
    }

    const Json& requiredValue(const ObjectView& view, const std::string& what) const {
        const Json* v = view.find("value");
        if (!v) m_context.expected(view.child("value"), what + " (required key 'value')", "nothing");
        return *v;
    }

    void parseSet(const Json& value, const std::string& pointer, const std::string& kind, SceneEvent& event,
                  std::string& voicePointer) const {
        if (kind == "parameter") return parseSetParameter(value, pointer, event, voicePointer);
        const bool voiceSet = kind == "gain_db" || kind == "pan" || kind == "pitch_semitones";
        const std::vector<std::string>& keys = voiceSet                ? kSetVoiceKeys
                                               : kind == "bus_gain_db" ? kSetBusGainKeys
                                               : kind == "bus_mute"    ? kSetBusMuteKeys
                                                                       : kSetParamKeys;
        const ObjectView view(m_context, value, pointer, keys, "a set event");
        event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
        if (voiceSet) {
            event.voice = view.requiredString("voice", "the name of a voice");
            voicePointer = view.child("voice");
        } else {
            event.bus = busReference(view, "bus", true);
        }
        if (kind == "gain_db" || kind == "bus_gain_db") {
            event.action = kind == "gain_db" ? SceneAction::SetGain : SceneAction::SetBusGain;
            event.value = scene::numberValue(m_context, requiredValue(view, "a gain"), view.child("value"),
                                             kMinGainDb, kMaxGainDb, "dB");
        } else if (kind == "pan") {
            event.action = SceneAction::SetPan;
            event.value = scene::numberValue(m_context, requiredValue(view, "a pan"), view.child("value"),
                                             -1.0, 1.0, "");
        } else if (kind == "pitch_semitones") {
            event.action = SceneAction::SetPitch;
            event.value = scene::numberValue(m_context, requiredValue(view, "a pitch"), view.child("value"),
                                             -kMaxPitchSemitones, kMaxPitchSemitones, "semitones");
        } else if (kind == "bus_mute") {
            event.action = SceneAction::SetBusMute;
            const Json& v = requiredValue(view, "boolean");
            if (!v.is_boolean()) m_context.expected(view.child("value"), "boolean", describeJson(v));
            event.value = v.get<bool>() ? 1.0 : 0.0;
        } else {
            event.action = SceneAction::SetParam;
            parseSetParam(view, event);
        }
        if (kind != "bus_mute") event.rampFrames = framesOf(view, "ramp_s", "ramp_frames", m_rate, false, "");
        if (kind == "param") {
            if (event.rampFrames == 0) event.rampFrames = -1; // a ramp of no length is a step
            event.curve = ParamCurve(view.choice("curve", 0, kParamCurveNames));
            if (view.has("curve") && event.rampFrames < 0)
                m_context.expected(view.child("curve"), "a curve only with 'ramp_s' or 'ramp_frames'",
                                   "a curve without a ramp");
        }
    }

    void parseSetParameter(const Json& value, const std::string& pointer, SceneEvent& event,
                           std::string& voicePointer) const {
        const ObjectView view(m_context, value, pointer, kSetParameterKeys, "a set event");
        event.frame = framesOf(view, "time_s", "frame", m_rate, true, "the event's time");
        event.action = SceneAction::SetParameter;
        event.param = view.requiredString("parameter", "the id of a parameter in /parameters");
        std::vector<std::string> ids;
        const SceneParameter* found = nullptr;
        for (const SceneParameter& p : m_desc.parameters) {
            ids.push_back(p.id);
            if (p.id == event.param) found = &p;
        }
        if (!found)
            m_context.expected(view.child("parameter"), "the id of a parameter in /parameters",
                               scene::foundName(event.param, ids));
        // A voice parameter is set on a voice a play names (checked with the other voice names).
        const bool perVoice = found->scope == ParameterScope::Voice;
        if (perVoice != view.has("voice"))
            m_context.expected(view.child("voice"),
                               perVoice
                                   ? "the name of a voice ('" + event.param + "' has \"scope\": \"voice\")"
                                   : "no 'voice' ('" + event.param + "' is a global parameter)",
                               perVoice ? "nothing" : describeJson(*view.find("voice")));
        if (perVoice) {
            event.voice = view.requiredString("voice", "the name of a voice");
            voicePointer = view.child("voice");
        }
        event.value = scene::numberValue(m_context, requiredValue(view, "a parameter value"),
                                         view.child("value"), found->minValue, found->maxValue, "");
    }

    void parseSetParam(const ObjectView& view, SceneEvent& event) const {
        const SceneBus* bus = nullptr;
        for (const SceneBus& b : m_desc.buses)
            if (b.id == event.bus) bus = &b;
        event.insert = insertIndex(view, event.bus);
        const SceneInsert& target = bus->inserts[size_t(event.insert)];
        event.param = view.requiredString("param", "a parameter name");
        const NodeParameterRef ref =
            scene::resolveInsertParameter(m_context, target, event.param, view.child("param"), m_registry);
        const Json& v = requiredValue(view, "a parameter value");
        event.value =
            scene::numberValue(m_context, v, view.child("value"), ref.minValue, ref.maxValue, ref.unit);
        if (ref.integer && event.value != std::floor(event.value))
            m_context.expected(view.child("value"), "a whole number for '" + event.param + "'",
                               describeJson(v));
        event.parameterId = ref.id;
        event.rampFromValue = ref.initialValue; // replaced by the value in effect once events are sorted
    }

public:
    // A "note" event gives a second event, its note-off: taken once after parse().
    bool takeNoteOff(SceneEvent& out) {
        if (!m_noteOff) return false;
        out = std::move(*m_noteOff);
        m_noteOff.reset();
        return true;
    }

private:
    const SceneContext& m_context;
    const SceneDesc& m_desc;
    const SceneRegistry& m_registry;
    int m_rate;
    std::vector<std::string> m_busIds;
    std::vector<std::string> m_soundIds;
    std::optional<SceneEvent> m_noteOff;
};

// ---- the whole scene ------------------------------------------------------------------------------------

void parseSounds(const SceneContext& context, const Json& sounds, const std::string& path, SceneDesc& desc) {
    for (size_t i = 0; i < sounds.size(); ++i) {
        const std::string pointer = "/sounds/" + std::to_string(i);
        const ObjectView sound(context, sounds[i], pointer, {"id", "file", "stream"}, "a sound");
        SceneSound s;
        s.id = sound.requiredString("id", "a sound id");
        for (size_t j = 0; j < desc.sounds.size(); ++j)
            if (desc.sounds[j].id == s.id)
                scene::failDuplicateName(context, sound.child("id"), "sound id", s.id,
                                         "/sounds/" + std::to_string(j) + "/id");
        s.path = resolveSoundPath(sound, sound.requiredString("file", "a path to an audio file"), path);
        s.stream = StreamMode(sound.choice("stream", 0, kStreamNames));
        desc.sounds.push_back(std::move(s));
    }
}

// The events, sorted by frame (stable), with voice names checked in frame order and ramps starting from
// the value in effect.
void parseEvents(const SceneContext& context, const Json& events, SceneDesc& desc, int rate,
                 const SceneRegistry& registry) {
    EventParser parser(context, desc, rate, registry);
    std::vector<std::string> voicePointers;
    for (size_t i = 0; i < events.size(); ++i) {
        std::string voicePointer;
        desc.events.push_back(parser.parse(events[i], "/events/" + std::to_string(i), voicePointer));
        voicePointers.push_back(voicePointer);
        SceneEvent noteOff;
        if (parser.takeNoteOff(noteOff)) {
            desc.events.push_back(std::move(noteOff));
            voicePointers.emplace_back();
        }
    }
    std::vector<size_t> order(desc.events.size());
    for (size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return desc.events[a].frame < desc.events[b].frame; });
    // Voice names: a stop or set must come after (in frame order) a play that names the voice.
    std::set<std::string> defined;
    for (size_t index : order) {
        const SceneEvent& e = desc.events[index];
        if (e.action == SceneAction::Play) {
            if (!e.voice.empty()) defined.insert(e.voice);
            continue;
        }
        if (e.voice.empty() || defined.count(e.voice)) continue;
        std::string later;
        for (const SceneEvent& other : desc.events)
            if (other.action == SceneAction::Play && other.voice == e.voice)
                later = " (its play at " + other.pointer + " comes later, at frame " +
                        std::to_string(other.frame) + ")";
        context.expected(voicePointers[index],
                         "the name of a voice started by a play at or before frame " +
                             std::to_string(e.frame),
                         jsonQuoted(e.voice) + (later.empty() ? " (no play names this voice)" : later));
    }
    std::vector<SceneEvent> sorted;
    sorted.reserve(order.size());
    for (size_t index : order)
        sorted.push_back(std::move(desc.events[index]));
    desc.events = std::move(sorted);
    // Ramps start from the value in effect: the last `set param` of that parameter before, else the
    // insert's starting value.
    std::map<std::tuple<std::string, int, uint32_t>, double> current;
    for (SceneEvent& e : desc.events) {
        if (e.action != SceneAction::SetParam) continue;
        const auto key = std::make_tuple(e.bus, e.insert, e.parameterId);
        const auto it = current.find(key);
        if (it != current.end()) e.rampFromValue = it->second;
        current[key] = e.value;
    }
}

SceneDesc parseSceneOrThrow(const std::string& text, const std::string& path, int sampleRateOverride,
                            const SceneRegistry& registry) {
    const SceneContext context(path);
    if (sampleRateOverride != 0 &&
        (sampleRateOverride < kMinSampleRate || sampleRateOverride > kMaxSampleRate))
        throw SceneFailure{makeError(ErrorCode::InvalidArgument,
                                     path + ": sample rate override: expected 8000 to 192000 Hz, found " +
                                         std::to_string(sampleRateOverride))};
    const Json root = scene::parseJsonText(text, path);
    if (!root.is_object()) context.expected("", "a scene (object)", describeJson(root));

    // The version first: a file of another version may use keys this one does not know.
    const auto version = root.find("segue_scene");
    if (version == root.end())
        context.expected("/segue_scene", "the scene format version (required key 'segue_scene', integer 1)",
                         "nothing");
    if (!version->is_number_integer())
        context.expected("/segue_scene", "integer version 1", describeJson(*version));
    if (!version->is_number_unsigned() || version->get<uint64_t>() != uint64_t(kSceneFormatVersion))
        context.expected("/segue_scene", "scene format version 1 (the only one this Segue reads)",
                         "version " + version->dump());

    std::vector<std::string> topKeys{"segue_scene",  "sample_rate",   "channels", "layout",  "duration_s",
                                     "seed",         "interpolation", "sounds",   "buses",   "master",
                                     "snapshots",    "parameters",    "events",   "ducking", "listeners",
                                     "attenuations", "hrtf"};
    const std::vector<std::string> sectionKeys = registry.sections();
    topKeys.insert(topKeys.end(), sectionKeys.begin(), sectionKeys.end());
    const ObjectView top(context, root, "", topKeys, "a scene");
    SceneDesc desc;
    desc.path = path;
    desc.version = kSceneFormatVersion;
    for (const std::string& key : sectionKeys)
        if (const auto section = root.find(key); section != root.end()) desc.sections[key] = section->dump();
    desc.sampleRate = int(top.integer("sample_rate", 48000, kMinSampleRate, kMaxSampleRate));
    if (sampleRateOverride > 0) desc.sampleRate = sampleRateOverride;
    const int rate = desc.sampleRate;
    parseOutputLayout(context, top, desc);
    parseHrtfPath(context, top, path, desc);
    if (const Json* duration = top.find("duration_s")) {
        if (!duration->is_number() || !(duration->get<double>() > 0.0) ||
            !std::isfinite(duration->get<double>()))
            context.expected("/duration_s", "number > 0 (seconds)", describeJson(*duration));
        desc.durationSeconds = duration->get<double>();
    }
    if (const Json* seed = top.find("seed")) {
        if (!seed->is_number_unsigned()) context.expected("/seed", "unsigned integer", describeJson(*seed));
        desc.seed = seed->get<uint64_t>();
    }
    desc.interpolation = InterpolationTier(top.choice("interpolation", 1, kInterpolationNames));

    if (const Json* sounds = top.array("sounds", "a list of sounds"))
        parseSounds(context, *sounds, path, desc);

    std::vector<BusPointers> busPointers;
    if (const Json* buses = top.array("buses", "a list of buses")) {
        for (size_t i = 0; i < buses->size(); ++i) {
            const std::string pointer = "/buses/" + std::to_string(i);
            const ObjectView bus(context, (*buses)[i], pointer,
                                 {"id", "parent", "gain_db", "muted", "solo", "sends", "inserts"}, "a bus");
            BusPointers pointers;
            SceneBus b = parseBus(bus, pointers, registry);
            for (size_t j = 0; j < desc.buses.size(); ++j)
                if (desc.buses[j].id == b.id)
                    scene::failDuplicateName(context, bus.child("id"), "bus id", b.id,
                                             "/buses/" + std::to_string(j) + "/id");
            desc.buses.push_back(std::move(b));
            busPointers.push_back(std::move(pointers));
        }
    }
    checkRouting(context, desc.buses, busPointers);
    if (const Json* master = top.find("master")) {
        const ObjectView view(context, *master, "/master", {"gain_db", "muted", "inserts"},
                              "master bus settings");
        SceneBus m;
        m.id = "master";
        m.parent.clear();
        m.gainDb = view.number("gain_db", 0.0, kMinGainDb, kMaxGainDb, "dB");
        m.muted = view.boolean("muted", false);
        m.inserts = parseInserts(view, registry);
        desc.buses.push_back(std::move(m));
    }

    if (const Json* snapshots = top.array("snapshots", "a list of snapshots"))
        scene::parseSnapshots(context, *snapshots, desc, registry);
    scene::parseDucking(context, top.find("ducking"), desc, rate); // and the inserts' sidechains
    if (const Json* parameters = top.array("parameters", "a list of game parameters"))
        scene::parseParameters(context, *parameters, desc, registry);
    if (const Json* listeners = top.array("listeners", "a list of listeners"))
        scene::parseListeners(context, *listeners, desc);
    if (const Json* attenuations = top.array("attenuations", "a list of attenuation presets"))
        scene::parseAttenuations(context, *attenuations, desc);
    if (const Json* events = top.array("events", "a list of events"))
        parseEvents(context, *events, desc, rate, registry);
    scene::completeSpatialEvents(context, desc, rate);
    return desc;
}

} // namespace

Result<SceneDesc> parseScene(const std::string& jsonText, const std::string& path, int sampleRateOverride) {
    return parseScene(jsonText, path, sampleRateOverride, SceneRegistry::global());
}

Result<SceneDesc> parseScene(const std::string& jsonText, const std::string& path, int sampleRateOverride,
                             const SceneRegistry& registry) {
    try {
        SceneDesc desc = parseSceneOrThrow(jsonText, path, sampleRateOverride, registry);
        // The modules' sections, all or nothing too (a copy of the checks: none runs under the lock).
        for (const auto& [section, check] : registry.sectionChecks())
            if (desc.sections.count(section))
                if (auto checked = check(desc); !checked) return std::move(checked).error();
        if (auto checked = scene::checkModuleTargets(desc, registry); !checked)
            return std::move(checked).error();
        return desc;
    } catch (SceneFailure& failure) {
        return std::move(failure.error);
    } catch (const std::exception& e) { // nlohmann type errors would be a bug of this parser
        return makeError(ErrorCode::Internal, path + ": scene parser: " + e.what());
    }
}

} // namespace segue

namespace segue {

Result<std::vector<SceneInsert>> parseInsertChain(const std::string& jsonText, const std::string& label,
                                                  const SceneRegistry& registry) {
    try {
        const SceneContext context(label);
        const Json root = scene::parseJsonText(jsonText, label);
        const ObjectView chain(context, root, "", {"inserts"}, "an insert chain {\"inserts\": [...]}");
        if (!chain.has("inserts")) context.expected("/inserts", "a list of inserts (required)", "nothing");
        return parseInserts(chain, registry);
    } catch (SceneFailure& failure) {
        return std::move(failure.error);
    } catch (const std::exception& e) {
        return makeError(ErrorCode::Internal, label + ": insert chain parser: " + e.what());
    }
}

} // namespace segue
