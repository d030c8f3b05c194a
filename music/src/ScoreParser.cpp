// The "music" section of scene files and event scripts, parsed all or nothing with the core scene
// parser's JSON walker, so messages read "<file>: /music/cues/2/tempo_bpm: expected ..., found ...".
#include "segue/music/MusicScene.h"

#include "EventScript.h"
#include "midi/MidiSceneClip.h"
#include "segue/core/scene/SceneJson.h"
#include "segue/core/scene/SceneReference.h"
#include "segue/music/banks/Bank.h"
#include "segue/music/midi/MidiFile.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

namespace segue::music {

namespace {

using scene::Json;
using scene::ObjectView;
using scene::SceneContext;
using scene::SceneFailure;

const std::vector<std::string> kCurveNames = {"linear", "equal_power", "s_curve", "exponential"};
const std::vector<std::string> kExitNames = {"immediate", "next_grid",   "next_beat",
                                             "next_bar",  "next_bars",   "next_marker",
                                             "marker",    "exit_marker", "end"};
const std::vector<std::string> kEntryNames = {"entry_marker", "same_beat", "marker", "last_exit"};
const std::vector<std::string> kStingerSyncNames = {"immediate", "next_grid", "next_beat", "next_bar",
                                                    "next_marker"};
const std::vector<std::string> kModeNames = {"sequence", "random", "shuffle"};

class ScoreParser {
public:
    ScoreParser(const SceneDesc& scene, const SceneContext& context)
        : m_scene(scene), m_context(context), m_rate(scene.sampleRate) {}

    Score parse(const Json& root) {
        const std::string at = "/music";
        const ObjectView view(m_context, root, at,
                              {"bus", "stinger_bus", "tempo_bpm", "meter", "key", "grid_beats", "cues",
                               "containers", "categories", "transitions", "stingers", "initial", "script",
                               "script_duration_s"},
                              "the music section");
        m_score.sampleRate = m_rate;
        m_score.bus = busId(view, "bus");
        m_score.stingerBus = busId(view, "stinger_bus");
        if (m_score.stingerBus.empty()) m_score.stingerBus = m_score.bus;
        m_defaultBpm = view.number("tempo_bpm", 120.0, 1.0, 1000.0, "bpm");
        if (view.has("meter")) m_defaultMeter = meterValue(*view.find("meter"), view.child("meter"));
        m_defaultKey = view.string("key", "", "a key name");
        checkKey(view, m_defaultKey);
        m_defaultGrid = view.number("grid_beats", 1.0, 1.0 / 64.0, 256.0, "beats");

        const Json* cues = view.array("cues", "cues");
        if (!cues || cues->empty())
            m_context.expected(view.child("cues"), "at least one cue", cues ? "array of 0" : "nothing");
        // Ids first, so containers, rules and stingers may refer to cues defined anywhere.
        for (size_t i = 0; i < cues->size(); ++i) {
            const std::string p = view.child("cues") + "/" + std::to_string(i);
            const Json& c = (*cues)[i];
            if (!c.is_object()) m_context.expected(p, "a cue (object)", scene::describeJson(c));
            const auto it = c.find("id");
            if (it == c.end() || !it->is_string() || it->get<std::string>().empty())
                m_context.expected(p + "/id", "a cue id (non-empty string)",
                                   it == c.end() ? "nothing" : scene::describeJson(*it));
            const std::string id = it->get<std::string>();
            for (size_t j = 0; j < m_score.cues.size(); ++j)
                if (m_score.cues[j].id == id)
                    scene::failDuplicateName(m_context, p + "/id", "cue id", id,
                                             view.child("cues") + "/" + std::to_string(j) + "/id");
            Cue cue;
            cue.id = id;
            m_score.cues.push_back(cue);
        }
        for (size_t i = 0; i < cues->size(); ++i)
            parseCue((*cues)[i], view.child("cues") + "/" + std::to_string(i), m_score.cues[i]);

        if (const Json* containers = view.array("containers", "containers")) {
            for (size_t i = 0; i < containers->size(); ++i) {
                const Json& c = (*containers)[i];
                const std::string p = view.child("containers") + "/" + std::to_string(i);
                if (!c.is_object()) m_context.expected(p, "a container (object)", scene::describeJson(c));
                const auto it = c.find("id");
                if (it == c.end() || !it->is_string() || it->get<std::string>().empty())
                    m_context.expected(p + "/id", "a container id (non-empty string)",
                                       it == c.end() ? "nothing" : scene::describeJson(*it));
                for (size_t j = 0; j < m_score.containers.size(); ++j)
                    if (m_score.containers[j].id == it->get<std::string>())
                        scene::failDuplicateName(m_context, p + "/id", "container id",
                                                 m_score.containers[j].id,
                                                 view.child("containers") + "/" + std::to_string(j) + "/id");
                Container container;
                container.id = it->get<std::string>();
                m_score.containers.push_back(container);
            }
            for (size_t i = 0; i < containers->size(); ++i)
                parseContainer((*containers)[i], view.child("containers") + "/" + std::to_string(i),
                               m_score.containers[i]);
            checkContainerCycles(view.child("containers"));
        }
        if (const Json* categories = view.find("categories")) {
            const ObjectView cats(m_context, *categories, view.child("categories"), keysOf(*categories),
                                  "categories");
            for (const auto& item : categories->items()) {
                const std::string p = cats.child(item.key());
                if (!item.value().is_string())
                    m_context.expected(p, "a container id (string)", scene::describeJson(item.value()));
                const int index = findContainer(item.value().get<std::string>());
                if (index < 0) unknown(p, "container", item.value().get<std::string>(), containerIds());
                m_score.categories.emplace_back(item.key(), index);
            }
        }
        // Categories named by cues but not mapped: an implicit shuffle of their cues, avoiding the last one.
        for (size_t i = 0; i < m_score.cues.size(); ++i) {
            for (const std::string& category : m_score.cues[i].categories) {
                if (m_score.findCategory(category) >= 0) continue;
                Container implicit;
                implicit.id = "category:" + category;
                implicit.selector = SelectorConfig{.mode = SelectionMode::Shuffle, .avoidLastN = 1};
                implicit.loopCount = 0;
                for (size_t j = 0; j < m_score.cues.size(); ++j) {
                    const auto& cats = m_score.cues[j].categories;
                    if (std::find(cats.begin(), cats.end(), category) != cats.end())
                        implicit.children.push_back(ContainerChild{false, int(j), 1.0});
                }
                m_score.containers.push_back(implicit);
                m_score.categories.emplace_back(category, int(m_score.containers.size() - 1));
            }
        }
        if (const Json* rules = view.array("transitions", "transition rules"))
            for (size_t i = 0; i < rules->size(); ++i)
                m_score.transitions.push_back(
                    parseRule((*rules)[i], view.child("transitions") + "/" + std::to_string(i)));
        if (const Json* stingers = view.array("stingers", "stingers"))
            for (size_t i = 0; i < stingers->size(); ++i)
                m_score.stingers.push_back(
                    parseStinger((*stingers)[i], view.child("stingers") + "/" + std::to_string(i)));
        if (const Json* initial = view.find("initial")) {
            const ObjectView init(m_context, *initial, view.child("initial"), {"category", "intensity"},
                                  "the initial state");
            m_score.initialCategory = init.string("category", "", "a category");
            if (!m_score.initialCategory.empty() && m_score.findCategory(m_score.initialCategory) < 0)
                unknown(init.child("category"), "category", m_score.initialCategory, categoryNames());
            m_score.initialIntensity = init.number("intensity", 0.0, 0.0, 1.0, "");
        }
        m_score.scriptDurationSeconds = view.number("script_duration_s", 0.0, 0.0, 1e7, "seconds");
        if (const Json* script = view.array("script", "script actions"))
            m_score.script = parseActions(m_context, *script, view.child("script"), m_score, m_rate);
        return m_score;
    }

