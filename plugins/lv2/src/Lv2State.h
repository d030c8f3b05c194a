#pragma once
// The state of one LV2 instance as Segue saves it: a text of port values and the plug-in's own state
// properties (LV2 state:interface, POD and portable only), closed by an FNV-1a checksum line:
//   segue-lv2-state 1
//   plugin <URI>
//   port <symbol> <value>            one per parameter
//   prop <key URI> <type URI> <flags> <hex bytes>
//   check <16 hex digits>
//
// Threads: [control] (state save and load; the instance does not run meanwhile).
#include "Lv2Internal.h"

#include <lv2/state/state.h>

#include <string>
#include <utility>
#include <vector>

namespace segue::plugins::lv2 {

struct Lv2Prop {
    std::string key, type;
    uint32_t flags = 0;
    std::string value;
};

// The plug-in's properties through its state interface (sorted by key), and their restore.
std::vector<Lv2Prop> saveProps(const LV2_State_Interface& iface, LV2_Handle handle,
                               const LV2_Feature* const* features);
bool restoreProps(const LV2_State_Interface& iface, LV2_Handle handle, const std::vector<Lv2Prop>& props,
                  const LV2_Feature* const* features);

// The saved text for `info` with parameter values `values` (per parameter) and `props`.
std::string encodeState(const Lv2PluginInfo& info, const std::vector<double>& values,
                        const std::vector<Lv2Prop>& props);
// Parses `text`; false (nothing filled) unless it is whole, checked, and for this plug-in.
bool decodeState(const std::string& text, const Lv2PluginInfo& info,
                 std::vector<std::pair<uint32_t, double>>& values, std::vector<Lv2Prop>& props);

bool writeAll(const segue_ostream* stream, const std::string& text);
bool readAll(const segue_istream* stream, std::string& text); // at most 64 MiB

} // namespace segue::plugins::lv2
