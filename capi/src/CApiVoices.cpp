// segue.h: voices: plays, stops and the ramps of a playing voice.
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"
#include "CApiSpatial.h"
#include "CApiVoiceParameters.h"

#include <algorithm>
#include <cmath>

using namespace segue;
using namespace segue::capi;

namespace segue::capi {

segue_result checkLiveVoice(const segue_engine& e, segue_voice voice, const char* function) {
    if (voice.id == 0 || voice.id > e.highestVoiceId)
        return fail(SEGUE_ERROR_INVALID_HANDLE,
                    std::string(function) + ": voice " + std::to_string(voice.id) + " was never started");
    if (!e.engine->voiceLive(VoiceHandle{voice.id}))
        return fail(SEGUE_ERROR_STALE_HANDLE,
                    std::string(function) + ": voice " + std::to_string(voice.id) + " has ended already");
    return SEGUE_OK;
}

} // namespace segue::capi

namespace {

// The body of segue_voice_set_pitch and segue_voice_set_pan: a value in range, then a ramp command.
template <class Send>
segue_result voiceRamp(segue_engine* engine, const char* function, segue_voice voice, const char* name,
                       double value, double low, double high, int64_t atFrame, int64_t rampFrames,
                       Send&& send) {
    return controlCall(engine, function, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkRange(function, name, value, low, high); r != SEGUE_OK) return r;
        if (const segue_result r = checkFrame(function, "at_frame", atFrame, -1); r != SEGUE_OK) return r;
        if (const segue_result r = checkFrame(function, "ramp_frames", rampFrames, -1); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkLiveVoice(e, voice, function); r != SEGUE_OK) return r;
        if (!send(*e.engine, VoiceHandle{voice.id})) return commandDropped(function);
        return succeed();
    });
}

// segue_voice_play and segue_voice_play_3d (`spatial` not NULL: a 3D voice).
segue_result playVoice(segue_engine* engine, segue_sound sound, const segue_play_params* params,
                       const segue_voice_3d* spatial, bool is3d, segue_voice* out_voice,
                       const char* kFunction) {
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_voice == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_voice is NULL");
        if (is3d && spatial == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": spatial is NULL");
        const segue_play_params p = params ? *params : segue_play_params_default();
        if (p.struct_size != sizeof(segue_play_params))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": params.struct_size: expected " +
                            std::to_string(sizeof(segue_play_params)) +
                            " (use segue_play_params_default()), found " + std::to_string(p.struct_size));
        if (!(p.pan >= -1.0 && p.pan <= 1.0))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": params.pan: expected -1..1, found " +
                                                          std::to_string(p.pan));
        if (!(p.gain_db >= -300.0 && p.gain_db <= 24.0))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": params.gain_db: expected -300..24, found " +
                                                          std::to_string(p.gain_db));
        if (!(p.pitch_semitones >= -48.0 && p.pitch_semitones <= 48.0))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": params.pitch_semitones: expected -48..48, found " +
                            std::to_string(p.pitch_semitones));
        if (const segue_result r = checkFrame(kFunction, "params.start_frame", p.start_frame, -1);
            r != SEGUE_OK)
            return r;
        if (const segue_result r = checkFrame(kFunction, "params.fade_in_frames", p.fade_in_frames, 0);
            r != SEGUE_OK)
            return r;
        if (sound.id == 0) return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": sound {0}");
        const SoundState state = e.engine->soundState(SoundHandle{sound.id});
        if (state == SoundState::Unknown)
            return fail(SEGUE_ERROR_INVALID_HANDLE,
                        std::string(kFunction) + ": sound " + std::to_string(sound.id) + " is not loaded");
        if (state == SoundState::Failed) {
            const auto error = e.engine->soundError(SoundHandle{sound.id});
            return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": sound " +
                                                        std::to_string(sound.id) + " failed to load" +
                                                        (error ? ": " + error->message : ""));
        }
        PlayParams play;
        play.bus = BusHandle{p.bus.id};
        play.gainDb = p.gain_db;
        play.pan = p.pan;
        play.pitchSemitones = p.pitch_semitones;
        play.loop = p.loop ? LoopMode::Loop : LoopMode::Once;
        play.priority = p.priority;
        play.startFrame = p.start_frame;
        play.fadeIn = Fade{.frames = p.fade_in_frames, .curve = FadeCurve::Linear};
        play.whenLate = p.reject_if_late ? LatePlay::Reject : LatePlay::Start;
        if (is3d) {
            Result<Voice3D> voice3d = toVoice3D(*spatial, kFunction);
            if (!voice3d) return fail(SEGUE_ERROR_INVALID_ARGUMENT, voice3d.error().message);
            play.spatial = *voice3d;
        }
        if (play.bus.valid() && !e.engine->busExists(play.bus))
            return fail(SEGUE_ERROR_STALE_HANDLE, std::string(kFunction) + ": params.bus " +
                                                      std::to_string(p.bus.id) +
                                                      " does not exist (any more)");
        // A sound of a scene with voice parameters: the voice starts where their defaults put it.
        const VoiceParameterOwner owner = voiceParameterOwner(e, SoundHandle{sound.id});
        const VoiceHandle voice =
            e.engine->play(SoundHandle{sound.id},
                           owner.scene ? owner.scene->timeline->voiceStartParams(owner.sound, play) : play);
        if (!voice.valid())
            return fail(SEGUE_ERROR_CAPACITY_EXCEEDED,
                        std::string(kFunction) +
                            ": no room: the command queue and its overflow list are full, "
                            "every voice id the engine tracks is alive, or no stream slot is "
                            "free (call segue_engine_update more often)");
        e.highestVoiceId = std::max(e.highestVoiceId, voice.id);
        trackVoiceParameters(e, owner, voice, play);
        out_voice->id = voice.id;
        return succeed();
    });
}

} // namespace