    // Shared with event-script files.
    static std::vector<ScriptAction> parseActions(const SceneContext& context, const Json& array,
                                                  const std::string& at, const Score& score, int rate) {
        std::vector<ScriptAction> out;
        for (size_t i = 0; i < array.size(); ++i) {
            const std::string p = at + "/" + std::to_string(i);
            const ObjectView v(context, array[i], p,
                               {"time_s", "at", "category", "intensity", "ramp_s", "stinger", "stop", "pick"},
                               "a script action");
            ScriptAction a;
            a.pointer = p;
            if (v.has("time_s") == v.has("at"))
                context.expected(p, "exactly one of 'time_s' or 'at'", v.has("at") ? "both" : "neither");
            if (v.has("time_s")) {
                a.frame = int64_t(std::llround(v.number("time_s", 0.0, 0.0, 1e7, "seconds") * rate));
            } else {
                const Json& text = *v.find("at");
                const std::string what = "a music position \"bar:beat\" (1-based, e.g. \"5:1\")";
                if (!text.is_string()) context.expected(v.child("at"), what, scene::describeJson(text));
                long long bar = 0;
                int beat = 0;
                char tail = 0;
                if (std::sscanf(text.get<std::string>().c_str(), "%lld:%d%c", &bar, &beat, &tail) != 2 ||
                    bar < 1 || beat < 1)
                    context.expected(v.child("at"), what, scene::describeJson(text));
                a.bar = bar;
                a.beat = beat;
            }
            const int kinds = int(v.has("category")) + int(v.has("intensity")) + int(v.has("stinger")) +
                              int(v.has("stop")) + int(v.has("pick"));
            if (kinds != 1)
                context.expected(p, "exactly one of 'category', 'intensity', 'stinger', 'stop', 'pick'",
                                 std::to_string(kinds) + " of them");
            if (v.has("ramp_s") && !v.has("intensity"))
                context.expected(v.child("ramp_s"), "'ramp_s' only with 'intensity'",
                                 "it with another action");
            if (v.has("category")) {
                a.type = ActionType::SetCategory;
                a.name = v.requiredString("category", "a category");
                if (score.findCategory(a.name) < 0)
                    unknownIn(context, v.child("category"), "category", a.name, score);
            } else if (v.has("intensity")) {
                a.type = ActionType::SetIntensity;
                a.value = v.number("intensity", 0.0, 0.0, 1.0, "");
                a.rampFrames = int64_t(std::llround(v.number("ramp_s", 0.0, 0.0, 3600.0, "seconds") * rate));
            } else if (v.has("stinger")) {
                a.type = ActionType::Stinger;
                a.name = v.requiredString("stinger", "a stinger id");
                if (score.findStinger(a.name) < 0) {
                    std::vector<std::string> ids;
                    for (const auto& s : score.stingers)
                        ids.push_back(s.id);
                    failUnknown(context, v.child("stinger"), "stinger", a.name, ids);
                }
            } else if (v.has("pick")) {
                a.type = ActionType::OverridePick;
                a.name = v.requiredString("pick", "a cue id");
                if (score.findCue(a.name) < 0) {
                    std::vector<std::string> ids;
                    for (const auto& c : score.cues)
                        ids.push_back(c.id);
                    failUnknown(context, v.child("pick"), "cue", a.name, ids);
                }
            } else {
                a.type = ActionType::Stop;
                const Json& stop = *v.find("stop");
                if (!stop.is_boolean() || !stop.get<bool>()) {
                    const ObjectView s(context, stop, v.child("stop"), {"exit", "fade"},
                                       "a stop (true or object)");
                    a.sync =
                        ExitSync(s.choice("exit", 0, {"immediate", "next_grid", "next_beat", "next_bar"}));
                    if (const Json* fade = s.find("fade"))
                        a.fade = parseFadeValue(context, *fade, s.child("fade"));
                }
            }
            out.push_back(a);
        }
        std::stable_sort(out.begin(), out.end(), [](const ScriptAction& x, const ScriptAction& y) {
            const int64_t fx = x.frame < 0 ? std::numeric_limits<int64_t>::max() : x.frame;
            const int64_t fy = y.frame < 0 ? std::numeric_limits<int64_t>::max() : y.frame;
            return fx < fy;
        });
        return out;
    }

