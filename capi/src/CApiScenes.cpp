// segue.h: scenes, sounds, buses and voices.
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"

#include <algorithm>
#include <cmath>

using namespace segue;
using namespace segue::capi;

namespace {

bool validVoiceHandle(const segue_engine& e, segue_voice voice) {
    return voice.id != 0 && voice.id <= e.highestVoiceId;
}

segue_result checkFrame(const char* function, const char* name, int64_t value, int64_t lowest) {
    if (value >= lowest) return SEGUE_OK;
    return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(function) + ": " + name +
                                                  ": expected >= " + std::to_string(lowest) + ", found " +
                                                  std::to_string(value));
}

// A command the engine dropped: its overflow list was full too (reported by SEGUE_EVENT_OVERFLOW).
segue_result commandDropped(const char* function) {
    return fail(SEGUE_ERROR_CAPACITY_EXCEEDED,
                std::string(function) + ": dropped: the command queue and its overflow list are full "
                                        "(call segue_engine_update more often)");
}

// The arguments of a gain change: gain_db in -300..24, at_frame and ramp_frames >= -1.
segue_result checkGainChange(const char* function, double gainDb, int64_t atFrame, int64_t rampFrames) {
    if (!(gainDb >= -300.0 && gainDb <= 24.0))
        return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                    std::string(function) + ": gain_db: expected -300..24, found " + std::to_string(gainDb));
    if (const segue_result r = checkFrame(function, "at_frame", atFrame, -1); r != SEGUE_OK) return r;
    return checkFrame(function, "ramp_frames", rampFrames, -1);
}

} // namespace

extern "C" {

segue_result segue_scene_load(segue_engine* engine, const char* path, segue_scene* out_scene) {
    static const char* const kFunction = "segue_scene_load";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (path == nullptr || out_scene == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": path and out_scene must not be NULL");
        auto desc = loadSceneFile(path, e.engine->config().sampleRate);
        if (!desc) return fail(kFunction, desc.error());
        auto scene = std::make_unique<LoadedScene>();
        scene->desc = std::move(*desc);
        const uint32_t id = e.nextSceneId;
        // All or nothing: applyScene unloads what it loaded when a check fails. Each instance's buses
        // have engine names of their own, so scenes never clash over a bus id.
        // Its time 0 is now: the first frame not yet sent ahead (real time) or rendered (offline).
        const int64_t origin = std::max(e.engine->renderedFrames(), e.dispatchedUntil);
        auto instance = applyScene(
            *e.engine, scene->desc,
            ApplyOptions{.busNamePrefix = "scene" + std::to_string(id) + "/", .originFrame = origin});
        if (!instance) return fail(kFunction, instance.error());
        scene->instance = std::move(*instance);
        scene->timeline = std::make_unique<SceneTimeline>(scene->desc, scene->instance);
        scene->id = id;
        ++e.nextSceneId;
        // In a running engine the scene starts where dispatching stands: nothing of it is late.
        if (e.dispatchedUntil > origin) scene->timeline->dispatch(*e.engine, e.dispatchedUntil);
        out_scene->id = scene->id;
        e.scenes.emplace(scene->id, std::move(scene));
        return succeed();
    });
}

segue_result segue_scene_unload(segue_engine* engine, segue_scene scene, int64_t fade_frames) {
    static const char* const kFunction = "segue_scene_unload";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        if (const segue_result r = checkFrame(kFunction, "fade_frames", fade_frames, 0); r != SEGUE_OK)
            return r;
        // Only this scene's voices fade, and its starts already sent ahead (the lookahead) are cancelled.
        if (!e.engine->stopGroup(loaded->instance.group,
                                 Fade{.frames = fade_frames, .curve = FadeCurve::Linear}))
            return fail(SEGUE_ERROR_CAPACITY_EXCEEDED,
                        std::string(kFunction) +
                            ": the command queue and its overflow list are full "
                            "(call segue_engine_update more often); the scene stays loaded");
        PendingUnload pending;
        pending.freeAtFrame = std::max(e.engine->renderedFrames(), e.dispatchedUntil) + fade_frames +
                              2 * int64_t(e.engine->config().blockFrames);
        for (const auto& [id, bus] : loaded->instance.buses)
            if (id != "master" && !(bus == e.engine->masterBus())) pending.buses.push_back(bus);
        e.unloads.push_back(std::move(pending));
        for (const auto& [id, sound] : loaded->instance.sounds)
            e.engine->unloadSound(sound);
        e.scenes.erase(scene.id);
        return succeed();
    });
}

segue_result segue_scene_finished(segue_engine* engine, segue_scene scene, int32_t* out_finished) {
    static const char* const kFunction = "segue_scene_finished";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_finished == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_finished is NULL");
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        *out_finished = loaded->timeline->finished() ? 1 : 0;
        return succeed();
    });
}

