// The "banks" section of scene files (docs/banks.md), parsed all or nothing with the core scene parser's
// JSON walker so messages read "<file>: /banks/banks/2/avoid_last: expected ..., found ...", and the scene
// extension that plays it.
#include "segue/music/banks/BankScene.h"

#include "segue/core/scene/SceneJson.h"
#include "segue/core/scene/SceneReference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace segue::music {

using scene::Json;
using scene::ObjectView;
using scene::SceneContext;
using scene::SceneFailure;

namespace {

const std::vector<std::string> kStealNames = {"oldest", "quietest", "lowest_priority", "reject"};
const std::vector<std::string> kSelectionNames = {"sequence", "random", "shuffle"};
const std::vector<std::string> kMemoryNames = {"global", "emitter"};
const std::vector<std::string> kQuantizeNames = {"none", "beat", "bar", "grid"};
const std::vector<std::string> kTransposeNames = {"none", "key"};
const std::vector<std::string> kOverflowNames = {"drop", "queue"};

// With an instance and its engine, sounds and buses resolve to handles (applyScene); without, the section
// is only checked against the scene's ids (parseScene's check: nothing is loaded yet).
class BankParser {
public:
    BankParser(const SceneDesc& scene, const SceneInstance* instance, const Engine* engine,
               const SceneContext& context)
        : m_scene(scene), m_instance(instance), m_engine(engine), m_context(context),
          m_rate(scene.sampleRate) {
        for (const SceneSound& sound : scene.sounds)
            m_soundIds.push_back(sound.id);
        for (const SceneBus& bus : scene.buses)
            if (bus.id != "master") m_busIds.push_back(bus.id);
        m_busIds.push_back("master");
    }

    BankSet parse(const Json& root) {
        const ObjectView view(m_context, root, "/banks",
                              {"seed", "clock", "groups", "banks", "events", "duration_s"},
                              "the banks section");
        BankSet set;
        set.sampleRate = m_rate;
        set.seed = uint64_t(view.integer("seed", int64_t(m_scene.seed & 0x7FFFFFFFFFFFFFFFull), 0,
                                         std::numeric_limits<int64_t>::max()));
        if (const Json* clock = view.find("clock")) set.clock = parseClock(*clock, view.child("clock"));
        if (const Json* groups = view.array("groups", "voice groups")) {
            for (size_t i = 0; i < groups->size(); ++i) {
                const std::string at = view.child("groups") + "/" + std::to_string(i);
                const ObjectView g(m_context, (*groups)[i], at, {"id", "max_voices", "steal"},
                                   "a voice group");
                BankGroup group;
                group.id = g.requiredString("id", "a group id");
                for (size_t j = 0; j < set.groups.size(); ++j)
                    if (set.groups[j].id == group.id)
                        scene::failDuplicateName(m_context, g.child("id"), "group id", group.id,
                                                 view.child("groups") + "/" + std::to_string(j) + "/id");
                group.maxVoices = int(g.integer("max_voices", 0, 0, 4096));
                group.steal = StealPolicy(g.choice("steal", 0, kStealNames));
                set.groups.push_back(group);
            }
        }
        const Json* banks = view.array("banks", "banks");
        if (!banks || banks->empty())
            m_context.expected(view.child("banks"), "at least one bank", banks ? "array of 0" : "nothing");
        for (size_t i = 0; i < banks->size(); ++i) {
            BankDesc bank = parseBank((*banks)[i], view.child("banks") + "/" + std::to_string(i), set);
            for (size_t j = 0; j < set.banks.size(); ++j)
                if (set.banks[j].id == bank.id)
                    scene::failDuplicateName(m_context, view.child("banks") + "/" + std::to_string(i) + "/id",
                                             "bank id", bank.id,
                                             view.child("banks") + "/" + std::to_string(j) + "/id");
            set.banks.push_back(std::move(bank));
        }
        set.scriptDurationSeconds = view.number("duration_s", 0.0, 0.0, 1e7, "seconds");
        if (const Json* events = view.array("events", "bank triggers")) {
            for (size_t i = 0; i < events->size(); ++i)
                set.events.push_back(
                    parseEvent((*events)[i], view.child("events") + "/" + std::to_string(i), set));
            std::stable_sort(
                set.events.begin(), set.events.end(),
                [](const BankScriptEvent& a, const BankScriptEvent& b) { return a.frame < b.frame; });
        }
        return set;
    }

private:
    const SceneDesc& m_scene;
    const SceneInstance* m_instance; // null: check only
    const Engine* m_engine;
    const SceneContext& m_context;
    int m_rate;
    std::vector<std::string> m_soundIds, m_busIds; // the scene's, for references ("master" included)