    static MusicLength lengthOf(const SceneContext& context, const ObjectView& v, const std::string& prefix,
                                bool allowNegative) {
        const std::string b = prefix + "beats", r = prefix + "bars", s = prefix + "seconds";
        const int given = int(v.has(b)) + int(v.has(r)) + int(v.has(s));
        if (given > 1)
            context.expected(v.pointer(), "one of '" + b + "', '" + r + "', '" + s + "'", "several");
        const double lo = allowNegative ? -1e4 : 0.0;
        if (v.has(b)) return {v.number(b, 0.0, lo, 1e4, "beats"), LengthUnit::Beats};
        if (v.has(r)) return {v.number(r, 0.0, lo, 1e4, "bars"), LengthUnit::Bars};
        if (v.has(s)) return {v.number(s, 0.0, lo, 1e4, "seconds"), LengthUnit::Seconds};
        return {};
    }

    static MusicFade parseFadeValue(const SceneContext& context, const Json& value, const std::string& p) {
        const ObjectView v(
            context, value, p,
            {"beats", "bars", "seconds", "offset_beats", "offset_bars", "offset_seconds", "curve"}, "a fade");
        MusicFade fade;
        fade.length = lengthOf(context, v, "", false);
        fade.offset = lengthOf(context, v, "offset_", true);
        fade.curve = FadeCurve(v.choice("curve", 0, kCurveNames));
        return fade;
    }

private:
    static std::vector<std::string> keysOf(const Json& object) {
        std::vector<std::string> keys;
        if (object.is_object())
            for (const auto& item : object.items())
                keys.push_back(item.key());
        return keys;
    }

    [[noreturn]] static void failUnknown(const SceneContext& context, const std::string& p,
                                         const std::string& what, const std::string& name,
                                         const std::vector<std::string>& ids) {
        scene::failUnknownName(context, p, "a " + what + " id (one of " + scene::joinNames(ids) + ")", name,
                               ids);
    }
    [[noreturn]] static void unknownIn(const SceneContext& context, const std::string& p,
                                       const std::string& what, const std::string& name, const Score& score) {
        std::vector<std::string> ids;
        for (const auto& c : score.categories)
            ids.push_back(c.first);
        failUnknown(context, p, what, name, ids);
    }
    [[noreturn]] void unknown(const std::string& p, const std::string& what, const std::string& name,
                              const std::vector<std::string>& ids) const {
        failUnknown(m_context, p, what, name, ids);
    }

