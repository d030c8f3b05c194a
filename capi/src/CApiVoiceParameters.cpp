// segue.h: voice parameters (the scene's "parameters" with "scope": "voice", docs/parameters.md).
//
// Threads: [control] (the thread that created the engine).
#include "CApiVoiceParameters.h"

#include <algorithm>
#include <string>

using namespace segue;
using namespace segue::capi;

namespace segue::capi {

VoiceParameterOwner voiceParameterOwner(segue_engine& engine, SoundHandle sound) {
    for (auto& [id, scene] : engine.scenes)
        for (const auto& [soundId, handle] : scene->instance.sounds)
            if (handle.id == sound.id && scene->timeline->hasVoiceParameters(soundId))
                return VoiceParameterOwner{scene.get(), soundId};
    return {};
}

void trackVoiceParameters(segue_engine& engine, const VoiceParameterOwner& owner, VoiceHandle voice,
                          const PlayParams& play) {
    if (!owner.scene || !voice.valid()) return;
    // "The next block" is where the scenes have been sent to; the timeline counts from the scene's origin.
    const int64_t start = play.startFrame >= 0
                              ? play.startFrame
                              : std::max(engine.engine->renderedFrames(), engine.dispatchedUntil);
    owner.scene->timeline->trackVoice(voice, owner.sound, play, start - owner.scene->instance.originFrame);
}

} // namespace segue::capi

namespace {

// The scene that tracks `voice`, after the checks every voice parameter call shares; null with the error
// set otherwise (`result` says which).
LoadedScene* voiceScene(segue_engine& e, segue_voice voice, const char* parameter, const char* function,
                        segue_result& result) {
    result = SEGUE_OK;
    if (voice.id == 0 || voice.id > e.highestVoiceId) {
        result = fail(SEGUE_ERROR_INVALID_HANDLE,
                      std::string(function) + ": voice " + std::to_string(voice.id) + " was never started");
        return nullptr;
    }
    if (!e.engine->voiceLive(VoiceHandle{voice.id})) {
        result = fail(SEGUE_ERROR_STALE_HANDLE,
                      std::string(function) + ": voice " + std::to_string(voice.id) + " has ended already");
        return nullptr;
    }
    for (auto& [id, scene] : e.scenes)
        if (scene->timeline->tracksVoice(VoiceHandle{voice.id})) return scene.get();
    // Not a voice with voice parameters: say whether the name is a global parameter somewhere.
    for (auto& [id, scene] : e.scenes)
        for (const SceneParameter& p : scene->desc.parameters)
            if (p.id == parameter && p.scope == ParameterScope::Global) {
                result =
                    fail(SEGUE_ERROR_INVALID_ARGUMENT,
                         std::string(function) + ": " + scene->desc.path + ": game parameter '" + parameter +
                             "' is global (no \"scope\": \"voice\"): set it with segue_parameter_set, "
                             "not on a voice");
                return nullptr;
            }
    result = fail(SEGUE_ERROR_NOT_FOUND,
                  std::string(function) + ": voice " + std::to_string(voice.id) +
                      " has no voice parameters (only voices of a scene's sounds that a \"scope\": \"voice\" "
                      "parameter targets have them)");
    return nullptr;
}

} // namespace

extern "C" {

segue_result segue_voice_set_parameter(segue_engine* engine, segue_voice voice, const char* parameter,
                                       double value, int64_t at_frame) {
    static const char* const kFunction = "segue_voice_set_parameter";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (parameter == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": parameter is NULL");
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        segue_result result = SEGUE_OK;
        LoadedScene* scene = voiceScene(e, voice, parameter, kFunction, result);
        if (!scene) return result;
        const int64_t origin = scene->instance.originFrame;
        const int64_t frame = at_frame < 0 ? -1 : std::max<int64_t>(0, at_frame - origin);
        if (Result<void> done =
                scene->timeline->setVoiceParameter(VoiceHandle{voice.id}, parameter, value, frame);
            !done)
            return fail(toResult(done.error().code),
                        std::string(kFunction) + ": " + scene->desc.path + ": " + done.error().message);
        return succeed();
    });
}

segue_result segue_voice_get_parameter(segue_engine* engine, segue_voice voice, const char* parameter,
                                       double* out_value) {
    static const char* const kFunction = "segue_voice_get_parameter";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (parameter == nullptr || out_value == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": parameter and out_value must not be NULL");
        segue_result result = SEGUE_OK;
        LoadedScene* scene = voiceScene(e, voice, parameter, kFunction, result);
        if (!scene) return result;
        Result<double> value = scene->timeline->voiceParameter(VoiceHandle{voice.id}, parameter);
        if (!value)
            return fail(toResult(value.error().code),
                        std::string(kFunction) + ": " + scene->desc.path + ": " + value.error().message);
        *out_value = *value;
        return succeed();
    });
}

} // extern "C"