    int64_t secondsToFrames(double seconds) const { return int64_t(std::llround(seconds * m_rate)); }

    BankClockDesc parseClock(const Json& value, const std::string& at) {
        const ObjectView v(m_context, value, at, {"tempo_bpm", "meter", "grid_beats", "key", "anchor_s"},
                           "a clock");
        BankClockDesc clock;
        clock.tempoBpm = v.number("tempo_bpm", 120.0, 1.0, 1000.0, "bpm");
        if (const Json* meter = v.find("meter")) {
            if (!meter->is_array() || meter->size() != 2)
                m_context.expected(v.child("meter"), "[beats per bar, beat unit]",
                                   scene::describeJson(*meter));
            clock.beatsPerBar =
                int(scene::integerValue(m_context, (*meter)[0], v.child("meter") + "/0", 1, 64));
            clock.beatUnit = int(scene::integerValue(m_context, (*meter)[1], v.child("meter") + "/1", 1, 64));
        }
        clock.gridBeats = v.number("grid_beats", 1.0, 1.0 / 64.0, 256.0, "beats");
        clock.key = v.string("key", "", "a key name");
        if (!clock.key.empty() && keyTonicPitchClass(clock.key) < 0)
            m_context.expected(v.child("key"), "a key such as \"A minor\" or \"F# major\"",
                               scene::describeJson(Json(clock.key)));
        clock.anchorFrame = secondsToFrames(v.number("anchor_s", 0.0, 0.0, 1e7, "seconds"));
        return clock;
    }

    SoundRef sound(const Json& value, const std::string& at) {
        if (!value.is_string()) m_context.expected(at, "a sound id (string)", scene::describeJson(value));
        const std::string id = value.get<std::string>();
        if (std::find(m_soundIds.begin(), m_soundIds.end(), id) == m_soundIds.end())
            scene::failUnknownName(m_context, at, "the id of a sound in /sounds", id, m_soundIds);
        if (!m_instance) return SoundRef{.id = id};
        const auto found = m_instance->sounds.find(id);
        if (found == m_instance->sounds.end())
            scene::failUnknownName(m_context, at, "the id of a sound in /sounds", id, m_soundIds);
        auto info = m_engine->soundInfo(found->second);
        if (!info) m_context.fail(at, "sound \"" + id + "\" is not loaded: " + info.error().message);
        return SoundRef{
            .id = id, .handle = found->second, .frames = info->frames, .sampleRate = info->sampleRate};
    }

    // A number (a constant) or [min, max].
    UniformRange range(const ObjectView& v, const std::string& key, double lo, double hi,
                       const std::string& unit) {
        const Json* value = v.find(key);
        if (!value) return {};
        const std::string at = v.child(key);
        if (value->is_number()) {
            const double x = scene::numberValue(m_context, *value, at, lo, hi, unit);
            return {x, x};
        }
        if (!value->is_array() || value->size() != 2)
            m_context.expected(at, "a number or [min, max]", scene::describeJson(*value));
        UniformRange r;
        r.minValue = scene::numberValue(m_context, (*value)[0], at + "/0", lo, hi, unit);
        r.maxValue = scene::numberValue(m_context, (*value)[1], at + "/1", r.minValue, hi, unit);
        return r;
    }