    std::vector<std::string> cueIds() const {
        std::vector<std::string> ids;
        for (const auto& c : m_score.cues)
            ids.push_back(c.id);
        return ids;
    }
    std::vector<std::string> containerIds() const {
        std::vector<std::string> ids;
        for (const auto& c : m_score.containers)
            ids.push_back(c.id);
        return ids;
    }
    std::vector<std::string> categoryNames() const {
        std::vector<std::string> ids;
        for (const auto& c : m_score.categories)
            ids.push_back(c.first);
        return ids;
    }
    int findContainer(const std::string& id) const {
        for (size_t i = 0; i < m_score.containers.size(); ++i)
            if (m_score.containers[i].id == id) return int(i);
        return -1;
    }

    // A key name the transposition understands (keyTonicPitchClass), or an error at its place.
    void checkKey(const ObjectView& v, const std::string& key) const {
        if (!key.empty() && keyTonicPitchClass(key) < 0)
            m_context.expected(v.child("key"), "a key such as \"A minor\", \"F# major\" or \"Bb\"",
                               scene::describeJson(Json(key)));
    }

    std::string busId(const ObjectView& v, const std::string& key) const {
        const std::string id = v.string(key, "", "a bus id");
        if (id.empty() || id == "master") return id;
        for (const SceneBus& bus : m_scene.buses)
            if (bus.id == id) return id;
        std::vector<std::string> ids{"master"};
        for (const SceneBus& bus : m_scene.buses)
            if (bus.id != "master") ids.push_back(bus.id);
        unknown(v.child(key), "bus", id, ids);
    }

    MeterMap meterValue(const Json& value, const std::string& p) const {
        const std::string what = "a meter such as \"4/4\" or [{\"bar\": 0, \"meter\": \"3/4\"}, ...]";
        auto one = [&](const Json& text, const std::string& where) {
            int n = 0, d = 0;
            char tail = 0;
            if (!text.is_string() ||
                std::sscanf(text.get<std::string>().c_str(), "%d/%d%c", &n, &d, &tail) != 2 || n < 1 ||
                n > 64 || d < 1 || d > 64)
                m_context.expected(where, what, scene::describeJson(text));
            return std::pair<int, int>(n, d);
        };
        if (value.is_string()) {
            const auto [n, d] = one(value, p);
            return MeterMap::simple(n, d);
        }
        if (!value.is_array() || value.empty()) m_context.expected(p, what, scene::describeJson(value));
        std::vector<MeterPoint> points;
        for (size_t i = 0; i < value.size(); ++i) {
            const std::string q = p + "/" + std::to_string(i);
            const ObjectView v(m_context, value[i], q, {"bar", "meter"}, "a meter change");
            MeterPoint point;
            point.bar = v.integer("bar", 0, 0, 1 << 20);
            if (!v.has("meter"))
                m_context.expected(v.child("meter"), what + " (required key 'meter')", "nothing");
            std::tie(point.beatsPerBar, point.beatUnit) = one(*v.find("meter"), v.child("meter"));
            if (i == 0 && point.bar != 0)
                m_context.expected(v.child("bar"), "the first meter change at bar 0",
                                   std::to_string(point.bar));
            if (i > 0 && point.bar <= points.back().bar)
                m_context.expected(v.child("bar"), "a bar after " + std::to_string(points.back().bar),
                                   std::to_string(point.bar));
            points.push_back(point);
        }
        return *MeterMap::create(points);
    }

    TempoMap tempoValue(const Json& value, const std::string& p) const {
        if (!value.is_array() || value.empty())
            m_context.expected(
                p, "tempo points [{\"beat\": 0, \"bpm\": 120, \"ramp_to_bpm\": 140, \"ramp_beats\": 8}, ...]",
                scene::describeJson(value));
        std::vector<TempoPoint> points;
        for (size_t i = 0; i < value.size(); ++i) {
            const std::string q = p + "/" + std::to_string(i);
            const ObjectView v(m_context, value[i], q, {"beat", "bpm", "ramp_to_bpm", "ramp_beats"},
                               "a tempo point");
            TempoPoint t;
            t.beat = v.number("beat", 0.0, 0.0, 1e6, "beats");
            if (i == 0 && t.beat != 0.0)
                m_context.expected(v.child("beat"), "the first tempo point at beat 0",
                                   "beat " + std::to_string(t.beat));
            if (i > 0 && t.beat <= points.back().beat + points.back().rampBeats)
                m_context.expected(v.child("beat"), "a beat after the previous point and its ramp",
                                   scene::describeJson(*v.find("beat")));
            if (!v.has("bpm"))
                m_context.expected(v.child("bpm"), "a tempo in bpm (required key 'bpm')", "nothing");
            t.bpm = v.number("bpm", 120.0, 1.0, 1000.0, "bpm");
            if (v.has("ramp_to_bpm") != v.has("ramp_beats"))
                m_context.expected(q, "'ramp_to_bpm' and 'ramp_beats' together", "only one of them");
            t.rampToBpm = v.number("ramp_to_bpm", 0.0, 1.0, 1000.0, "bpm");
            t.rampBeats = v.number("ramp_beats", 0.0, 0.0, 1e6, "beats");
            points.push_back(t);
        }
        auto map = TempoMap::create(points);
        if (!map) m_context.fail(p, "expected a valid tempo map, found: " + map.error().message);
        return *map;
    }

