// segue.h: version, result codes and their messages, the registry of live engines, the control-thread
// check.
//
// Threads: [any]. The last error is thread-local; the registry is guarded by a mutex (control threads
// only, never the audio thread).
#include "CApiEngine.h"
#include "segue/core/MessageText.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace segue::capi {

namespace {

thread_local std::string t_lastError;

std::mutex g_registryMutex;
std::unordered_set<const segue_engine*>& registry() {
    static std::unordered_set<const segue_engine*> engines;
    return engines;
}

} // namespace

segue_result fail(segue_result code, const std::string& message) {
    // Paths and names come from the game: bytes that are not UTF-8 are shown as \xNN, so the message is
    // always valid UTF-8 whatever the caller passed.
    t_lastError = printableText(message);
    return code;
}

segue_result succeed() {
    t_lastError.clear();
    return SEGUE_OK;
}

segue_result toResult(ErrorCode code) {
    switch (code) {
    case ErrorCode::InvalidArgument:
        return SEGUE_ERROR_INVALID_ARGUMENT;
    case ErrorCode::FileNotFound:
        return SEGUE_ERROR_FILE_NOT_FOUND;
    case ErrorCode::FileUnreadable:
        return SEGUE_ERROR_FILE_UNREADABLE;
    case ErrorCode::UnsupportedFormat:
        return SEGUE_ERROR_UNSUPPORTED_FORMAT;
    case ErrorCode::LimitExceeded:
        return SEGUE_ERROR_LIMIT_EXCEEDED;
    case ErrorCode::CorruptFile:
        return SEGUE_ERROR_CORRUPT_FILE;
    case ErrorCode::SceneSyntax:
        return SEGUE_ERROR_SCENE_SYNTAX;
    case ErrorCode::SceneSchema:
        return SEGUE_ERROR_SCENE_SCHEMA;
    case ErrorCode::RoutingCycle:
        return SEGUE_ERROR_ROUTING_CYCLE;
    case ErrorCode::CapacityExceeded:
        return SEGUE_ERROR_CAPACITY_EXCEEDED;
    case ErrorCode::NotFound:
        return SEGUE_ERROR_NOT_FOUND;
    case ErrorCode::DeviceError:
        return SEGUE_ERROR_DEVICE;
    case ErrorCode::WriteFailed:
        return SEGUE_ERROR_WRITE_FAILED;
    case ErrorCode::Internal:
        return SEGUE_ERROR_INTERNAL;
    }
    return SEGUE_ERROR_INTERNAL;
}

segue_result fail(const char* function, const Error& error) {
    return fail(toResult(error.code), std::string(function) + ": " + error.message);
}

void addLiveEngine(const segue_engine* engine) {
    const std::lock_guard lock(g_registryMutex);
    registry().insert(engine);
}

void removeLiveEngine(const segue_engine* engine) {
    const std::lock_guard lock(g_registryMutex);
    registry().erase(engine);
}

bool isLiveEngine(const segue_engine* engine) {
    const std::lock_guard lock(g_registryMutex);
    return registry().count(engine) != 0;
}

segue_result checkControl(const segue_engine* engine, const char* function) {
    if (engine == nullptr) return fail(SEGUE_ERROR_NULL_POINTER, std::string(function) + ": engine is NULL");
    if (!isLiveEngine(engine))
        return fail(SEGUE_ERROR_INVALID_HANDLE,
                    std::string(function) +
                        ": not an engine made by segue_engine_create (or destroyed already)");
    if (std::this_thread::get_id() != engine->controlThread)
        return fail(SEGUE_ERROR_WRONG_THREAD,
                    std::string(function) +
                        ": [control] function called off the thread that created the engine");
    return SEGUE_OK;
}

segue_result findScene(segue_engine& engine, segue_scene scene, const char* function, LoadedScene*& out) {
    if (scene.id == 0 || scene.id >= engine.nextSceneId)
        return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(function) + ": scene " +
                                                    std::to_string(scene.id) +
                                                    " was never loaded by this engine");
    const auto it = engine.scenes.find(scene.id);
    if (it == engine.scenes.end())
        return fail(SEGUE_ERROR_STALE_HANDLE,
                    std::string(function) + ": scene " + std::to_string(scene.id) + " was unloaded");
    out = it->second.get();
    return SEGUE_OK;
}

void copyName(char* out, size_t capacity, const std::string& value) {
    if (out == nullptr || capacity == 0) return;
    // Cut on a character boundary: a name in any script never ends in half a character.
    const size_t n = utf8PrefixBytes(value, capacity - 1);
    std::memcpy(out, value.data(), n);
    out[n] = '\0';
}

segue_result checkFrame(const char* function, const char* name, int64_t value, int64_t lowest) {
    if (value >= lowest) return SEGUE_OK;
    return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(function) + ": " + name +
                                                  ": expected >= " + std::to_string(lowest) + ", found " +
                                                  std::to_string(value));
}

segue_result commandDropped(const char* function) {
    return fail(SEGUE_ERROR_CAPACITY_EXCEEDED,
                std::string(function) + ": dropped: the command queue and its overflow list are full "
                                        "(call segue_engine_update more often)");
}

segue_result checkGainChange(const char* function, double gainDb, int64_t atFrame, int64_t rampFrames) {
    if (!(gainDb >= -300.0 && gainDb <= 24.0))
        return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                    std::string(function) + ": gain_db: expected -300..24, found " + std::to_string(gainDb));
    if (const segue_result r = checkFrame(function, "at_frame", atFrame, -1); r != SEGUE_OK) return r;
    return checkFrame(function, "ramp_frames", rampFrames, -1);
}

