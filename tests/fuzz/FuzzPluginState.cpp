// Fuzz target: plug-in state bytes loaded into every built-in plug-in (the first input byte picks the
// plug-in). Garbage is rejected without a crash; state that loads saves again byte-identically
// (save -> load -> save), and every parameter stays finite and within its range.
#include "segue/plugins/PluginHost.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

namespace {

std::vector<std::unique_ptr<segue::plugins::PluginInstance>>& instances() {
    static std::vector<std::unique_ptr<segue::plugins::PluginInstance>> all = [] {
        std::vector<std::unique_ptr<segue::plugins::PluginInstance>> v;
        for (const segue_plugin_factory* factory : segue::plugins::builtinFactories()) {
            auto library = segue::plugins::PluginLibrary::fromFactory(factory);
            for (const auto& info : library->describe()) {
                auto instance = segue::plugins::PluginInstance::create(library, info.id);
                if (!instance) std::abort();
                if (!(*instance)->activate(48000.0, 1, 512)) std::abort();
                v.push_back(std::move(*instance));
            }
        }
        return v;
    }();
    return all;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    auto& all = instances();
    if (size == 0 || all.empty()) return 0;
    segue::plugins::PluginInstance& plugin = *all[data[0] % all.size()];
    const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
    if (!plugin.loadState(bytes)) return 0;
    auto saved = plugin.saveState();
    if (!saved) __builtin_trap();
    if (!plugin.loadState(*saved)) __builtin_trap();
    auto again = plugin.saveState();
    if (!again || *again != *saved) __builtin_trap();
    for (const auto& param : plugin.params()) {
        auto value = plugin.paramValue(param.id);
        if (!value || !std::isfinite(*value) || *value < param.minValue || *value > param.maxValue)
            __builtin_trap();
    }
    return 0;
}
