#pragma once
// Factories and the exported entry for plug-ins written with the helper layer. Header-only, C++17.
//
//   class MyGain : public segue::sdk::Plugin {
//   public:
//       static const segue_plugin_descriptor descriptor; // id, name, vendor, version, kind, features
//       explicit MyGain(const segue_host* host) : Plugin(host, &descriptor) { addParam(...); }
//       void render(const segue::sdk::AudioBlock& block) override { ... }
//   };
//   SEGUE_PLUGIN_ENTRY(segue::sdk::factoryOf<MyGain>())
//
// factoryOf<A, B, ...>() lists several plug-ins in one library. Threads: [main].

#include "segue_plugin/cpp/Plugin.h"

#include <cstring>

namespace segue::sdk {

struct PluginClass {
    const segue_plugin_descriptor* descriptor;
    Plugin* (*create)(const segue_host* host);
};

struct FactoryTable {
    segue_plugin_factory factory;
    const PluginClass* classes;
    uint32_t count;
};

namespace detail {
inline uint32_t factoryCount(const segue_plugin_factory* f) {
    return reinterpret_cast<const FactoryTable*>(f)->count;
}
inline const segue_plugin_descriptor* factoryDescriptor(const segue_plugin_factory* f, uint32_t index) {
    const auto* t = reinterpret_cast<const FactoryTable*>(f);
    return index < t->count ? t->classes[index].descriptor : nullptr;
}
inline const segue_plugin* factoryCreate(const segue_plugin_factory* f, const segue_host* host, const char* id) {
    const auto* t = reinterpret_cast<const FactoryTable*>(f);
    if (!id || !host || !segue_version_is_compatible(host->abi)) return nullptr;
    for (uint32_t i = 0; i < t->count; ++i) {
        if (std::strcmp(t->classes[i].descriptor->id, id) != 0) continue;
        Plugin* plugin = t->classes[i].create(host);
        return plugin ? plugin->abi() : nullptr;
    }
    return nullptr;
}
template <class T> Plugin* createPlugin(const segue_host* host) {
    try {
        return new T(host);
    } catch (...) {
        return nullptr;
    }
}
} // namespace detail

// [main] A static factory for the plug-in classes Ts (each with a static `descriptor`).
template <class... Ts> const segue_plugin_factory* factoryOf() {
    static const PluginClass classes[] = {{&Ts::descriptor, &detail::createPlugin<Ts>}...};
    static const FactoryTable table{
        {&detail::factoryCount, &detail::factoryDescriptor, &detail::factoryCreate}, classes, uint32_t(sizeof...(Ts))};
    return &table.factory;
}

} // namespace segue::sdk

// Defines the library's exported segue_plugin_entry around a factory expression. One per library.
#define SEGUE_PLUGIN_ENTRY(factoryExpression)                                                                \
    namespace {                                                                                              \
    bool segueEntryInit(const char*) { return true; }                                                        \
    void segueEntryDeinit() {}                                                                               \
    const void* segueEntryFactory(const char* id) {                                                          \
        if (!id || std::strcmp(id, SEGUE_PLUGIN_FACTORY_ID) != 0) return nullptr;                            \
        return (factoryExpression);                                                                          \
    }                                                                                                        \
    }                                                                                                        \
    extern "C" SEGUE_PLUGIN_EXPORT const segue_plugin_entry_t segue_plugin_entry = {                         \
        SEGUE_PLUGIN_VERSION_INIT, &segueEntryInit, &segueEntryDeinit, &segueEntryFactory};
