// Scene text: a scene file read whole (size-checked), and JSON text parsed with positions in messages
// ("<file>:<line>:<column>: malformed JSON: ...") and duplicate keys refused.
//
// Threads: [control].
#include "scene/SceneText.h"

#include "nodes/BuiltinNodes.h"
#include "segue/core/Scene.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace segue {

namespace scene {

namespace {

// ---- duplicate keys -------------------------------------------------------------------------------------
// nlohmann keeps the last of two equal keys; a scene file with `"gain_db"` twice is almost always a
// mistake, so the parser callback tracks the pointer of every value and notes the first duplicate.
class DuplicateKeyFinder {
public:
    bool onEvent(nlohmann::detail::parse_event_t event, const Json& parsed) {
        using Event = nlohmann::detail::parse_event_t;
        switch (event) {
        case Event::object_start:
            m_stack.push_back({false, -1, newValuePointer(), {}, {}});
            break;
        case Event::array_start:
            m_stack.push_back({true, -1, newValuePointer(), {}, {}});
            break;
        case Event::object_end:
        case Event::array_end:
            if (!m_stack.empty()) m_stack.pop_back();
            break;
        case Event::key:
            if (!m_stack.empty() && parsed.is_string()) {
                Frame& top = m_stack.back();
                top.currentKey = parsed.get<std::string>();
                if (!top.keys.insert(top.currentKey).second && m_duplicatePointer.empty()) {
                    m_duplicatePointer = top.pointer + "/" + nodes::escapePointerToken(top.currentKey);
                    m_duplicateKey = top.currentKey;
                }
            }
            break;
        case Event::value:
            newValuePointer();
            break;
        }
        return true;
    }
    const std::string& duplicatePointer() const { return m_duplicatePointer; }
    const std::string& duplicateKey() const { return m_duplicateKey; }

private:
    struct Frame {
        bool isArray;
        int64_t index;
        std::string pointer;
        std::set<std::string> keys;
        std::string currentKey;
    };
    std::string newValuePointer() {
        if (m_stack.empty()) return "";
        Frame& top = m_stack.back();
        if (top.isArray) return top.pointer + "/" + std::to_string(++top.index);
        return top.pointer + "/" + nodes::escapePointerToken(top.currentKey);
    }
    std::vector<Frame> m_stack;
    std::string m_duplicatePointer;
    std::string m_duplicateKey;
};

} // namespace

Json parseJsonText(const std::string& text, const std::string& file) {
    DuplicateKeyFinder duplicates;
    Json root;
    try {
        root = Json::parse(text, [&](int, nlohmann::detail::parse_event_t event, Json& parsed) {
            return duplicates.onEvent(event, parsed);
        });
    } catch (const Json::parse_error& e) {
        // e.byte is 1-based: the position of the last character read.
        const size_t offset = std::min(e.byte == 0 ? size_t{0} : e.byte - 1, text.size());
        size_t line = 1;
        size_t lineStart = 0;
        for (size_t i = 0; i < offset; ++i)
            if (text[i] == '\n') ++line, lineStart = i + 1;
        const size_t column = offset - lineStart + 1;
        std::string detail = e.what();
        const size_t at = detail.find("column ");
        const size_t colon = at == std::string::npos ? std::string::npos : detail.find(": ", at);
        if (colon != std::string::npos) detail = detail.substr(colon + 2);
        throw SceneFailure{makeError(ErrorCode::SceneSyntax, file + ":" + std::to_string(line) + ":" +
                                                                 std::to_string(column) +
                                                                 ": malformed JSON: " + detail)};
    } catch (const Json::out_of_range& e) {
        // A number beyond the range of a double (1e400): the parser gives no position for it.
        std::string detail = e.what();
        const size_t quote = detail.find('\'');
        const std::string number = quote == std::string::npos ? detail : detail.substr(quote);
        throw SceneFailure{
            makeError(ErrorCode::SceneSyntax,
                      file + ": malformed JSON: a number beyond the range of a double: " + number)};
    }
    if (!duplicates.duplicatePointer().empty())
        throw SceneFailure{makeError(ErrorCode::SceneSchema, file + ": " + duplicates.duplicatePointer() +
                                                                 ": expected each key once, found key '" +
                                                                 duplicates.duplicateKey() + "' again")};
    return root;
}

} // namespace scene

namespace {
constexpr int64_t kMaxSceneFileBytes = int64_t{64} << 20;
} // namespace

Result<SceneDesc> loadSceneFile(const std::string& path, int sampleRateOverride) {
    return loadSceneFile(path, sampleRateOverride, SceneRegistry::global());
}

Result<SceneDesc> loadSceneFile(const std::string& path, int sampleRateOverride,
                                const SceneRegistry& registry) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (!fs::exists(status)) return makeError(ErrorCode::FileNotFound, path + ": scene file not found");
    if (fs::is_directory(status))
        return makeError(ErrorCode::FileUnreadable, path + ": expected a scene file, found a folder");
    const auto size = fs::file_size(path, ec);
    if (!ec && int64_t(size) > kMaxSceneFileBytes)
        return makeError(ErrorCode::LimitExceeded, path +
                                                       ": expected a scene file of at most 64 MiB, found " +
                                                       std::to_string(size) + " bytes");
    std::ifstream file(path, std::ios::binary);
    if (!file) return makeError(ErrorCode::FileUnreadable, path + ": cannot open the scene file");
    std::ostringstream text;
    text << file.rdbuf();
    if (file.bad()) return makeError(ErrorCode::FileUnreadable, path + ": cannot read the scene file");
    return parseScene(text.str(), path, sampleRateOverride, registry);
}

} // namespace segue
