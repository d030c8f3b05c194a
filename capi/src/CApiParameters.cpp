// segue.h: game parameters (the scene's "parameters" section, docs/parameters.md).
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"

#include <algorithm>
#include <string>

using namespace segue;
using namespace segue::capi;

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
        const int64_t origin = loaded->instance.originFrame;
        const int64_t frame = at_frame < 0 ? -1 : std::max<int64_t>(0, at_frame - origin);
        if (Result<void> done = loaded->timeline->setParameter(parameter, value, frame); !done)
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

} // extern "C"