    // A stem's or a cue's "midi" (a .mid file, relative to the scene's folder, or a clip) and "instrument".
    void parseMidi(const ObjectView& v, Stem& stem, const Cue& cue, TempoMap* fileTempo,
                   bool* hasFileTempo) const {
        const Json& value = *v.find("midi");
        const int beatUnit = cue.meter.points().front().beatUnit;
        if (value.is_string()) {
            const std::string file = value.get<std::string>();
            if (file.empty() || file.find('\0') != std::string::npos || file.find("://") != std::string::npos)
                m_context.expected(v.child("midi"),
                                   "a path to a Standard MIDI File, relative to the scene's folder",
                                   scene::describeJson(value));
            namespace fs = std::filesystem;
            const fs::path relative(file);
            const fs::path base = fs::path(m_scene.path).parent_path();
            const std::string path = relative.is_absolute() || base.empty()
                                         ? relative.lexically_normal().string()
                                         : (base / relative).lexically_normal().string();
            Result<midi::MidiFile> loaded = midi::loadMidiFile(path);
            if (!loaded) m_context.fail(v.child("midi"), loaded.error().message);
            stem.midi = std::make_shared<const midi::MidiClip>(
                midi::clipFromFile(*loaded, beatUnit, -cue.pickupBeats));
            if (fileTempo && hasFileTempo)
                *hasFileTempo = midi::tempoFromFile(*loaded, beatUnit, -cue.pickupBeats, *fileTempo);
        } else {
            stem.midi = midi::parseInlineClip(m_context, value, v.child("midi"), cue.meter, cue.pickupBeats);
        }
        if (!v.has("instrument"))
            m_context.expected(v.child("instrument"),
                               "the instrument that plays the MIDI (required key 'instrument': a bus id, "
                               "or {\"bus\": ID, \"insert\": N})",
                               "nothing");
        const Json& target = *v.find("instrument");
        const std::string q = v.child("instrument");
        if (target.is_string()) {
            stem.instrument.bus = target.get<std::string>();
        } else {
            const ObjectView t(m_context, target, q, {"bus", "insert"},
                               "an instrument (a bus id or {\"bus\": ID, \"insert\": N})");
            stem.instrument.bus = t.requiredString("bus", "a bus id");
            stem.instrument.insert = int(t.integer("insert", 0, 0, 15));
        }
        const std::string busPointer = target.is_string() ? q : q + "/bus";
        const SceneBus* found = nullptr;
        std::vector<std::string> ids;
        for (const SceneBus& bus : m_scene.buses) {
            ids.push_back(bus.id);
            if (bus.id == stem.instrument.bus) found = &bus;
        }
        if (!found) unknown(busPointer, "bus", stem.instrument.bus, ids);
        if (stem.instrument.insert >= int(found->inserts.size()))
            m_context.expected(target.is_string() ? q : q + "/insert",
                               "the index of an insert of bus " + scene::Json(found->id).dump() +
                                   " (it has " + std::to_string(found->inserts.size()) + ")",
                               "integer " + std::to_string(stem.instrument.insert));
    }

    Stem parseStem(const Json& value, const std::string& p, int index, const Cue& cue) const {
        const ObjectView v(
            m_context, value, p,
            {"id", "sound", "midi", "instrument", "bus", "gain_db", "intensity_curve", "change_at", "ramp"},
            "a stem");
        Stem stem;
        stem.id = v.string("id", "stem" + std::to_string(index), "a stem id");
        if (v.has("sound") == v.has("midi"))
            m_context.expected(p, "exactly one of 'sound' or 'midi'", v.has("sound") ? "both" : "neither");
        if (v.has("midi")) {
            if (v.has("bus"))
                m_context.expected(v.child("bus"),
                                   "no 'bus' on a MIDI stem (it sounds on its instrument's bus)", "a bus");
            parseMidi(v, stem, cue, nullptr, nullptr);
        } else {
            if (v.has("instrument"))
                m_context.expected(v.child("instrument"), "'instrument' only with 'midi'", "it with a sound");
            stem.sound = soundId(v, "sound");
        }
        stem.bus = busId(v, "bus");
        stem.gainDb = v.number("gain_db", 0.0, -144.0, 24.0, "dB");
        if (const Json* curve = v.array("intensity_curve", "curve points [[intensity, gain_db], ...]")) {
            for (size_t i = 0; i < curve->size(); ++i) {
                const std::string q = v.child("intensity_curve") + "/" + std::to_string(i);
                const Json& pt = (*curve)[i];
                if (!pt.is_array() || pt.size() != 2)
                    m_context.expected(q, "a curve point [intensity 0..1, gain_db -144..24]",
                                       scene::describeJson(pt));
                CurvePoint cp{scene::numberValue(m_context, pt[0], q + "/0", 0.0, 1.0, ""),
                              scene::numberValue(m_context, pt[1], q + "/1", -144.0, 24.0, "dB")};
                if (!stem.curve.empty() && cp.intensity <= stem.curve.back().intensity)
                    m_context.expected(q + "/0", "intensities in increasing order",
                                       scene::describeJson(pt[0]));
                stem.curve.push_back(cp);
            }
        }
        stem.changeAt = StemChange(v.choice("change_at", 0, {"immediate", "beat", "bar"}));
        if (const Json* ramp = v.find("ramp")) {
            const ObjectView r(m_context, *ramp, v.child("ramp"), {"beats", "bars", "seconds"},
                               "a ramp length");
            stem.ramp = lengthOf(m_context, r, "", false);
        }
        return stem;
    }

