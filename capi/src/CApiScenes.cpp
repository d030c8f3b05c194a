// segue.h: scenes and sounds (buses: CApiBuses.cpp, voices: CApiVoices.cpp).
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"

#include <algorithm>
#include <cmath>

using namespace segue;
using namespace segue::capi;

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

} // extern "C"
