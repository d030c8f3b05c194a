#include "segue/core/scene/SceneJson.h"

#include "nodes/BuiltinNodes.h"
#include "segue/core/MessageText.h"

#include <algorithm>
#include <limits>

namespace segue::scene {

using nodes::escapePointerToken;
using nodes::formatNumber;

std::string describeJson(const Json& value) {
    switch (value.type()) {
    case Json::value_t::null:
        return "null";
    case Json::value_t::boolean:
        return value.get<bool>() ? "boolean true" : "boolean false";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
        return "integer " + value.dump();
    case Json::value_t::number_float:
        return "number " + formatNumber(value.get<double>());
    case Json::value_t::string: // cut on a character boundary; never dump(), which throws on a cut character
        return "string " + quotedText(value.get_ref<const std::string&>(), 60);
    case Json::value_t::array:
        return "array of " + std::to_string(value.size());
    case Json::value_t::object:
        return "object";
    default:
        return "a value";
    }
}

namespace {
// The characters of `text` (a stray byte is one): edit distances count characters, not bytes, so a typo
// in a CJK or Hebrew id is one edit like a typo in "kick".
std::vector<std::string_view> characters(const std::string& text) {
    std::vector<std::string_view> out;
    for (size_t i = 0; i < text.size();) {
        const size_t n = std::max<size_t>(1, utf8SequenceLength(text, i));
        out.push_back(std::string_view(text).substr(i, n));
        i += n;
    }
    return out;
}

size_t editDistance(const std::string& textA, const std::string& textB) {
    const std::vector<std::string_view> a = characters(textA);
    const std::vector<std::string_view> b = characters(textB);
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j)
        row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0u : 1u)});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::string withUnit(const std::string& unit) {
    return unit.empty() ? "" : " (" + unit + ")";
}
} // namespace

std::string closestName(const std::string& name, const std::vector<std::string>& candidates) {
    std::string best;
    size_t bestDistance = 3;
    for (const std::string& c : candidates) {
        const size_t d = editDistance(name, c);
        if (d < bestDistance) bestDistance = d, best = c;
    }
    return best;
}

std::string joinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names)
        out += (out.empty() ? "" : ", ") + n;
    return out;
}

void SceneContext::fail(const std::string& pointer, const std::string& text) const {
    throw SceneFailure{makeError(ErrorCode::SceneSchema,
                                 m_file + ": " + (pointer.empty() ? "(root)" : pointer) + ": " + text)};
}

ObjectView::ObjectView(const SceneContext& context, const Json& value, std::string pointer,
                       const std::vector<std::string>& allowed, const std::string& what)
    : m_context(context), m_value(value), m_pointer(std::move(pointer)) {
    if (!value.is_object()) context.expected(m_pointer, what + " (object)", describeJson(value));
    for (const auto& item : value.items()) {
        if (std::find(allowed.begin(), allowed.end(), item.key()) != allowed.end()) continue;
        std::string text = "unknown key '" + item.key() + "'; expected one of " + joinNames(allowed);
        const std::string suggestion = closestName(item.key(), allowed);
        if (!suggestion.empty()) text += " (did you mean '" + suggestion + "'?)";
        context.fail(child(item.key()), text);
    }
}

std::string ObjectView::child(const std::string& key) const {
    return m_pointer + "/" + escapePointerToken(key);
}

const Json* ObjectView::find(const std::string& key) const {
    const auto it = m_value.find(key);
    return it == m_value.end() ? nullptr : &*it;
}

std::string ObjectView::requiredString(const std::string& key, const std::string& what) const {
    const Json* v = find(key);
    if (!v) m_context.expected(child(key), what + " (required key '" + key + "')", "nothing");
    if (!v->is_string() || v->get_ref<const std::string&>().empty())
        m_context.expected(child(key), what + " (non-empty string)", describeJson(*v));
    return v->get<std::string>();
}

std::string ObjectView::string(const std::string& key, const std::string& fallback,
                               const std::string& what) const {
    const Json* v = find(key);
    if (!v) return fallback;
    if (!v->is_string() || v->get_ref<const std::string&>().empty())
        m_context.expected(child(key), what + " (non-empty string)", describeJson(*v));
    return v->get<std::string>();
}

bool ObjectView::boolean(const std::string& key, bool fallback) const {
    const Json* v = find(key);
    if (!v) return fallback;
    if (!v->is_boolean()) m_context.expected(child(key), "boolean", describeJson(*v));
    return v->get<bool>();
}

double numberValue(const SceneContext& context, const Json& value, const std::string& pointer,
                   double minValue, double maxValue, const std::string& unit) {
    const std::string range =
        "number from " + formatNumber(minValue) + " to " + formatNumber(maxValue) + withUnit(unit);
    if (!value.is_number()) context.expected(pointer, range, describeJson(value));
    const double x = value.get<double>();
    if (!(x >= minValue && x <= maxValue)) context.expected(pointer, range, describeJson(value));
    return x;
}

int64_t integerValue(const SceneContext& context, const Json& value, const std::string& pointer,
                     int64_t minValue, int64_t maxValue) {
    std::string range;
    if (minValue == std::numeric_limits<int64_t>::min())
        range = "integer";
    else if (maxValue == std::numeric_limits<int64_t>::max())
        range = "integer >= " + std::to_string(minValue);
    else
        range = "integer from " + std::to_string(minValue) + " to " + std::to_string(maxValue);
    if (!value.is_number_integer()) context.expected(pointer, range, describeJson(value));
    if (value.is_number_unsigned() && value.get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
        context.expected(pointer, range, describeJson(value));
    const int64_t x = value.get<int64_t>();
    if (x < minValue || x > maxValue) context.expected(pointer, range, describeJson(value));
    return x;
}

double ObjectView::number(const std::string& key, double fallback, double minValue, double maxValue,
                          const std::string& unit) const {
    const Json* v = find(key);
    return v ? numberValue(m_context, *v, child(key), minValue, maxValue, unit) : fallback;
}

int64_t ObjectView::integer(const std::string& key, int64_t fallback, int64_t minValue,
                            int64_t maxValue) const {
    const Json* v = find(key);
    return v ? integerValue(m_context, *v, child(key), minValue, maxValue) : fallback;
}

const Json* ObjectView::array(const std::string& key, const std::string& what) const {
    const Json* v = find(key);
    if (v && !v->is_array()) m_context.expected(child(key), what + " (array)", describeJson(*v));
    return v;
}

int ObjectView::choice(const std::string& key, int fallback, const std::vector<std::string>& choices) const {
    const Json* v = find(key);
    if (!v) return fallback;
    std::string words;
    for (const std::string& c : choices)
        words += (words.empty() ? "" : "|") + c;
    if (!v->is_string()) m_context.expected(child(key), "one of " + words, describeJson(*v));
    const auto it = std::find(choices.begin(), choices.end(), v->get_ref<const std::string&>());
    if (it == choices.end()) m_context.expected(child(key), "one of " + words, describeJson(*v));
    return int(it - choices.begin());
}

} // namespace segue::scene
