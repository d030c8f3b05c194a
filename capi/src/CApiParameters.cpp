// segue.h: game parameters and snapshots (the scene's "parameters" and "snapshots" sections,
// docs/parameters.md).
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"

#include <algorithm>
#include <string>

using namespace segue;
using namespace segue::capi;

namespace {

// The scene frame of engine frame `at_frame` (-1 stays -1: now).
int64_t sceneFrame(const LoadedScene& loaded, int64_t at_frame) {
    return at_frame < 0 ? -1 : std::max<int64_t>(0, at_frame - loaded.instance.originFrame);
}

segue_result setSnapshot(segue_engine* engine, segue_scene scene, const char* snapshot, int64_t at_frame,
                         bool active, const char* function) {
    return controlCall(engine, function, [&](segue_engine& e) -> segue_result {
        if (snapshot == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(function) + ": snapshot is NULL");
        if (const segue_result r = checkFrame(function, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, function, loaded); found != SEGUE_OK) return found;
        if (Result<void> done =
                loaded->timeline->setSnapshot(snapshot, active, sceneFrame(*loaded, at_frame));
            !done)
            return fail(toResult(done.error().code),
                        std::string(function) + ": " + loaded->desc.path + ": " + done.error().message);
        return succeed();
    });
}

} // namespace

extern "C" {

segue_result segue_parameter_set(segue_engine* engine, segue_scene scene, const char* parameter, double value,
                                 int64_t at_frame) {
    static const char* const kFunction = "segue_parameter_set";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (parameter == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": parameter is NULL");
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        // The timeline counts from the instance's origin; "now" is where the scenes have been sent to.
        if (Result<void> done =
                loaded->timeline->setParameter(parameter, value, sceneFrame(*loaded, at_frame));
            !done)
            return fail(toResult(done.error().code),
                        std::string(kFunction) + ": " + loaded->desc.path + ": " + done.error().message);
        return succeed();
    });
}

segue_result segue_parameter_find(segue_engine* engine, segue_scene scene, const char* parameter,
                                  segue_parameter_id* out_id) {
    static const char* const kFunction = "segue_parameter_find";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (parameter == nullptr || out_id == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": parameter and out_id must not be NULL");
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        Result<GameParameterHandle> handle = loaded->timeline->findParameter(parameter);
        if (!handle)
            return fail(toResult(handle.error().code),
                        std::string(kFunction) + ": " + loaded->desc.path + ": " + handle.error().message);
        out_id->index = handle->index;
        return succeed();
    });
}

segue_result segue_parameter_set_by_id(segue_engine* engine, segue_scene scene, segue_parameter_id id,
                                       double value, int64_t at_frame) {
    static const char* const kFunction = "segue_parameter_set_by_id";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        if (Result<void> done = loaded->timeline->setParameter(GameParameterHandle{id.index}, value,
                                                               sceneFrame(*loaded, at_frame));
            !done)
            return fail(toResult(done.error().code),
                        std::string(kFunction) + ": " + loaded->desc.path + ": " + done.error().message);
        return succeed();
    });
}

segue_result segue_parameter_get(segue_engine* engine, segue_scene scene, const char* parameter,
                                 double* out_value) {
    static const char* const kFunction = "segue_parameter_get";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (parameter == nullptr || out_value == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": parameter and out_value must not be NULL");
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        Result<double> value = loaded->timeline->parameter(parameter);
        if (!value)
            return fail(toResult(value.error().code),
                        std::string(kFunction) + ": " + loaded->desc.path + ": " + value.error().message);
        *out_value = *value;
        return succeed();
    });
}

segue_result segue_snapshot_start(segue_engine* engine, segue_scene scene, const char* snapshot,
                                  int64_t at_frame) {
    return setSnapshot(engine, scene, snapshot, at_frame, true, "segue_snapshot_start");
}

segue_result segue_snapshot_stop(segue_engine* engine, segue_scene scene, const char* snapshot,
                                 int64_t at_frame) {
    return setSnapshot(engine, scene, snapshot, at_frame, false, "segue_snapshot_stop");
}

segue_result segue_snapshot_get_state(segue_engine* engine, segue_scene scene, const char* snapshot,
                                      int64_t at_frame, int32_t* out_active, double* out_weight) {
    static const char* const kFunction = "segue_snapshot_get_state";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (snapshot == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": snapshot is NULL");
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        Result<bool> active = loaded->timeline->snapshotActive(snapshot);
        Result<double> weight =
            active ? loaded->timeline->snapshotWeight(snapshot, sceneFrame(*loaded, at_frame))
                   : Result<double>(0.0);
        if (!active)
            return fail(toResult(active.error().code),
                        std::string(kFunction) + ": " + loaded->desc.path + ": " + active.error().message);
        if (out_active) *out_active = *active ? 1 : 0;
        if (out_weight) *out_weight = *weight;
        return succeed();
    });
}

} // extern "C"
