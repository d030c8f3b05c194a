// The saved state of one LV2 instance (see Lv2State.h).
#include "Lv2State.h"
#include "Lv2Params.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace segue::plugins::lv2 {

namespace {

constexpr const char* kStateMagic = "segue-lv2-state 1";

uint64_t fnv64(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

std::string checkLine(const std::string& body) {
    char check[40];
    std::snprintf(check, sizeof check, "check %016" PRIx64 "\n", fnv64(body));
    return check;
}

LV2_State_Status storeProp(LV2_State_Handle handle, uint32_t key, const void* value, size_t size,
                           uint32_t type, uint32_t flags) {
    auto* props = static_cast<std::vector<Lv2Prop>*>(handle);
    UridMap& map = UridMap::global();
    const char* k = map.unmap(key);
    const char* t = map.unmap(type);
    if (!k || !t || (!value && size)) return LV2_STATE_ERR_UNKNOWN;
    Lv2Prop p{k, t, flags, std::string(static_cast<const char*>(value), size)};
    for (Lv2Prop& existing : *props)
        if (existing.key == p.key) {
            existing = p;
            return LV2_STATE_SUCCESS;
        }
    props->push_back(std::move(p));
    return LV2_STATE_SUCCESS;
}

const void* retrieveProp(LV2_State_Handle handle, uint32_t key, size_t* size, uint32_t* type,
                         uint32_t* flags) {
    const auto* props = static_cast<const std::vector<Lv2Prop>*>(handle);
    const char* k = UridMap::global().unmap(key);
    if (!k) return nullptr;
    for (const Lv2Prop& p : *props)
        if (p.key == k) {
            if (size) *size = p.value.size();
            if (type) *type = UridMap::global().map(p.type.c_str());
            if (flags) *flags = p.flags;
            return p.value.data();
        }
    return nullptr;
}

std::string hex(const std::string& bytes) {
    static const char digits[] = "0123456789abcdef";
    std::string out;
    out.reserve(bytes.size() * 2);
    for (unsigned char c : bytes)
        out += digits[c >> 4], out += digits[c & 15];
    return out;
}

bool unhex(const std::string& text, std::string& bytes) {
    if (text.size() % 2) return false;
    bytes.clear();
    const auto nibble = [](char c) {
        return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
    };
    for (size_t i = 0; i < text.size(); i += 2) {
        const int hi = nibble(text[i]), lo = nibble(text[i + 1]);
        if (hi < 0 || lo < 0) return false;
        bytes += char(hi << 4 | lo);
    }
    return true;
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> words;
    for (size_t at = 0; at <= text.size();) {
        size_t end = text.find(separator, at);
        if (end == std::string::npos) end = text.size();
        words.push_back(text.substr(at, end - at));
        at = end + 1;
    }
    return words;
}

// One "port" or "prop" line; false when it is neither or malformed.
bool decodeLine(const std::string& line, const Lv2PluginInfo& info,
                std::vector<std::pair<uint32_t, double>>& values, std::vector<Lv2Prop>& props) {
    const std::vector<std::string> words = split(line, ' ');
    if (words.size() == 3 && words[0] == "port") {
        const auto it = std::find_if(info.params.begin(), info.params.end(),
                                     [&](const Lv2Param& p) { return p.symbol == words[1]; });
        char* end = nullptr;
        const double v = std::strtod(words[2].c_str(), &end);
        if (it == info.params.end() || !end || *end || !std::isfinite(v)) return false;
        values.emplace_back(it->portIndex, v);
        return true;
    }
    if (words.size() == 5 && words[0] == "prop") {
        Lv2Prop p;
        p.key = words[1];
        p.type = words[2];
        char* end = nullptr;
        p.flags = uint32_t(std::strtoul(words[3].c_str(), &end, 10));
        if (!end || *end || !unhex(words[4], p.value)) return false;
        props.push_back(std::move(p));
        return true;
    }
    return false;
}

} // namespace

std::vector<Lv2Prop> saveProps(const LV2_State_Interface& iface, LV2_Handle handle,
                               const LV2_Feature* const* features) {
    std::vector<Lv2Prop> props;
    iface.save(handle, &storeProp, &props, LV2_STATE_IS_POD | LV2_STATE_IS_PORTABLE, features);
    std::sort(props.begin(), props.end(), [](const Lv2Prop& a, const Lv2Prop& b) { return a.key < b.key; });
    return props;
}

bool restoreProps(const LV2_State_Interface& iface, LV2_Handle handle, const std::vector<Lv2Prop>& props,
                  const LV2_Feature* const* features) {
    const LV2_State_Status status =
        iface.restore(handle, &retrieveProp, const_cast<std::vector<Lv2Prop>*>(&props),
                      LV2_STATE_IS_POD | LV2_STATE_IS_PORTABLE, features);
    return status == LV2_STATE_SUCCESS;
}

std::string encodeState(const Lv2PluginInfo& info, const std::vector<double>& values,
                        const std::vector<Lv2Prop>& props) {
    std::string text = std::string(kStateMagic) + "\nplugin " + info.uri + "\n";
    for (size_t i = 0; i < info.params.size(); ++i)
        text += "port " + info.params[i].symbol + " " + formatValue(values[i]) + "\n";
    for (const Lv2Prop& p : props)
        text += "prop " + p.key + " " + p.type + " " + std::to_string(p.flags) + " " + hex(p.value) + "\n";
    return text + checkLine(text);
}

bool decodeState(const std::string& text, const Lv2PluginInfo& info,
                 std::vector<std::pair<uint32_t, double>>& values, std::vector<Lv2Prop>& props) {
    // The checksum line closes the text and covers everything before it.
    const size_t last = text.rfind("check ");
    if (last == std::string::npos || text.empty() || text.back() != '\n') return false;
    const std::string body = text.substr(0, last);
    if (text.substr(last) != checkLine(body)) return false;
    std::vector<std::string> lines;
    for (size_t at = 0; at < body.size();) {
        const size_t end = body.find('\n', at);
        if (end == std::string::npos) return false;
        lines.push_back(body.substr(at, end - at));
        at = end + 1;
    }
    if (lines.size() < 2 || lines[0] != kStateMagic || lines[1] != "plugin " + info.uri) return false;
    for (size_t i = 2; i < lines.size(); ++i)
        if (!decodeLine(lines[i], info, values, props)) return false;
    return true;
}

bool writeAll(const segue_ostream* stream, const std::string& text) {
    if (!stream || !stream->write) return false;
    for (size_t done = 0; done < text.size();) {
        const int64_t n = stream->write(stream, text.data() + done, text.size() - done);
        if (n <= 0) return false;
        done += size_t(n);
    }
    return true;
}

bool readAll(const segue_istream* stream, std::string& text) {
    if (!stream || !stream->read) return false;
    char buffer[4096];
    for (;;) {
        const int64_t n = stream->read(stream, buffer, sizeof buffer);
        if (n < 0) return false;
        if (n == 0) return true;
        text.append(buffer, size_t(n));
        if (text.size() > (64u << 20)) return false;
    }
}

} // namespace segue::plugins::lv2
