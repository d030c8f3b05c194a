// The lilv world and the scan: what each installed LV2 plug-in is and whether Segue can host it.
#include "Lv2Internal.h"

#include <lv2/atom/atom.h>
#include <lv2/buf-size/buf-size.h>
#include <lv2/core/lv2.h>
#include <lv2/log/log.h>
#include <lv2/midi/midi.h>
#include <lv2/parameters/parameters.h>
#include <lv2/port-props/port-props.h>
#include <lv2/state/state.h>
#include <lv2/units/units.h>
#include <lv2/worker/worker.h>

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace segue::plugins::lv2 {

const char* toString(Lv2Kind kind) noexcept {
    switch (kind) {
    case Lv2Kind::Instrument:
        return "instrument";
    case Lv2Kind::Effect:
        return "effect";
    case Lv2Kind::MidiEffect:
        return "midi-effect";
    }
    return "?";
}

// ---- URID map ----

UridMap& UridMap::global() {
    static UridMap map;
    return map;
}

UridMap::UridMap() {
    m_map.handle = this;
    m_map.map = [](LV2_URID_Map_Handle h, const char* uri) { return static_cast<UridMap*>(h)->map(uri); };
    m_unmap.handle = this;
    m_unmap.unmap = [](LV2_URID_Unmap_Handle h, LV2_URID urid) {
        return static_cast<UridMap*>(h)->unmap(urid);
    };
}

LV2_URID UridMap::map(const char* uri) {
    if (!uri) return 0;
    std::lock_guard<std::mutex> lock(m_mutex);
    const auto it = m_ids.find(uri);
    if (it != m_ids.end()) return it->second;
    m_uris.emplace_back(uri);
    const LV2_URID id = LV2_URID(m_uris.size());
    m_ids.emplace(m_uris.back(), id);
    return id;
}

const char* UridMap::unmap(LV2_URID urid) {
    std::lock_guard<std::mutex> lock(m_mutex);
    return urid >= 1 && urid <= m_uris.size() ? m_uris[urid - 1].c_str() : nullptr;
}

// ---- features ----

const std::vector<std::string>& supportedFeatures() {
    static const std::vector<std::string> features{LV2_URID__map,
                                                   LV2_URID__unmap,
                                                   LV2_OPTIONS__options,
                                                   LV2_BUF_SIZE__boundedBlockLength,
                                                   LV2_WORKER__schedule,
                                                   LV2_LOG__log,
                                                   LV2_STATE__mapPath,
                                                   LV2_STATE__freePath,
                                                   LV2_STATE__loadDefaultState,
                                                   LV2_CORE__isLive,
                                                   LV2_CORE__inPlaceBroken, // never connected in place
                                                   LV2_CORE__hardRTCapable,
                                                   "http://lv2plug.in/ns/ext/state#threadSafeRestore"};
    return features;
}

bool featureSupported(const std::string& uri) {
    const auto& f = supportedFeatures();
    return std::find(f.begin(), f.end(), uri) != f.end();
}

namespace {

const std::vector<std::string> kSupportedOptions{
    LV2_PARAMETERS__sampleRate, LV2_BUF_SIZE__minBlockLength, LV2_BUF_SIZE__maxBlockLength,
    LV2_BUF_SIZE__nominalBlockLength, LV2_BUF_SIZE__sequenceSize};

std::string takeString(LilvNode* node) {
    std::string s = node && lilv_node_as_string(node) ? lilv_node_as_string(node) : "";
    lilv_node_free(node);
    return s;
}

std::vector<std::string> strings(LilvNodes* nodes) {
    std::vector<std::string> out;
    if (!nodes) return out;
    LILV_FOREACH(nodes, i, nodes) out.emplace_back(lilv_node_as_string(lilv_nodes_get(nodes, i)));
    lilv_nodes_free(nodes);
    std::sort(out.begin(), out.end());
    return out;
}

std::string filePath(const LilvNode* uri) {
    if (!uri || !lilv_node_is_uri(uri)) return {};
    char* path = lilv_file_uri_parse(lilv_node_as_uri(uri), nullptr);
    std::string s = path ? path : "";
    lilv_free(path);
    return s;
}

double numberOr(const LilvNode* node, double fallback) {
    if (!node) return fallback;
    if (lilv_node_is_float(node) || lilv_node_is_int(node)) {
        const double v = double(lilv_node_as_float(node));
        return std::isfinite(v) ? v : fallback;
    }
    return fallback;
}

bool isInstrumentClass(const World& w, const LilvPlugin* plugin) {
    const LilvPluginClass* cls = lilv_plugin_get_class(plugin);
    const LilvPluginClasses* all = lilv_world_get_plugin_classes(w.world);
    for (int depth = 0; cls && depth < 8; ++depth) {
        if (lilv_node_equals(lilv_plugin_class_get_uri(cls), w.instrumentClass)) return true;
        const LilvNode* parent = lilv_plugin_class_get_parent_uri(cls);
        cls = parent ? lilv_plugin_classes_get_by_uri(all, parent) : nullptr;
    }
    return false;
}

void refuse(Lv2PluginInfo& info, const std::string& why) {
    if (!info.supported) return; // keep the first reason
    info.supported = false;
    info.unsupportedReason = why;
}

Lv2Param describeControl(World& w, const LilvPlugin* plugin, const LilvPort* port, uint32_t index) {
    Lv2Param p;
    p.portIndex = index;
    p.symbol = lilv_node_as_string(lilv_port_get_symbol(plugin, port));
    p.name = takeString(lilv_port_get_name(plugin, port));
    LilvNode *def = nullptr, *min = nullptr, *max = nullptr;
    lilv_port_get_range(plugin, port, &def, &min, &max);
    p.minValue = numberOr(min, 0.0);
    p.maxValue = numberOr(max, 1.0);
    p.defaultValue = numberOr(def, p.minValue);
    lilv_node_free(def);
    lilv_node_free(min);
    lilv_node_free(max);
    p.integer = lilv_port_has_property(plugin, port, w.integer);
    p.toggled = lilv_port_has_property(plugin, port, w.toggled);
    p.enumeration = lilv_port_has_property(plugin, port, w.enumeration);
    p.logarithmic = lilv_port_has_property(plugin, port, w.logarithmic);
    p.automatable = !lilv_port_has_property(plugin, port, w.notAutomatic) &&
                    !lilv_port_has_property(plugin, port, w.expensive);
    if (LilvNodes* units = lilv_port_get_value(plugin, port, w.unitUnit)) {
        const LilvNode* unit = lilv_nodes_get_first(units);
        if (unit && lilv_node_is_uri(unit)) {
            if (LilvNode* symbol = lilv_world_get(w.world, unit, w.unitSymbol, nullptr))
                p.unit = takeString(symbol);
        } else if (unit && lilv_node_is_string(unit)) {
            p.unit = lilv_node_as_string(unit);
        }
        lilv_nodes_free(units);
    }
    if (p.unit.size() > 15) p.unit.resize(15);
    if (LilvScalePoints* points = lilv_port_get_scale_points(plugin, port)) {
        LILV_FOREACH(scale_points, i, points) {
            const LilvScalePoint* sp = lilv_scale_points_get(points, i);
            Lv2ScalePoint point;
            point.value = numberOr(lilv_scale_point_get_value(sp), 0.0);
            point.label = lilv_node_as_string(lilv_scale_point_get_label(sp));
            p.scalePoints.push_back(point);
        }
        lilv_scale_points_free(points);
        std::sort(p.scalePoints.begin(), p.scalePoints.end(),
                  [](const Lv2ScalePoint& a, const Lv2ScalePoint& b) { return a.value < b.value; });
    }
    // Sanitise: toggles are 0..1 steps; whole bounds for integers; a default inside the range.
    if (p.toggled) p.minValue = 0.0, p.maxValue = 1.0, p.integer = true;
    // An enumeration whose points are whole numbers is stepped; one with fractional points (mda's 0, 1/3,
    // 2/3, 1) stays continuous, its points named.
    if (p.enumeration && !p.scalePoints.empty() &&
        std::all_of(p.scalePoints.begin(), p.scalePoints.end(),
                    [](const Lv2ScalePoint& s) { return s.value == std::floor(s.value); }))
        p.integer = true;
    if (p.integer) {
        p.minValue = std::ceil(p.minValue);
        p.maxValue = std::floor(p.maxValue);
        p.defaultValue = std::round(p.defaultValue);
    }
    if (!(p.maxValue > p.minValue)) p.maxValue = p.minValue + 1.0;
    p.defaultValue = std::clamp(p.defaultValue, p.minValue, p.maxValue);
    if (p.enumeration && p.integer && p.maxValue - p.minValue <= 256.0) {
        bool complete = true;
        std::vector<std::string> labels;
        for (double v = p.minValue; v <= p.maxValue && complete; v += 1.0) {
            const auto it = std::find_if(p.scalePoints.begin(), p.scalePoints.end(),
                                         [&](const Lv2ScalePoint& s) { return s.value == v; });
            complete = it != p.scalePoints.end() && !it->label.empty() &&
                       std::find(labels.begin(), labels.end(), it->label) == labels.end();
            if (complete) labels.push_back(it->label);
        }
        p.enumComplete = complete;
    }
    return p;
}

Lv2PluginInfo describePlugin(World& w, const LilvPlugin* plugin) {
    Lv2PluginInfo info;
    info.uri = lilv_node_as_uri(lilv_plugin_get_uri(plugin));
    info.id = std::string(kIdPrefix) + info.uri;
    info.name = takeString(lilv_plugin_get_name(plugin));
    if (info.name.empty()) info.name = info.uri;
    info.author = takeString(lilv_plugin_get_author_name(plugin));
    if (const LilvPluginClass* cls = lilv_plugin_get_class(plugin))
        info.className = lilv_node_as_string(lilv_plugin_class_get_label(cls));
    info.bundlePath = filePath(lilv_plugin_get_bundle_uri(plugin));
    info.binaryPath = filePath(lilv_plugin_get_library_uri(plugin));
    info.requiredFeatures = strings(lilv_plugin_get_required_features(plugin));
    info.optionalFeatures = strings(lilv_plugin_get_optional_features(plugin));
    info.extensions = strings(lilv_plugin_get_extension_data(plugin));
    info.hasState = std::find(info.extensions.begin(), info.extensions.end(), LV2_STATE__interface) !=
                    info.extensions.end();
    info.hasWorker = std::find(info.extensions.begin(), info.extensions.end(), LV2_WORKER__interface) !=
                     info.extensions.end();

    if (info.binaryPath.empty()) refuse(info, "no binary (lv2:binary missing)");
    for (const std::string& f : info.requiredFeatures)
        if (!featureSupported(f)) refuse(info, "requires feature " + f + ", which Segue does not provide");
    for (const std::string& o : strings(lilv_plugin_get_value(plugin, w.requiredOption)))
        if (std::find(kSupportedOptions.begin(), kSupportedOptions.end(), o) == kSupportedOptions.end())
            refuse(info, "requires option " + o + ", which Segue does not provide");

    const uint32_t count = lilv_plugin_get_num_ports(plugin);
    for (uint32_t i = 0; i < count; ++i) {
        const LilvPort* port = lilv_plugin_get_port_by_index(plugin, i);
        const bool in = lilv_port_is_a(plugin, port, w.inputPort);
        const bool out = lilv_port_is_a(plugin, port, w.outputPort);
        const std::string symbol = lilv_node_as_string(lilv_port_get_symbol(plugin, port));
        if (lilv_port_is_a(plugin, port, w.audioPort)) {
            (in ? info.ports.audioIn : info.ports.audioOut) += 1;
        } else if (lilv_port_is_a(plugin, port, w.controlPort)) {
            if (in) {
                info.ports.controlIn += 1;
                info.params.push_back(describeControl(w, plugin, port, i));
            } else {
                info.ports.controlOut += 1;
                if (lilv_port_has_property(plugin, port, w.reportsLatency) ||
                    lilv_port_has_property(plugin, port, w.latencyDesignation))
                    info.latencyPort = int(i);
            }
        } else if (lilv_port_is_a(plugin, port, w.cvPort)) {
            (in ? info.ports.cvIn : info.ports.cvOut) += 1;
        } else if (lilv_port_is_a(plugin, port, w.atomPort)) {
            (in ? info.ports.atomIn : info.ports.atomOut) += 1;
            if (in && lilv_port_supports_event(plugin, port, w.midiEvent)) info.ports.midiIn = true;
        } else if (!lilv_port_has_property(plugin, port, w.connectionOptional)) {
            refuse(info, "port '" + symbol +
                             "' has a type Segue does not host (only audio, control, CV and atom ports)");
        }
        if (!in && !out) refuse(info, "port '" + symbol + "' is neither an input nor an output");
    }
    if (info.latencyPort < 0)
        if (const LilvPort* lp =
                lilv_plugin_get_port_by_designation(plugin, w.outputPort, w.latencyDesignation))
            if (lilv_port_is_a(plugin, lp, w.controlPort))
                info.latencyPort = int(lilv_port_get_index(plugin, lp));
    const bool instrumentClass = isInstrumentClass(w, plugin);
    if (info.ports.midiIn && (info.ports.audioIn == 0 || instrumentClass))
        info.kind = Lv2Kind::Instrument;
    else if (info.ports.midiIn)
        info.kind = Lv2Kind::MidiEffect;
    else if (info.ports.audioIn > 0)
        info.kind = Lv2Kind::Effect;
    else
        info.kind = Lv2Kind::Instrument, info.generator = true;
    if (info.ports.audioOut == 0)
        refuse(info, "no audio output (analysers and MIDI-only plug-ins are not hosted)");
    if (info.ports.audioOut > 8 || info.ports.audioIn > 8)
        refuse(info, "more than 8 audio inputs or outputs");
    return info;
}

} // namespace

World::~World() {
    if (!world) return;
    for (LilvNode* n : {audioPort,      controlPort,    cvPort,
                        atomPort,       inputPort,      outputPort,
                        midiEvent,      reportsLatency, latencyDesignation,
                        integer,        toggled,        enumeration,
                        logarithmic,    notAutomatic,   expensive,
                        unitUnit,       unitSymbol,     connectionOptional,
                        requiredOption, instrumentClass})
        lilv_node_free(n);
    lilv_world_free(world);
}

World& world() {
    static World w;
    static std::once_flag once;
    std::call_once(once, [] {
        w.world = lilv_world_new();
        lilv_world_load_all(w.world); // LV2_PATH, else lilv's default folders
        const auto uri = [](const char* u) { return lilv_new_uri(w.world, u); };
        w.audioPort = uri(LV2_CORE__AudioPort);
        w.controlPort = uri(LV2_CORE__ControlPort);
        w.cvPort = uri(LV2_CORE__CVPort);
        w.atomPort = uri(LV2_ATOM__AtomPort);
        w.inputPort = uri(LV2_CORE__InputPort);
        w.outputPort = uri(LV2_CORE__OutputPort);
        w.midiEvent = uri(LV2_MIDI__MidiEvent);
        w.reportsLatency = uri(LV2_CORE__reportsLatency);
        w.latencyDesignation = uri(LV2_CORE__latency);
        w.integer = uri(LV2_CORE__integer);
        w.toggled = uri(LV2_CORE__toggled);
        w.enumeration = uri(LV2_CORE__enumeration);
        w.logarithmic = uri(LV2_PORT_PROPS__logarithmic);
        w.notAutomatic = uri(LV2_PORT_PROPS__notAutomatic);
        w.expensive = uri(LV2_PORT_PROPS__expensive);
        w.unitUnit = uri(LV2_UNITS__unit);
        w.unitSymbol = uri(LV2_UNITS__symbol);
        w.connectionOptional = uri(LV2_CORE__connectionOptional);
        w.requiredOption = uri(LV2_OPTIONS__requiredOption);
        w.instrumentClass = uri(LV2_CORE__InstrumentPlugin);

        std::string only = std::getenv(kOnlyEnv) ? std::getenv(kOnlyEnv) : "";
        if (only.rfind(kIdPrefix, 0) == 0) only = only.substr(std::strlen(kIdPrefix));
        const LilvPlugins* plugins = lilv_world_get_all_plugins(w.world);
        LILV_FOREACH(plugins, i, plugins) {
            const LilvPlugin* plugin = lilv_plugins_get(plugins, i);
            if (!only.empty() && only != lilv_node_as_uri(lilv_plugin_get_uri(plugin))) continue;
            Entry e;
            e.plugin = plugin;
            e.info = describePlugin(w, plugin);
            w.entries.push_back(std::move(e));
        }
        std::sort(w.entries.begin(), w.entries.end(),
                  [](const Entry& a, const Entry& b) { return a.info.uri < b.info.uri; });
        for (Entry& e : w.entries) {
            const Lv2PluginInfo& info = e.info;
            if (info.kind == Lv2Kind::Instrument)
                e.featureStrings.push_back(info.generator ? "generator" : "synthesizer");
            e.featureStrings.push_back("lv2");
            e.featureStrings.push_back(info.ports.audioOut == 1 ? "mono" : "stereo");
            for (const std::string& s : e.featureStrings)
                e.features.push_back(s.c_str());
            e.features.push_back(nullptr);
            e.descriptor.abi = SEGUE_PLUGIN_VERSION_INIT;
            e.descriptor.id = info.id.c_str();
            e.descriptor.name = info.name.c_str();
            e.descriptor.vendor = info.author.empty() ? "LV2" : info.author.c_str();
            e.descriptor.version = "lv2";
            e.descriptor.description = info.className.c_str();
            e.descriptor.kind = info.kind == Lv2Kind::Instrument   ? SEGUE_PLUGIN_INSTRUMENT
                                : info.kind == Lv2Kind::MidiEffect ? SEGUE_PLUGIN_TRANSFORMER
                                                                   : SEGUE_PLUGIN_EFFECT;
            e.descriptor.features = e.features.data();
        }
    });
    return w;
}

const std::vector<Lv2PluginInfo>& scanPlugins() {
    static std::vector<Lv2PluginInfo> infos = [] {
        std::vector<Lv2PluginInfo> out;
        for (const Entry& e : world().entries)
            out.push_back(e.info);
        return out;
    }();
    return infos;
}

const Lv2PluginInfo* findPlugin(const std::string& uriOrId) {
    const std::string uri =
        uriOrId.rfind(kIdPrefix, 0) == 0 ? uriOrId.substr(std::strlen(kIdPrefix)) : uriOrId;
    for (const Lv2PluginInfo& info : scanPlugins())
        if (info.uri == uri) return &info;
    return nullptr;
}

std::string checkBinaryLoads(const Lv2PluginInfo& info) {
    void* handle = dlopen(info.binaryPath.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        return std::string("dlopen(RTLD_NOW) of ") + info.binaryPath + " failed: " + (why ? why : "?");
    }
    using DescriptorFunction = const LV2_Descriptor* (*)(uint32_t);
    const auto function = reinterpret_cast<DescriptorFunction>(dlsym(handle, "lv2_descriptor"));
    std::string problem;
    if (!function) {
        problem = info.binaryPath + " has no symbol lv2_descriptor";
    } else {
        bool found = false;
        for (uint32_t i = 0; i < 4096 && !found; ++i) {
            const LV2_Descriptor* d = function(i);
            if (!d) break;
            found = d->URI && info.uri == d->URI;
        }
        if (!found) problem = info.binaryPath + " does not describe " + info.uri;
    }
    dlclose(handle);
    return problem;
}

} // namespace segue::plugins::lv2
