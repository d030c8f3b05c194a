// The parameters of one LV2 instance (see Lv2Params.h).
#include "Lv2Params.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace segue::plugins::lv2 {

std::string formatValue(double v) {
    char b[48];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

Lv2Params::Lv2Params(const Lv2PluginInfo& info, uint32_t ports) : m_info(info) {
    m_controls.assign(ports, 0.0f);
    m_portParam.assign(ports, -1);
    for (size_t i = 0; i < m_info.params.size(); ++i) {
        const Lv2Param& p = m_info.params[i];
        m_values.push_back(double(float(p.defaultValue)));
        m_controls[p.portIndex] = float(p.defaultValue);
        m_portParam[p.portIndex] = int(i);
    }
}

bool Lv2Params::info(uint32_t index, segue_param_info* info) const {
    if (!info || index >= m_info.params.size()) return false;
    const Lv2Param& p = m_info.params[index];
    *info = segue_param_info{};
    info->id = p.portIndex;
    info->flags = (p.integer || p.toggled ? uint32_t(SEGUE_PARAM_STEPPED) : 0u) |
                  (p.enumComplete ? uint32_t(SEGUE_PARAM_ENUM) : 0u) |
                  (p.automatable ? uint32_t(SEGUE_PARAM_AUTOMATABLE) : 0u);
    std::snprintf(info->name, sizeof info->name, "%s", p.symbol.c_str());
    std::snprintf(info->unit, sizeof info->unit, "%s", p.unit.c_str());
    info->min_value = p.minValue;
    info->max_value = p.maxValue;
    info->default_value = double(float(p.defaultValue));
    return true;
}

bool Lv2Params::value(uint32_t id, double* value) const noexcept {
    const int i = index(id);
    if (i < 0 || !value) return false;
    *value = m_values[size_t(i)];
    return true;
}

void Lv2Params::set(uint32_t id, double value) noexcept {
    const int i = index(id);
    if (i < 0 || !std::isfinite(value)) return;
    const Lv2Param& p = m_info.params[size_t(i)];
    value = std::clamp(value, p.minValue, p.maxValue);
    if (p.integer || p.toggled) value = std::round(value);
    const float f = float(value);
    m_values[size_t(i)] = double(f);
    m_controls[p.portIndex] = f;
}

bool Lv2Params::valueToText(uint32_t id, double value, char* text, uint32_t size) const {
    const int i = index(id);
    if (i < 0 || !text || size == 0) return false;
    const Lv2Param& p = m_info.params[size_t(i)];
    std::string s;
    for (const Lv2ScalePoint& point : p.scalePoints)
        if (point.value == value && !point.label.empty()) s = point.label;
    if (s.empty()) s = formatValue(value);
    if (s.size() + 1 > size) return false;
    std::memcpy(text, s.c_str(), s.size() + 1);
    return true;
}

bool Lv2Params::textToValue(uint32_t id, const char* text, double* value) const {
    const int i = index(id);
    if (i < 0 || !text || !value) return false;
    for (const Lv2ScalePoint& point : m_info.params[size_t(i)].scalePoints)
        if (point.label == text) {
            *value = point.value;
            return true;
        }
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || !std::isfinite(v)) return false;
    *value = v;
    return true;
}

uint32_t Lv2Params::latency() const noexcept {
    if (m_info.latencyPort < 0) return 0;
    const float v = m_controls[size_t(m_info.latencyPort)];
    return std::isfinite(v) && v > 0.0f ? uint32_t(std::lround(v)) : 0u;
}

void Lv2Params::connect(LilvInstance* instance) noexcept {
    for (size_t i = 0; i < m_controls.size(); ++i)
        lilv_instance_connect_port(instance, uint32_t(i), &m_controls[i]);
}

} // namespace segue::plugins::lv2