    BankVariation variation(const Json& value, const std::string& at) {
        BankVariation v;
        if (value.is_string()) {
            v.sound = sound(value, at);
            return v;
        }
        const ObjectView o(m_context, value, at, {"sound", "weight", "gain_db", "root_note"},
                           "a variation (a sound id or an object)");
        if (!o.has("sound"))
            m_context.expected(o.child("sound"), "a sound id (required key 'sound')", "nothing");
        v.sound = sound(*o.find("sound"), o.child("sound"));
        v.weight = o.number("weight", 1.0, 0.0, 1000.0, "");
        v.gainDb = o.number("gain_db", 0.0, -144.0, 24.0, "dB");
        v.rootNote = int(o.integer("root_note", -1, 0, 127));
        return v;
    }

    BankDesc parseBank(const Json& value, const std::string& at, const BankSet& set) {
        const ObjectView v(m_context, value, at,
                           {"id",
                            "variations",
                            "parts",
                            "scatter",
                            "selection",
                            "avoid_last",
                            "memory",
                            "reset_timeout_s",
                            "pitch_semitones",
                            "gain_db",
                            "offset_s",
                            "pan",
                            "base_gain_db",
                            "bus",
                            "group",
                            "max_voices",
                            "steal",
                            "priority",
                            "steal_fade_ms",
                            "cooldown_s",
                            "emitter_cooldown_s",
                            "rate_limit",
                            "quantize",
                            "transpose"},
                           "a bank");
        BankDesc bank;
        bank.id = v.requiredString("id", "a bank id");
        if (v.has("parts") && v.has("scatter"))
            m_context.expected(v.child("scatter"), "either 'parts' or 'scatter' in one bank", "both");
        bank.kind = v.has("parts")     ? BankKind::MultiPart
                    : v.has("scatter") ? BankKind::Scatter
                                       : BankKind::OneShot;
        if (bank.kind == BankKind::MultiPart) {
            const ObjectView p(m_context, *v.find("parts"), v.child("parts"), {"start", "loop", "stop"},
                               "parts");
            if (!p.has("loop"))
                m_context.expected(p.child("loop"), "a sound id (required key 'loop')", "nothing");
            bank.parts.loop = sound(*p.find("loop"), p.child("loop"));
            if (p.has("start")) bank.parts.start = sound(*p.find("start"), p.child("start"));
            if (p.has("stop")) bank.parts.stop = sound(*p.find("stop"), p.child("stop"));
            if (v.has("variations"))
                m_context.expected(v.child("variations"),
                                   "no variations in a multi-part bank (its sounds are 'parts')",
                                   "variations");
        } else {
            const Json* variations = v.array("variations", "variations");
            if (!variations || variations->empty())
                m_context.expected(v.child("variations"), "at least one variation",
                                   variations ? "array of 0" : "nothing");
            for (size_t i = 0; i < variations->size(); ++i)
                bank.variations.push_back(
                    variation((*variations)[i], v.child("variations") + "/" + std::to_string(i)));
        }
        if (bank.kind == BankKind::Scatter) {
            const ObjectView s(m_context, *v.find("scatter"), v.child("scatter"),
                               {"interval_s", "density", "count"}, "a scatterer");
            const UniformRange interval = range(s, "interval_s", 0.001, 3600.0, "seconds");
            if (!s.has("interval_s"))
                m_context.expected(s.child("interval_s"), "[min, max] seconds (required key 'interval_s')",
                                   "nothing");
            bank.scatter.minIntervalFrames = std::max<int64_t>(1, secondsToFrames(interval.minValue));
            bank.scatter.maxIntervalFrames =
                std::max(bank.scatter.minIntervalFrames, secondsToFrames(interval.maxValue));
            bank.scatter.density = s.number("density", 1.0, 0.0, 1.0, "");
            bank.scatter.count = int(s.integer("count", 0, 0, 1000000));
        }
        bank.selection = SelectionMode(v.choice("selection", 1, kSelectionNames));
        bank.avoidLastN = int(v.integer("avoid_last", bank.variations.size() > 1 ? 1 : 0, 0, 999));
        bank.memory = BankMemory(v.choice("memory", 0, kMemoryNames));
        if (v.has("reset_timeout_s"))
            bank.resetTimeoutFrames = secondsToFrames(v.number("reset_timeout_s", 0.0, 0.0, 1e7, "seconds"));
        bank.pitchSemitones = range(v, "pitch_semitones", -24.0, 24.0, "semitones");
        bank.gainDb = range(v, "gain_db", -144.0, 24.0, "dB");
        bank.offsetSeconds = range(v, "offset_s", 0.0, 60.0, "seconds");
        bank.pan = range(v, "pan", -1.0, 1.0, "");
        bank.baseGainDb = v.number("base_gain_db", 0.0, -144.0, 24.0, "dB");
        bank.busId = v.string("bus", "master", "a bus id");
        if (std::find(m_busIds.begin(), m_busIds.end(), bank.busId) == m_busIds.end())
            scene::failUnknownName(m_context, v.child("bus"), "the id of a bus in /buses or \"master\"",
                                   bank.busId, m_busIds);
        if (m_instance) {
            const auto bus = m_instance->buses.find(bank.busId);
            if (bus == m_instance->buses.end())
                scene::failUnknownName(m_context, v.child("bus"), "the id of a bus in /buses or \"master\"",
                                       bank.busId, m_busIds);
            bank.bus = bus->second;
        }
        if (v.has("group")) {
            const std::string group = v.requiredString("group", "a group id");
            std::vector<std::string> groupIds;
            for (size_t g = 0; g < set.groups.size(); ++g) {
                groupIds.push_back(set.groups[g].id);
                if (set.groups[g].id == group) bank.group = int(g);
            }
            if (bank.group < 0)
                scene::failUnknownName(m_context, v.child("group"), "the id of a group in /banks/groups",
                                       group, groupIds);
        }
        bank.maxVoices = int(v.integer("max_voices", 0, 0, 4096));
        bank.steal = StealPolicy(v.choice("steal", 0, kStealNames));
        bank.priority = int(v.integer("priority", 0, -1000, 1000));
        bank.stealFadeFrames = secondsToFrames(v.number("steal_fade_ms", 5.0, 0.0, 1000.0, "ms") / 1000.0);
        bank.cooldownFrames = secondsToFrames(v.number("cooldown_s", 0.0, 0.0, 3600.0, "seconds"));
        bank.emitterCooldownFrames =
            secondsToFrames(v.number("emitter_cooldown_s", 0.0, 0.0, 3600.0, "seconds"));
        if (const Json* rate = v.find("rate_limit")) {
            const ObjectView r(m_context, *rate, v.child("rate_limit"),
                               {"max", "window_s", "overflow", "queue"}, "a rate limit");
            bank.rateLimit.maxTriggers = int(r.integer("max", 0, 1, 100000));
            if (!r.has("max"))
                m_context.expected(r.child("max"), "an integer >= 1 (required key 'max')", "nothing");
            bank.rateLimit.windowFrames =
                std::max<int64_t>(1, secondsToFrames(r.number("window_s", 1.0, 0.001, 3600.0, "seconds")));
            bank.rateLimit.overflow = RateOverflow(r.choice("overflow", 0, kOverflowNames));
            bank.rateLimit.queueCapacity = int(r.integer("queue", 16, 0, 4096));
        }
        bank.quantize = BankQuantize(v.choice("quantize", 0, kQuantizeNames));
        bank.transpose = BankTranspose(v.choice("transpose", 0, kTransposeNames));
        return bank;
    }

