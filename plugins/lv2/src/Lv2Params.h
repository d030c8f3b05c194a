#pragma once
// The parameters of one LV2 instance: its control input ports. Values are kept as floats (what the port
// holds) in the buffers the control ports are connected to; the parameter id is the port index.
//
// Threads: setParam [control] while inactive or [audio] in process(); the rest [any] reads.
#include "Lv2Internal.h"

#include <cstdint>
#include <vector>

namespace segue::plugins::lv2 {

class Lv2Params {
public:
    Lv2Params(const Lv2PluginInfo& info, uint32_t ports);

    int index(uint32_t id) const noexcept { return id < m_portParam.size() ? m_portParam[id] : -1; }
    bool info(uint32_t index, segue_param_info* info) const;
    bool value(uint32_t id, double* value) const noexcept;
    double valueAt(size_t index) const noexcept { return m_values[index]; }
    // Clamped to the range, rounded when stepped; ignored for an unknown id or a non-finite value.
    void set(uint32_t id, double value) noexcept;
    bool valueToText(uint32_t id, double value, char* text, uint32_t size) const;
    bool textToValue(uint32_t id, const char* text, double* value) const;
    // The latency the plug-in reports on its latency port (0 without one).
    uint32_t latency() const noexcept;
    // [control] Connects every control port to its value buffer.
    void connect(LilvInstance* instance) noexcept;

private:
    const Lv2PluginInfo& m_info;
    std::vector<double> m_values;  // per parameter
    std::vector<float> m_controls; // per port (the buffers the control ports are connected to)
    std::vector<int> m_portParam;  // port index -> parameter index, -1 = not a parameter
};

std::string formatValue(double v);

} // namespace segue::plugins::lv2