std::string formatValue(double value) {
    char text[32];
    for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(text, sizeof text, "%.*g", digits, value);
        if (std::strtod(text, nullptr) == value || value != value) break;
    }
    return text;
}

segue_result checkRange(const char* function, const std::string& name, double value, double low, double high,
                        const std::string& unit) {
    if (value >= low && value <= high) return SEGUE_OK;
    return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                std::string(function) + ": " + name + ": expected " + formatValue(low) + ".." +
                    formatValue(high) + (unit.empty() ? "" : " " + unit) + ", found " + formatValue(value));
}

segue_result checkBus(const segue_engine& engine, segue_bus bus, const char* function, const char* name) {
    if (bus.id == 0) return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(function) + ": " + name + " {0}");
    if (!engine.engine->busExists(BusHandle{bus.id}))
        return fail(SEGUE_ERROR_STALE_HANDLE, std::string(function) + ": " + name + " " +
                                                  std::to_string(bus.id) +
                                                  " does not exist (any more): nothing was done");
    return SEGUE_OK;
}

} // namespace segue::capi

extern "C" {

uint32_t segue_version(void) {
    return SEGUE_VERSION;
}

const char* segue_version_string(void) {
#define SEGUE_STR2(x) #x
#define SEGUE_STR(x) SEGUE_STR2(x)
    return SEGUE_STR(SEGUE_VERSION_MAJOR) "." SEGUE_STR(SEGUE_VERSION_MINOR) "." SEGUE_STR(
        SEGUE_VERSION_PATCH);
#undef SEGUE_STR
#undef SEGUE_STR2
}

const char* segue_result_name(segue_result result) {
    switch (result) {
    case SEGUE_OK:
        return "ok";
    case SEGUE_ERROR_INVALID_ARGUMENT:
        return "invalid-argument";
    case SEGUE_ERROR_NULL_POINTER:
        return "null-pointer";
    case SEGUE_ERROR_INVALID_HANDLE:
        return "invalid-handle";
    case SEGUE_ERROR_STALE_HANDLE:
        return "stale-handle";
    case SEGUE_ERROR_WRONG_THREAD:
        return "wrong-thread";
    case SEGUE_ERROR_WRONG_MODE:
        return "wrong-mode";
    case SEGUE_ERROR_FILE_NOT_FOUND:
        return "file-not-found";
    case SEGUE_ERROR_FILE_UNREADABLE:
        return "file-unreadable";
    case SEGUE_ERROR_UNSUPPORTED_FORMAT:
        return "unsupported-format";
    case SEGUE_ERROR_LIMIT_EXCEEDED:
        return "limit-exceeded";
    case SEGUE_ERROR_CORRUPT_FILE:
        return "corrupt-file";
    case SEGUE_ERROR_SCENE_SYNTAX:
        return "scene-syntax";
    case SEGUE_ERROR_SCENE_SCHEMA:
        return "scene-schema";
    case SEGUE_ERROR_ROUTING_CYCLE:
        return "routing-cycle";
    case SEGUE_ERROR_CAPACITY_EXCEEDED:
        return "capacity-exceeded";
    case SEGUE_ERROR_NOT_FOUND:
        return "not-found";
    case SEGUE_ERROR_DEVICE:
        return "device";
    case SEGUE_ERROR_WRITE_FAILED:
        return "write-failed";
    case SEGUE_ERROR_NOT_AVAILABLE:
        return "not-available";
    case SEGUE_ERROR_OUT_OF_MEMORY:
        return "out-of-memory";
    case SEGUE_ERROR_INTERNAL:
        return "internal";
    default:
        return "unknown";
    }
}

const char* segue_last_error(void) {
    return segue::capi::t_lastError.c_str();
}

const char* segue_event_type_name(segue_event_type type) {
    switch (type) {
    case SEGUE_EVENT_VOICE_STARTED:
        return "voice-started";
    case SEGUE_EVENT_VOICE_ENDED:
        return "voice-ended";
    case SEGUE_EVENT_VOICE_STOLEN:
        return "voice-stolen";
    case SEGUE_EVENT_VOICE_REJECTED:
        return "voice-rejected";
    case SEGUE_EVENT_BEAT:
        return "beat";
    case SEGUE_EVENT_BAR:
        return "bar";
    case SEGUE_EVENT_CUE_START:
        return "cue-start";
    case SEGUE_EVENT_CUE_END:
        return "cue-end";
    case SEGUE_EVENT_MARKER:
        return "marker";
    case SEGUE_EVENT_TRANSITION_SCHEDULED:
        return "transition-scheduled";
    case SEGUE_EVENT_TRANSITION:
        return "transition";
    case SEGUE_EVENT_STINGER_SCHEDULED:
        return "stinger-scheduled";
    case SEGUE_EVENT_STINGER_PLAYED:
        return "stinger-played";
    case SEGUE_EVENT_STINGER_REJECTED:
        return "stinger-rejected";
    case SEGUE_EVENT_CATEGORY_CHANGED:
        return "category-changed";
    case SEGUE_EVENT_MUSIC_STOPPED:
        return "music-stopped";
    case SEGUE_EVENT_OVERFLOW:
        return "overflow";
    case SEGUE_EVENT_COMMANDS_LATE:
        return "commands-late";
    case SEGUE_EVENT_VOICE_LATE:
        return "voice-late";
    default:
        return "unknown";
    }
}

} // extern "C"
