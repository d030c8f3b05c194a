#pragma once
// A small walker over nlohmann::ordered_json that knows where it is: every value is visited together with
// its JSON pointer, objects reject keys they do not know (in file order, with a "did you mean"), and every
// failure becomes "<file>: <pointer>: expected <what>, found <what>".
//
// The scene layer's JSON walker, for the core parser and for the modules that parse a section of their own
// (music, banks, MIDI clips): [control] only. Failures are thrown as SceneFailure and caught at the
// parser's (or the module's) entry point; no exception leaves parseScene or a module's parse function.
//
// The one public header that names a third-party type: the scene format is JSON read by nlohmann_json,
// and a module extending the format walks the same values. Include it only from such a module, which
// links nlohmann_json itself (segue::core links it privately); game code never needs it.

#include "segue/core/Error.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace segue::scene {

using Json = nlohmann::ordered_json;

struct SceneFailure {
    Error error;
};

// "string \"loud\"", "integer 3", "number 2.5", "boolean true", "null", "object", "array of 2".
std::string describeJson(const Json& value);
// Closest candidate within edit distance 2, or empty.
std::string closestName(const std::string& name, const std::vector<std::string>& candidates);

class SceneContext {
public:
    explicit SceneContext(std::string file) : m_file(std::move(file)) {}
    const std::string& file() const { return m_file; }
    // "<file>: <pointer>: <text>" as a SceneSchema error.
    [[noreturn]] void fail(const std::string& pointer, const std::string& text) const;
    [[noreturn]] void expected(const std::string& pointer, const std::string& what,
                               const std::string& found) const {
        fail(pointer, "expected " + what + ", found " + found);
    }

private:
    std::string m_file;
};

// A JSON object at a pointer, with a fixed set of allowed keys.
class ObjectView {
public:
    // Fails unless `value` is an object whose keys are all in `allowed`. `what` names the object
    // ("a sound", "an event") in the type error.
    ObjectView(const SceneContext& context, const Json& value, std::string pointer,
               const std::vector<std::string>& allowed, const std::string& what);

    const std::string& pointer() const { return m_pointer; }
    std::string child(const std::string& key) const;
    const Json* find(const std::string& key) const;
    bool has(const std::string& key) const { return find(key) != nullptr; }
    const SceneContext& context() const { return m_context; }

    // Required or optional typed members; each fails with the member's pointer.
    std::string requiredString(const std::string& key, const std::string& what) const;
    std::string string(const std::string& key, const std::string& fallback, const std::string& what) const;
    bool boolean(const std::string& key, bool fallback) const;
    // Inclusive range; `unit` is appended in parentheses when not empty.
    double number(const std::string& key, double fallback, double minValue, double maxValue,
                  const std::string& unit) const;
    int64_t integer(const std::string& key, int64_t fallback, int64_t minValue, int64_t maxValue) const;
    // Members that must be arrays (absent = empty).
    const Json* array(const std::string& key, const std::string& what) const;
    // One of several words, e.g. "linear"|"cubic"|"sinc"; returns the index into `choices`.
    int choice(const std::string& key, int fallback, const std::vector<std::string>& choices) const;

private:
    const SceneContext& m_context;
    const Json& m_value;
    std::string m_pointer;
};

// Type checks for values that are not object members (array elements).
double numberValue(const SceneContext& context, const Json& value, const std::string& pointer,
                   double minValue, double maxValue, const std::string& unit);
int64_t integerValue(const SceneContext& context, const Json& value, const std::string& pointer,
                     int64_t minValue, int64_t maxValue);
std::string joinNames(const std::vector<std::string>& names);

} // namespace segue::scene