extern "C" {

segue_play_params segue_play_params_default(void) {
    segue_play_params params{};
    params.struct_size = sizeof(segue_play_params);
    params.start_frame = -1;
    return params;
}

segue_result segue_voice_play(segue_engine* engine, segue_sound sound, const segue_play_params* params,
                              segue_voice* out_voice) {
    return playVoice(engine, sound, params, nullptr, false, out_voice, "segue_voice_play");
}

segue_result segue_voice_play_3d(segue_engine* engine, segue_sound sound, const segue_play_params* params,
                                 const segue_voice_3d* spatial, segue_voice* out_voice) {
    return playVoice(engine, sound, params, spatial, true, out_voice, "segue_voice_play_3d");
}

segue_result segue_voice_stop(segue_engine* engine, segue_voice voice, int64_t at_frame,
                              int64_t fade_frames) {
    static const char* const kFunction = "segue_voice_stop";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        if (const segue_result r = checkFrame(kFunction, "fade_frames", fade_frames, 0); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkLiveVoice(e, voice, kFunction); r != SEGUE_OK) return r;
        if (!e.engine->stop(VoiceHandle{voice.id}, Fade{.frames = fade_frames, .curve = FadeCurve::Linear},
                            at_frame))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_result segue_voice_set_gain(segue_engine* engine, segue_voice voice, double gain_db, int64_t at_frame,
                                  int64_t ramp_frames) {
    static const char* const kFunction = "segue_voice_set_gain";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkGainChange(kFunction, gain_db, at_frame, ramp_frames); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkLiveVoice(e, voice, kFunction); r != SEGUE_OK) return r;
        if (!e.engine->setVoiceGain(VoiceHandle{voice.id}, gain_db, at_frame, ramp_frames))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_result segue_voice_set_pitch(segue_engine* engine, segue_voice voice, double semitones,
                                   int64_t at_frame, int64_t ramp_frames) {
    return voiceRamp(
        engine, "segue_voice_set_pitch", voice, "semitones", semitones, -48.0, 48.0, at_frame, ramp_frames,
        [&](Engine& en, VoiceHandle v) { return en.setVoicePitch(v, semitones, at_frame, ramp_frames); });
}

segue_result segue_voice_set_pan(segue_engine* engine, segue_voice voice, double pan, int64_t at_frame,
                                 int64_t ramp_frames) {
    return voiceRamp(
        engine, "segue_voice_set_pan", voice, "pan", pan, -1.0, 1.0, at_frame, ramp_frames,
        [&](Engine& en, VoiceHandle v) { return en.setVoicePan(v, pan, at_frame, ramp_frames); });
}

segue_result segue_voice_playing(segue_engine* engine, segue_voice voice, int32_t* out_playing) {
    static const char* const kFunction = "segue_voice_playing";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_playing == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_playing is NULL");
        if (voice.id == 0 || voice.id > e.highestVoiceId)
            return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": voice " +
                                                        std::to_string(voice.id) + " was never started");
        *out_playing = e.engine->voiceLive(VoiceHandle{voice.id}) ? 1 : 0;
        return succeed();
    });
}

} // extern "C"
