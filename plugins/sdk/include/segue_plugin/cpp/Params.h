#pragma once
// Parameter declarations of the C++ helper layer: a ParamSpec per parameter, and the text conversions
// segue.params/1 asks for. Header-only, C++17.
//
// Threads: specs are immutable after the plug-in's constructor; formatting is [main].

#include "segue_plugin/ext/params.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace segue::sdk {

struct ParamSpec {
    uint32_t id = 0;
    const char* name = "";  // scene key: lower case, unit in the name ("cutoff_hz")
    const char* unit = "";  // for display ("Hz", "dB", "s", "%")
    double minValue = 0.0;
    double maxValue = 1.0;
    double defaultValue = 0.0;
    uint32_t flags = SEGUE_PARAM_AUTOMATABLE; // segue_param_flags
    std::vector<const char*> valueNames;      // SEGUE_PARAM_ENUM: names of min, min + 1, ... max
    int digits = 4;                           // significant digits shown by valueToText

    bool stepped() const { return (flags & (SEGUE_PARAM_STEPPED | SEGUE_PARAM_ENUM | SEGUE_PARAM_BYPASS)) != 0; }

    // [any] The value the plug-in uses for `value`: finite, in range, whole when stepped.
    double clamp(double value) const noexcept {
        if (!std::isfinite(value)) return defaultValue;
        value = value < minValue ? minValue : (value > maxValue ? maxValue : value);
        return stepped() ? std::round(value) : value;
    }
};

// Builders, so a table of parameters reads as one line each.
inline ParamSpec numberParam(uint32_t id, const char* name, const char* unit, double minValue, double maxValue,
                             double defaultValue, int digits = 4) {
    ParamSpec p;
    p.id = id, p.name = name, p.unit = unit, p.minValue = minValue, p.maxValue = maxValue;
    p.defaultValue = defaultValue, p.digits = digits;
    return p;
}
inline ParamSpec enumParam(uint32_t id, const char* name, std::vector<const char*> names, int defaultIndex = 0) {
    ParamSpec p;
    p.id = id, p.name = name, p.minValue = 0.0, p.maxValue = double(names.size() - 1);
    p.defaultValue = double(defaultIndex);
    p.flags = SEGUE_PARAM_AUTOMATABLE | SEGUE_PARAM_STEPPED | SEGUE_PARAM_ENUM;
    p.valueNames = std::move(names);
    return p;
}
inline ParamSpec steppedParam(uint32_t id, const char* name, const char* unit, int minValue, int maxValue,
                              int defaultValue) {
    ParamSpec p = numberParam(id, name, unit, minValue, maxValue, defaultValue);
    p.flags |= SEGUE_PARAM_STEPPED;
    return p;
}
inline ParamSpec bypassParam(uint32_t id) {
    ParamSpec p = enumParam(id, "bypass", {"off", "on"}, 0);
    p.flags |= SEGUE_PARAM_BYPASS;
    return p;
}

// [main] "1.2 kHz" style text: the number with `digits` significant digits, then the unit.
inline bool valueToText(const ParamSpec& p, double value, char* text, uint32_t size) {
    if (size == 0) return false;
    value = p.clamp(value);
    int n;
    if (p.flags & SEGUE_PARAM_ENUM) {
        const size_t index = size_t(value - p.minValue);
        if (index >= p.valueNames.size()) return false;
        n = std::snprintf(text, size, "%s", p.valueNames[index]);
    } else if (p.stepped()) {
        n = std::snprintf(text, size, "%.0f%s%s", value, p.unit[0] ? " " : "", p.unit);
    } else {
        n = std::snprintf(text, size, "%.*g%s%s", p.digits, value, p.unit[0] ? " " : "", p.unit);
    }
    return n >= 0 && uint32_t(n) < size;
}

// [main] Reads a value name (enums), or a number with an optional unit after it.
inline bool textToValue(const ParamSpec& p, const char* text, double* value) {
    if (text == nullptr || value == nullptr) return false;
    if (p.flags & SEGUE_PARAM_ENUM) {
        for (size_t i = 0; i < p.valueNames.size(); ++i)
            if (std::strcmp(text, p.valueNames[i]) == 0) {
                *value = p.minValue + double(i);
                return true;
            }
    }
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || !std::isfinite(v)) return false;
    while (*end == ' ') ++end;
    if (*end != '\0' && std::strcmp(end, p.unit) != 0) return false;
    *value = p.clamp(v);
    return true;
}

} // namespace segue::sdk