    BankScriptEvent parseEvent(const Json& value, const std::string& at, const BankSet& set) {
        const ObjectView v(m_context, value, at, {"time_s", "frame", "trigger", "release", "emitter"},
                           "a bank trigger");
        BankScriptEvent event;
        event.pointer = at;
        if (v.has("time_s") == v.has("frame"))
            m_context.expected(at, "exactly one of 'time_s' and 'frame'",
                               v.has("time_s") ? "both" : "neither");
        event.frame = v.has("frame") ? v.integer("frame", 0, 0, std::numeric_limits<int64_t>::max() / 4)
                                     : secondsToFrames(v.number("time_s", 0.0, 0.0, 1e7, "seconds"));
        if (v.has("trigger") == v.has("release"))
            m_context.expected(at, "exactly one of 'trigger' and 'release'",
                               v.has("trigger") ? "both" : "neither");
        event.release = v.has("release");
        const std::string key = event.release ? "release" : "trigger";
        const std::string id = v.requiredString(key, "a bank id");
        event.bank = set.findBank(id);
        if (event.bank < 0) {
            std::vector<std::string> names;
            for (const auto& b : set.banks)
                names.push_back(b.id);
            scene::failUnknownName(m_context, v.child(key),
                                   "the id of a bank (one of " + scene::joinNames(names) + ")", id, names);
        }
        event.emitter = v.string("emitter", "", "an emitter name");
        return event;
    }
};

// The banks' part of a running scene.
class BankSceneExtension final : public SceneExtension {
public:
    BankSceneExtension(Engine& engine, std::shared_ptr<const BankSet> set)
        : m_output(engine), m_set(std::move(set)) {}

