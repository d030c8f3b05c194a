#pragma once
// Shared bits of Segue's built-in plug-ins: each is an ordinary plug-in written against the SDK's C++
// helper layer (segue_plugin/cpp), listed by segue::plugins::builtinFactories() when linked into the host
// and built as a loadable module too (ModuleEntry.cpp).
//
// Threads: see segue_plugin/cpp/Plugin.h.

#include "segue/core/dsp/Svf.h"
#include "segue_plugin/cpp/Factory.h"
#include "segue_plugin/cpp/Smoothing.h"

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

namespace segue::builtin {

inline constexpr const char* kVendor = "Segue";
inline constexpr const char* kVersion = "1.0.0";

inline double dbToGain(double db) noexcept {
    return db <= -144.0 ? 0.0 : std::pow(10.0, db / 20.0);
}

// The factories of the built-ins (one plug-in each).
const segue_plugin_factory* synthFactory();
const segue_plugin_factory* samplerFactory();
const segue_plugin_factory* filterFactory();
const segue_plugin_factory* eqFactory();
const segue_plugin_factory* delayFactory();
const segue_plugin_factory* reverbFactory();
const segue_plugin_factory* compressorFactory();
const segue_plugin_factory* chorusFactory();
const segue_plugin_factory* driveFactory();

// [any] segue.state/1 bytes of the helper layer's format ("SGST", format 1, the id, no parameter values,
// then `extra`): what loading `extra` alone into plug-in `id` takes. The sampler's zone map travels this
// way (see sampler/SamplerPlugin.cpp); parameters keep their values.
inline std::string stateWithExtra(const std::string& id, const std::string& extra) {
    std::string out = "SGST";
    auto put32 = [&out](uint32_t v) {
        for (int i = 0; i < 4; ++i)
            out.push_back(char((v >> (8 * i)) & 0xFF));
    };
    put32(1);
    put32(uint32_t(id.size()));
    out += id;
    put32(0);
    put32(uint32_t(extra.size()));
    out += extra;
    return out;
}
inline std::string samplerState(const std::string& zoneMapJson) {
    return stateWithExtra("org.segue.sampler", zoneMapJson);
}

} // namespace segue::builtin