segue_result segue_sound_find(segue_engine* engine, segue_scene scene, const char* sound_id,
                              segue_sound* out_sound) {
    static const char* const kFunction = "segue_sound_find";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (sound_id == nullptr || out_sound == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": sound_id and out_sound must not be NULL");
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        const auto it = loaded->instance.sounds.find(sound_id);
        if (it == loaded->instance.sounds.end())
            return fail(SEGUE_ERROR_NOT_FOUND, std::string(kFunction) + ": " + loaded->desc.path +
                                                   ": /sounds: no sound with id \"" + sound_id + "\"");
        out_sound->id = it->second.id;
        return succeed();
    });
}

segue_result segue_sound_load(segue_engine* engine, const char* path, segue_sound* out_sound) {
    static const char* const kFunction = "segue_sound_load";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (path == nullptr || out_sound == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": path and out_sound must not be NULL");
        auto sound = e.engine->loadSound(path, LoadOptions{.stream = StreamMode::Memory});
        if (!sound) return fail(kFunction, sound.error());
        e.ownSounds.insert(sound->id);
        out_sound->id = sound->id;
        return succeed();
    });
}

segue_result segue_sound_load_async(segue_engine* engine, const char* path, segue_sound* out_sound) {
    static const char* const kFunction = "segue_sound_load_async";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (path == nullptr || out_sound == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": path and out_sound must not be NULL");
        const SoundHandle sound = e.engine->loadSoundAsync(path, LoadOptions{.stream = StreamMode::Auto});
        e.ownSounds.insert(sound.id);
        out_sound->id = sound.id;
        return succeed();
    });
}

segue_result segue_sound_state_get(segue_engine* engine, segue_sound sound, segue_sound_state* out_state) {
    static const char* const kFunction = "segue_sound_state_get";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_state == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_state is NULL");
        switch (e.engine->soundState(SoundHandle{sound.id})) {
        case SoundState::Unknown:
            return fail(SEGUE_ERROR_INVALID_HANDLE,
                        std::string(kFunction) + ": sound " + std::to_string(sound.id) + " is not loaded");
        case SoundState::Loading:
            *out_state = SEGUE_SOUND_LOADING;
            break;
        case SoundState::Ready:
            *out_state = SEGUE_SOUND_READY;
            break;
        case SoundState::Failed:
            *out_state = SEGUE_SOUND_FAILED;
            break;
        }
        return succeed();
    });
}

segue_result segue_sound_wait(segue_engine* engine, segue_sound sound) {
    static const char* const kFunction = "segue_sound_wait";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (e.engine->soundState(SoundHandle{sound.id}) == SoundState::Unknown)
            return fail(SEGUE_ERROR_INVALID_HANDLE,
                        std::string(kFunction) + ": sound " + std::to_string(sound.id) + " is not loaded");
        if (auto done = e.engine->waitForSound(SoundHandle{sound.id}); !done)
            return fail(kFunction, done.error());
        return succeed();
    });
}

segue_result segue_sound_unload(segue_engine* engine, segue_sound sound) {
    static const char* const kFunction = "segue_sound_unload";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (e.ownSounds.count(sound.id) == 0)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": sound " + std::to_string(sound.id) +
                            " was not loaded with segue_sound_load (scene sounds go with their scene)");
        e.engine->unloadSound(SoundHandle{sound.id});
        e.ownSounds.erase(sound.id);
        return succeed();
    });
}

segue_result segue_bus_master(segue_engine* engine, segue_bus* out_bus) {
    return controlCall(engine, "segue_bus_master", [&](segue_engine& e) -> segue_result {
        if (out_bus == nullptr) return fail(SEGUE_ERROR_NULL_POINTER, "segue_bus_master: out_bus is NULL");
        out_bus->id = e.engine->masterBus().id;
        return succeed();
    });
}

segue_result segue_bus_find(segue_engine* engine, const char* bus_id, segue_bus* out_bus) {
    static const char* const kFunction = "segue_bus_find";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (bus_id == nullptr || out_bus == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": bus_id and out_bus must not be NULL");
        const std::string id = bus_id;
        if (id == "master") {
            out_bus->id = e.engine->masterBus().id;
            return succeed();
        }
        int found = 0;
        for (const auto& [sceneId, scene] : e.scenes) {
            const auto it = scene->instance.buses.find(id);
            if (it == scene->instance.buses.end()) continue;
            if (found++ == 0) out_bus->id = it->second.id;
        }
        if (found == 1) return succeed();
        if (found > 1)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) + ": " + std::to_string(found) +
                                                          " loaded scenes have a bus with id \"" + id +
                                                          "\" (use segue_scene_bus_find)");
        return fail(SEGUE_ERROR_NOT_FOUND,
                    std::string(kFunction) + ": no loaded scene has a bus with id \"" + id + "\"");
    });
}