    Result<void> init() {
        auto player = BankPlayer::create(m_set, m_output, BankPlayerConfig{.recordPlays = false});
        if (!player) return std::move(player).error();
        m_player = std::move(*player);
        for (const auto& event : m_set->events)
            m_emitters.push_back(m_player->emitter(event.emitter));
        return {};
    }

    void dispatch(Engine&, int64_t untilFrame) override {
        const auto& events = m_set->events;
        while (m_next < events.size() && events[m_next].frame < untilFrame) {
            const BankScriptEvent& event = events[m_next];
            if (event.release)
                m_player->release(event.bank, m_emitters[m_next], event.frame);
            else
                m_player->trigger(event.bank, m_emitters[m_next], event.frame);
            ++m_next;
        }
        m_player->dispatch(untilFrame);
    }

    bool finished() const override { return m_next >= m_set->events.size() && m_player->idle(); }
    BankPlayer& player() { return *m_player; }

    // {"bank": "coins", "property": "pitch_range_semitones", ...}: each grid point's value from its frame.
    int resolveParameterTarget(const SceneParameterTarget& target) override {
        BankProperty property{};
        const int bank = m_set->findBank(target.name);
        if (target.module != "bank" || bank < 0 || !parseBankProperty(target.property, property)) return -1;
        m_targets.emplace_back(bank, property);
        return int(m_targets.size()) - 1;
    }
    void driveParameterTarget(int target, double value, int64_t frame, int64_t rampFrames) override {
        const auto& [bank, property] = m_targets.at(size_t(target));
        m_player->setBankProperty(bank, property, value, frame + std::max<int64_t>(0, rampFrames));
    }

private:
    EngineBankOutput m_output;
    std::shared_ptr<const BankSet> m_set;
    std::unique_ptr<BankPlayer> m_player;
    std::vector<uint32_t> m_emitters; // per event
    size_t m_next = 0;
    std::vector<std::pair<int, BankProperty>> m_targets; // game parameter targets, by resolved index
};

} // namespace

namespace {

Result<BankSet> parseBanksSection(const SceneDesc& scene, const SceneInstance* instance,
                                  const Engine* engine) {
    const auto it = scene.sections.find("banks");
    if (it == scene.sections.end())
        return makeError(ErrorCode::SceneSchema,
                         scene.path + ": /banks: expected a banks section, found nothing");
    const SceneContext context(scene.path);
    try {
        const Json root = Json::parse(it->second);
        BankParser parser(scene, instance, engine, context);
        return parser.parse(root);
    } catch (const SceneFailure& failure) {
        return failure.error;
    } catch (const std::exception& e) {
        return makeError(ErrorCode::SceneSyntax, scene.path + ": /banks: " + e.what());
    }
}

} // namespace

