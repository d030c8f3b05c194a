#pragma once
// The bridge's internals: the process-wide lilv world, the URID map, the feature set given to every
// instance. [control] unless marked.
#include "segue/plugins/Lv2Host.h"
#include "segue_plugin/segue_plugin.h"

#include <lilv/lilv.h>
#include <lv2/options/options.h>
#include <lv2/urid/urid.h>

#include <deque>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace segue::plugins::lv2 {

// [any] Thread-safe URI <-> URID map (plug-ins map URIs on any thread; the mutex is held for a lookup
// only).
class UridMap {
public:
    static UridMap& global();
    LV2_URID map(const char* uri);
    const char* unmap(LV2_URID urid);
    LV2_URID_Map* mapFeature() { return &m_map; }
    LV2_URID_Unmap* unmapFeature() { return &m_unmap; }

private:
    UridMap();
    std::mutex m_mutex;
    std::unordered_map<std::string, LV2_URID> m_ids;
    std::deque<std::string> m_uris; // index = urid - 1; a deque keeps the c_str() stable
    LV2_URID_Map m_map{};
    LV2_URID_Unmap m_unmap{};
};

// A plug-in of the world: its info and, for a supported one, the Segue descriptor built from it.
struct Entry {
    Lv2PluginInfo info;
    const LilvPlugin* plugin = nullptr;
    segue_plugin_descriptor descriptor{};
    std::vector<const char*> features; // NULL-terminated, pointing into featureStrings
    std::vector<std::string> featureStrings;
};

struct World {
    LilvWorld* world = nullptr;
    std::vector<Entry> entries; // sorted by URI
    // Nodes used while scanning and hosting.
    LilvNode *audioPort, *controlPort, *cvPort, *atomPort, *inputPort, *outputPort, *midiEvent,
        *reportsLatency, *latencyDesignation, *integer, *toggled, *enumeration, *logarithmic, *notAutomatic,
        *expensive, *unitUnit, *unitSymbol, *connectionOptional, *requiredOption, *instrumentClass;
    ~World();
};

// [control] The world, loaded and scanned on first use. `only` (the kOnlyEnv value) limits the detailed
// scan of the factory's listing, not the list itself.
World& world();

// The option URIDs and the feature URIs the bridge supports.
bool featureSupported(const std::string& uri);

} // namespace segue::plugins::lv2