segue_result segue_scene_bus_find(segue_engine* engine, segue_scene scene, const char* bus_id,
                                  segue_bus* out_bus) {
    static const char* const kFunction = "segue_scene_bus_find";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (bus_id == nullptr || out_bus == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": bus_id and out_bus must not be NULL");
        LoadedScene* loaded = nullptr;
        if (const segue_result found = findScene(e, scene, kFunction, loaded); found != SEGUE_OK)
            return found;
        const auto it = loaded->instance.buses.find(bus_id);
        if (it == loaded->instance.buses.end())
            return fail(SEGUE_ERROR_NOT_FOUND, std::string(kFunction) + ": " + loaded->desc.path +
                                                   ": /buses: no bus with id \"" + bus_id + "\"");
        out_bus->id = it->second.id;
        return succeed();
    });
}

segue_result segue_bus_set_gain(segue_engine* engine, segue_bus bus, double gain_db, int64_t at_frame,
                                int64_t ramp_frames) {
    static const char* const kFunction = "segue_bus_set_gain";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkGainChange(kFunction, gain_db, at_frame, ramp_frames); r != SEGUE_OK)
            return r;
        if (bus.id == 0) return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": bus {0}");
        if (!e.engine->busExists(BusHandle{bus.id}))
            return fail(SEGUE_ERROR_STALE_HANDLE, std::string(kFunction) + ": bus " + std::to_string(bus.id) +
                                                      " does not exist (any more): nothing was done");
        if (!e.engine->setBusGain(BusHandle{bus.id}, gain_db, at_frame, ramp_frames))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_play_params segue_play_params_default(void) {
    segue_play_params params{};
    params.struct_size = sizeof(segue_play_params);
    params.start_frame = -1;
    return params;
}

segue_result segue_voice_play(segue_engine* engine, segue_sound sound, const segue_play_params* params,
                              segue_voice* out_voice) {
    static const char* const kFunction = "segue_voice_play";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_voice == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_voice is NULL");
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
        if (play.bus.valid() && !e.engine->busExists(play.bus))
            return fail(SEGUE_ERROR_STALE_HANDLE, std::string(kFunction) + ": params.bus " +
                                                      std::to_string(p.bus.id) +
                                                      " does not exist (any more)");
        const VoiceHandle voice = e.engine->play(SoundHandle{sound.id}, play);
        if (!voice.valid())
            return fail(SEGUE_ERROR_CAPACITY_EXCEEDED,
                        std::string(kFunction) +
                            ": no room: the command queue and its overflow list are full, "
                            "every voice id the engine tracks is alive, or no stream slot is "
                            "free (call segue_engine_update more often)");
        e.highestVoiceId = std::max(e.highestVoiceId, voice.id);
        out_voice->id = voice.id;
        return succeed();
    });
}

segue_result segue_voice_stop(segue_engine* engine, segue_voice voice, int64_t fade_frames,
                              int64_t at_frame) {
    static const char* const kFunction = "segue_voice_stop";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (const segue_result r = checkFrame(kFunction, "fade_frames", fade_frames, 0); r != SEGUE_OK)
            return r;
        if (const segue_result r = checkFrame(kFunction, "at_frame", at_frame, -1); r != SEGUE_OK) return r;
        if (!validVoiceHandle(e, voice))
            return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": voice " +
                                                        std::to_string(voice.id) + " was never started");
        if (!e.engine->voiceLive(VoiceHandle{voice.id}))
            return fail(SEGUE_ERROR_STALE_HANDLE, std::string(kFunction) + ": voice " +
                                                      std::to_string(voice.id) + " has ended already");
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
        if (!validVoiceHandle(e, voice))
            return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": voice " +
                                                        std::to_string(voice.id) + " was never started");
        if (!e.engine->voiceLive(VoiceHandle{voice.id}))
            return fail(SEGUE_ERROR_STALE_HANDLE, std::string(kFunction) + ": voice " +
                                                      std::to_string(voice.id) + " has ended already");
        if (!e.engine->setVoiceGain(VoiceHandle{voice.id}, gain_db, at_frame, ramp_frames))
            return commandDropped(kFunction);
        return succeed();
    });
}

segue_result segue_voice_playing(segue_engine* engine, segue_voice voice, int32_t* out_playing) {
    static const char* const kFunction = "segue_voice_playing";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_playing == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_playing is NULL");
        if (!validVoiceHandle(e, voice))
            return fail(SEGUE_ERROR_INVALID_HANDLE, std::string(kFunction) + ": voice " +
                                                        std::to_string(voice.id) + " was never started");
        *out_playing = e.engine->voiceLive(VoiceHandle{voice.id}) ? 1 : 0;
        return succeed();
    });
}

} // extern "C"