    std::string soundId(const ObjectView& v, const std::string& key) const {
        const std::string id = v.requiredString(key, "a sound id");
        std::vector<std::string> ids;
        for (const SceneSound& s : m_scene.sounds) {
            if (s.id == id) return id;
            ids.push_back(s.id);
        }
        unknown(v.child(key), "sound", id, ids);
    }

    void parseCue(const Json& value, const std::string& p, Cue& cue) const {
        const ObjectView v(m_context, value, p,
                           {"id",         "sound",        "stems",       "midi",         "instrument",
                            "bus",        "tempo_bpm",    "tempo",       "meter",        "key",
                            "grid_beats", "pickup_beats", "length_bars", "length_beats", "tail_beats",
                            "markers",    "categories",   "intensity",   "loops",        "gain_db"},
                           "a cue");
        const int kinds = int(v.has("sound")) + int(v.has("stems")) + int(v.has("midi"));
        if (kinds != 1)
            m_context.expected(p, "exactly one of 'sound', 'stems' or 'midi'", kinds ? "several" : "none");
        if (v.has("instrument") && !v.has("midi"))
            m_context.expected(v.child("instrument"), "'instrument' only with 'midi'",
                               "it without a MIDI clip");
        // Meter and pickup first: MIDI clips are placed with them.
        cue.meter = v.has("meter") ? meterValue(*v.find("meter"), v.child("meter")) : m_defaultMeter;
        cue.pickupBeats = v.number("pickup_beats", 0.0, 0.0, 256.0, "beats");
        const std::string bus = busId(v, "bus");
        TempoMap fileTempo;
        bool hasFileTempo = false;
        if (v.has("sound")) {
            Stem stem;
            stem.id = "main";
            stem.sound = soundId(v, "sound");
            cue.stems.push_back(stem);
        } else if (v.has("midi")) {
            cue.kind = CueKind::Midi;
            if (v.has("bus"))
                m_context.expected(v.child("bus"),
                                   "no 'bus' on a MIDI cue (it sounds on its instrument's bus)", "a bus");
            Stem stem;
            stem.id = "main";
            parseMidi(v, stem, cue, &fileTempo, &hasFileTempo);
            cue.stems.push_back(stem);
        } else {
            const Json* stems = v.array("stems", "stems");
            if (stems->empty() || stems->size() > 16)
                m_context.expected(v.child("stems"), "1 to 16 stems", scene::describeJson(*stems));
            for (size_t i = 0; i < stems->size(); ++i)
                cue.stems.push_back(
                    parseStem((*stems)[i], v.child("stems") + "/" + std::to_string(i), int(i), cue));
        }
        for (Stem& stem : cue.stems)
            if (stem.bus.empty() && !stem.midi) stem.bus = bus;
        if (v.has("tempo_bpm") && v.has("tempo"))
            m_context.expected(p, "one of 'tempo_bpm' or 'tempo'", "both");
        // A MIDI file's own tempo map applies when the cue gives none.
        cue.tempo = v.has("tempo") ? tempoValue(*v.find("tempo"), v.child("tempo"))
                    : (hasFileTempo && !v.has("tempo_bpm"))
                        ? fileTempo
                        : TempoMap::constant(v.number("tempo_bpm", m_defaultBpm, 1.0, 1000.0, "bpm"));
        cue.key = v.string("key", m_defaultKey, "a key name");
        if (v.has("key")) checkKey(v, cue.key);
        cue.gridBeats = v.number("grid_beats", m_defaultGrid, 1.0 / 64.0, 256.0, "beats");
        if (v.has("length_bars") == v.has("length_beats"))
            m_context.expected(p, "exactly one of 'length_bars' or 'length_beats'",
                               v.has("length_bars") ? "both" : "neither");
        cue.exitBeats = v.has("length_bars") ? cue.meter.beatOfBar(v.integer("length_bars", 1, 1, 100000))
                                             : v.number("length_beats", 1.0, 1.0 / 64.0, 1e6, "beats");
        cue.tailBeats = v.number("tail_beats", -1.0, 0.0, 1e4, "beats");
        if (const Json* markers = v.array("markers", "markers")) {
            for (size_t i = 0; i < markers->size(); ++i) {
                const std::string q = v.child("markers") + "/" + std::to_string(i);
                const ObjectView m(m_context, (*markers)[i], q, {"name", "beat"}, "a marker");
                CueMarker marker{m.requiredString("name", "a marker name"),
                                 m.number("beat", 0.0, 0.0, cue.exitBeats, "beats")};
                if (!m.has("beat"))
                    m_context.expected(m.child("beat"), "a beat from the entry marker (required key 'beat')",
                                       "nothing");
                cue.markers.push_back(marker);
            }
            std::stable_sort(cue.markers.begin(), cue.markers.end(),
                             [](const CueMarker& a, const CueMarker& b) { return a.beat < b.beat; });
        }
        if (const Json* cats = v.array("categories", "category names")) {
            for (size_t i = 0; i < cats->size(); ++i) {
                const Json& c = (*cats)[i];
                if (!c.is_string() || c.get<std::string>().empty())
                    m_context.expected(v.child("categories") + "/" + std::to_string(i),
                                       "a category name (non-empty string)", scene::describeJson(c));
                cue.categories.push_back(c.get<std::string>());
            }
        }
        if (const Json* range = v.find("intensity")) {
            const std::string q = v.child("intensity");
            if (!range->is_array() || range->size() != 2)
                m_context.expected(q, "an intensity range [min, max] in 0..1", scene::describeJson(*range));
            cue.intensityMin = scene::numberValue(m_context, (*range)[0], q + "/0", 0.0, 1.0, "");
            cue.intensityMax =
                scene::numberValue(m_context, (*range)[1], q + "/1", cue.intensityMin, 1.0, "");
        }
        cue.loops = int(v.integer("loops", 1, 0, 1000000));
        cue.gainDb = v.number("gain_db", 0.0, -144.0, 24.0, "dB");
    }

