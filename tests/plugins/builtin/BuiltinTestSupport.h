#pragma once
// Helpers of the built-in plug-ins' tests: an active instance of a built-in and an OfflineRunner on it.

#include "../../../plugins/builtin/common/Builtin.h"
#include "../../../plugins/builtin/common/OfflineRunner.h"
#include "segue/plugins/PluginHost.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace segue::test {

struct ActiveBuiltin {
    std::unique_ptr<plugins::PluginInstance> instance;
    std::unique_ptr<builtin::OfflineRunner> runner;

    uint32_t paramId(const std::string& name) const {
        const plugins::ParamDesc* p = instance->findParam(name);
        REQUIRE(p != nullptr);
        return p->id;
    }
};

// Creates built-in `id`, sets `params` (by name), optionally loads `state`, activates it at `rate` for
// blocks up to `maxFrames`.
inline ActiveBuiltin activeBuiltin(const std::string& id,
                                   const std::vector<std::pair<std::string, double>>& params,
                                   double rate = 48000.0, uint32_t maxFrames = 512,
                                   const std::string& state = "") {
    ActiveBuiltin b;
    Result<std::unique_ptr<plugins::PluginInstance>> created =
        plugins::PluginRegistry::global().instantiate(id);
    REQUIRE(created);
    b.instance = std::move(*created);
    if (!state.empty()) {
        Result<void> loaded = b.instance->loadState(state);
        INFO((loaded ? std::string() : loaded.error().message));
        REQUIRE(loaded);
    }
    std::vector<std::pair<uint32_t, double>> values;
    for (const auto& [name, value] : params)
        values.emplace_back(b.paramId(name), value);
    b.instance->setParams(values);
    REQUIRE(b.instance->activate(rate, 1, maxFrames));
    b.runner =
        std::make_unique<builtin::OfflineRunner>(b.instance->plugin(), uint32_t(b.instance->inputChannels()),
                                                 uint32_t(b.instance->outputChannels()), maxFrames);
    return b;
}

inline double peakOf(const std::vector<float>& x, size_t from = 0, size_t to = SIZE_MAX) {
    double peak = 0.0;
    for (size_t i = from; i < std::min(to, x.size()); ++i)
        peak = std::max(peak, double(std::fabs(x[i])));
    return peak;
}
inline double rmsOf(const std::vector<float>& x, size_t from, size_t to) {
    double sum = 0.0;
    for (size_t i = from; i < to; ++i)
        sum += double(x[i]) * double(x[i]);
    return std::sqrt(sum / double(to - from));
}
inline double toDb(double gain) {
    return 20.0 * std::log10(gain);
}

} // namespace segue::test