Result<BankSet> parseBanks(const SceneDesc& scene, const SceneInstance& instance, const Engine& engine) {
    return parseBanksSection(scene, &instance, &engine);
}

Result<void> checkBanks(const SceneDesc& scene) {
    auto set = parseBanksSection(scene, nullptr, nullptr);
    if (!set) return std::move(set).error();
    return {};
}

namespace {

std::string plainNumber(double value) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", value);
    return text;
}

// A game parameter's bank target: a bank of the section, one of its drivable properties, curve values in
// that property's range; a rate_limit_max target needs a bank with a rate limit.
Result<void> checkBankTarget(const SceneDesc& scene, const SceneParameterTarget& target) {
    const SceneContext context(scene.path);
    try {
        auto set = parseBanksSection(scene, nullptr, nullptr);
        std::vector<std::string> ids;
        if (set)
            for (const BankDesc& b : set->banks)
                ids.push_back(b.id);
        const int bank = set ? set->findBank(target.name) : -1;
        if (bank < 0)
            context.expected(target.pointer + "/bank", "the id of a bank in /banks/banks",
                             set ? scene::foundName(target.name, ids)
                                 : scene::foundName(target.name) + " (the scene has no \"banks\" section)");
        std::vector<std::string> names;
        for (BankProperty p : {BankProperty::PitchRangeSemitones, BankProperty::GainRangeDb,
                               BankProperty::BaseGainDb, BankProperty::RateLimitMax})
            names.push_back(toString(p));
        BankProperty property{};
        if (!parseBankProperty(target.property, property))
            scene::failUnknownName(context, target.pointer + "/property",
                                   "a bank property (" + scene::joinNames(names) + ")", target.property,
                                   names);
        if (property == BankProperty::RateLimitMax && set->banks[size_t(bank)].rateLimit.maxTriggers <= 0)
            context.expected(target.pointer + "/property",
                             "a property bank '" + target.name +
                                 "' has (rate_limit_max needs its 'rate_limit')",
                             "\"rate_limit_max\" on a bank without a rate limit");
        double low = 0.0, high = 0.0;
        bankPropertyRange(property, low, high);
        const auto& points = target.curve.points();
        for (size_t i = 0; i < points.size(); ++i)
            if (!(points[i].y >= low && points[i].y <= high))
                context.expected(target.pointer + "/curve/" + std::to_string(i),
                                 "values of " + target.property + " (" + plainNumber(low) + " to " +
                                     plainNumber(high) + ")",
                                 "y " + scene::describeJson(Json(points[i].y)));
        return {};
    } catch (const SceneFailure& failure) {
        return failure.error;
    }
}

} // namespace

void registerBankSceneExtension(SceneRegistry& registry) {
    registry.registerSectionCheck("banks", checkBanks);
    registry.registerParameterTarget("bank", checkBankTarget);
    registry.registerExtension("banks",
                               [](Engine& engine, const SceneDesc& scene,
                                  const SceneInstance& instance) -> Result<std::unique_ptr<SceneExtension>> {
                                   auto set = parseBanks(scene, instance, engine);
                                   if (!set) return std::move(set).error();
                                   auto extension = std::make_unique<BankSceneExtension>(
                                       engine, std::make_shared<const BankSet>(std::move(*set)));
                                   if (auto ok = extension->init(); !ok) return std::move(ok).error();
                                   return std::unique_ptr<SceneExtension>(std::move(extension));
                               });
}

void registerBankSceneExtension() {
    static const bool registered = (registerBankSceneExtension(SceneRegistry::global()), true);
    (void)registered;
}

BankPlayer* findBankPlayer(const SceneInstance& instance) {
    for (const auto& extension : instance.extensions)
        if (auto* banks = dynamic_cast<BankSceneExtension*>(extension.get())) return &banks->player();
    return nullptr;
}

} // namespace segue::music