    void parseContainer(const Json& value, const std::string& p, Container& container) const {
        const ObjectView v(m_context, value, p,
                           {"id", "mode", "avoid_last", "scope", "reset_s", "loop_count", "items"},
                           "a container");
        container.selector.mode = SelectionMode(v.choice("mode", 2, kModeNames));
        container.selector.avoidLastN = int(v.integer("avoid_last", 0, 0, 999));
        container.scope = RepetitionScope(v.choice("scope", 0, {"container", "global"}));
        const double reset = v.number("reset_s", -1.0, 0.0, 1e7, "seconds");
        container.selector.resetTimeoutFrames = reset < 0.0 ? -1 : int64_t(std::llround(reset * m_rate));
        container.loopCount = int(v.integer("loop_count", 1, 0, 1000000));
        const Json* items = v.array("items", "container items");
        if (!items || items->empty())
            m_context.expected(v.child("items"), "at least one item", items ? "array of 0" : "nothing");
        for (size_t i = 0; i < items->size(); ++i) {
            const std::string q = v.child("items") + "/" + std::to_string(i);
            const Json& item = (*items)[i];
            ContainerChild child;
            if (item.is_string()) {
                child.index = m_score.findCue(item.get<std::string>());
                if (child.index < 0) unknown(q, "cue", item.get<std::string>(), cueIds());
            } else {
                const ObjectView iv(m_context, item, q, {"cue", "container", "weight"},
                                    "a container item (cue id or object)");
                if (iv.has("cue") == iv.has("container"))
                    m_context.expected(q, "exactly one of 'cue' or 'container'",
                                       iv.has("cue") ? "both" : "neither");
                if (iv.has("cue")) {
                    const std::string id = iv.requiredString("cue", "a cue id");
                    child.index = m_score.findCue(id);
                    if (child.index < 0) unknown(iv.child("cue"), "cue", id, cueIds());
                } else {
                    const std::string id = iv.requiredString("container", "a container id");
                    child.isContainer = true;
                    child.index = findContainer(id);
                    if (child.index < 0) unknown(iv.child("container"), "container", id, containerIds());
                }
                child.weight = iv.number("weight", 1.0, 0.0, 1e6, "");
            }
            container.children.push_back(child);
        }
    }

    void checkContainerCycles(const std::string& at) const {
        // Depth-first: a container must not contain itself through its children.
        std::vector<int> state(m_score.containers.size(), 0);
        std::function<void(int)> visit = [&](int c) {
            state[size_t(c)] = 1;
            for (const ContainerChild& child : m_score.containers[size_t(c)].children) {
                if (!child.isContainer) continue;
                if (state[size_t(child.index)] == 1)
                    m_context.expected(at + "/" + std::to_string(c), "containers without cycles",
                                       scene::foundName(m_score.containers[size_t(c)].id) + " containing " +
                                           scene::foundName(m_score.containers[size_t(child.index)].id) +
                                           ", which contains it");
                if (state[size_t(child.index)] == 0) visit(child.index);
            }
            state[size_t(c)] = 2;
        };
        for (size_t c = 0; c < m_score.containers.size(); ++c)
            if (state[c] == 0) visit(int(c));
    }

    RuleMatch matchValue(const ObjectView& v, const std::string& key) const {
        const std::string text = v.string(key, "*", "\"*\", a cue id or \"category:NAME\"");
        if (text == "*") return {};
        if (text.rfind("category:", 0) == 0) {
            const std::string name = text.substr(9);
            if (m_score.findCategory(name) < 0) unknown(v.child(key), "category", name, categoryNames());
            return {RuleMatch::Kind::Category, name};
        }
        if (m_score.findCue(text) < 0) unknown(v.child(key), "cue", text, cueIds());
        return {RuleMatch::Kind::Cue, text};
    }

    TransitionRule parseRule(const Json& value, const std::string& p) const {
        const ObjectView v(m_context, value, p,
                           {"from", "to", "exit", "every_bars", "marker", "entry", "entry_marker", "bridge",
                            "fade_out", "fade_in"},
                           "a transition rule");
        TransitionRule rule;
        rule.pointer = p;
        rule.from = matchValue(v, "from");
        rule.to = matchValue(v, "to");
        rule.exit = ExitSync(v.choice("exit", int(ExitSync::NextBar), kExitNames));
        rule.everyBars = int(v.integer("every_bars", 1, 1, 1024));
        if (v.has("every_bars") && rule.exit != ExitSync::NextBars)
            m_context.expected(v.child("every_bars"), "'every_bars' only with \"exit\": \"next_bars\"",
                               "exit " + kExitNames[size_t(rule.exit)]);
        rule.exitMarker = v.string("marker", "", "a marker name");
        if ((rule.exit == ExitSync::NamedMarker) != v.has("marker"))
            m_context.expected(v.child("marker"), "'marker' exactly when \"exit\": \"marker\"",
                               v.has("marker") ? "a marker" : "nothing");
        rule.entry = EntryMode(v.choice("entry", 0, kEntryNames));
        rule.entryMarker = v.string("entry_marker", "", "a marker name");
        if ((rule.entry == EntryMode::NamedMarker) != v.has("entry_marker"))
            m_context.expected(v.child("entry_marker"), "'entry_marker' exactly when \"entry\": \"marker\"",
                               v.has("entry_marker") ? "a marker" : "nothing");
        if (v.has("bridge")) {
            const std::string id = v.requiredString("bridge", "a cue id");
            rule.bridge = m_score.findCue(id);
            if (rule.bridge < 0) unknown(v.child("bridge"), "cue", id, cueIds());
        }
        if (const Json* f = v.find("fade_out"))
            rule.fadeOut = parseFadeValue(m_context, *f, v.child("fade_out"));
        if (const Json* f = v.find("fade_in"))
            rule.fadeIn = parseFadeValue(m_context, *f, v.child("fade_in"));
        return rule;
    }

    Stinger parseStinger(const Json& value, const std::string& p) const {
        const ObjectView v(m_context, value, p, {"id", "cue", "sync", "cooldown_s", "gain_db", "bus"},
                           "a stinger");
        Stinger s;
        s.id = v.requiredString("id", "a stinger id");
        for (size_t j = 0; j < m_score.stingers.size(); ++j)
            if (m_score.stingers[j].id == s.id)
                scene::failDuplicateName(m_context, v.child("id"), "stinger id", s.id,
                                         p.substr(0, p.rfind('/')) + "/" + std::to_string(j) + "/id");
        const std::string cue = v.requiredString("cue", "a cue id");
        s.cue = m_score.findCue(cue);
        if (s.cue < 0) unknown(v.child("cue"), "cue", cue, cueIds());
        s.sync = StingerSync(v.choice("sync", int(StingerSync::NextBeat), kStingerSyncNames));
        s.cooldownSeconds = v.number("cooldown_s", 0.0, 0.0, 3600.0, "seconds");
        s.gainDb = v.number("gain_db", 0.0, -144.0, 24.0, "dB");
        s.bus = busId(v, "bus");
        return s;
    }

    const SceneDesc& m_scene;
    const SceneContext& m_context;
    int m_rate;
    Score m_score;
    double m_defaultBpm = 120.0;
    MeterMap m_defaultMeter;
    std::string m_defaultKey;
    double m_defaultGrid = 1.0;
};

} // namespace

Result<Score> parseScore(const SceneDesc& scene) {
    const auto it = scene.sections.find("music");
    if (it == scene.sections.end())
        return makeError(ErrorCode::SceneSchema,
                         scene.path + ": /music: expected a music section, found nothing");
    const SceneContext context(scene.path);
    try {
        const Json root = Json::parse(it->second);
        ScoreParser parser(scene, context);
        return parser.parse(root);
    } catch (const SceneFailure& failure) {
        return failure.error;
    } catch (const std::exception& e) {
        return makeError(ErrorCode::SceneSyntax, scene.path + ": /music: " + e.what());
    }
}

std::vector<ScriptAction> parseScriptActions(const scene::SceneContext& context, const scene::Json& events,
                                             const std::string& pointer, const Score& score, int sampleRate) {
    return ScoreParser::parseActions(context, events, pointer, score, sampleRate);
}

} // namespace segue::music
