// segue.h: the music of a scene (its "music" section) and its banks (its "banks" section).
//
// Threads: [control] (the thread that created the engine).
#include "CApiEngine.h"

#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"

#include <cmath>

using namespace segue;
using namespace segue::capi;

namespace {

segue_result findMusic(segue_engine& e, segue_scene scene, const char* function, LoadedScene*& loaded,
                       music::MusicEngine*& out) {
    if (const segue_result found = findScene(e, scene, function, loaded); found != SEGUE_OK) return found;
    out = music::findMusicEngine(loaded->instance);
    if (out == nullptr)
        return fail(SEGUE_ERROR_NOT_AVAILABLE, std::string(function) + ": " + loaded->desc.path +
                                                   ": the scene has no \"music\" section");
    return SEGUE_OK;
}

segue_result findBanks(segue_engine& e, segue_scene scene, const char* function, const char* bank,
                       music::BankPlayer*& out) {
    LoadedScene* loaded = nullptr;
    if (const segue_result found = findScene(e, scene, function, loaded); found != SEGUE_OK) return found;
    if (bank == nullptr) return fail(SEGUE_ERROR_NULL_POINTER, std::string(function) + ": bank is NULL");
    out = music::findBankPlayer(loaded->instance);
    if (out == nullptr)
        return fail(SEGUE_ERROR_NOT_AVAILABLE, std::string(function) + ": " + loaded->desc.path +
                                                   ": the scene has no \"banks\" section");
    if (out->findBank(bank) < 0) {
        std::string names;
        for (const auto& b : out->set().banks)
            names += (names.empty() ? "" : ", ") + b.id;
        return fail(SEGUE_ERROR_NOT_FOUND, std::string(function) + ": " + loaded->desc.path +
                                               ": /banks: no bank \"" + bank +
                                               "\" (expected one of: " + names + ")");
    }
    return SEGUE_OK;
}

segue_result checkAt(const char* function, int64_t at_frame) {
    if (at_frame >= -1) return SEGUE_OK;
    return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                std::string(function) + ": at_frame: expected >= -1, found " + std::to_string(at_frame));
}

} // namespace

extern "C" {

segue_result segue_music_set_category(segue_engine* engine, segue_scene scene, const char* category,
                                      int64_t at_frame) {
    static const char* const kFunction = "segue_music_set_category";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        LoadedScene* loaded = nullptr;
        music::MusicEngine* musicEngine = nullptr;
        if (const segue_result r = findMusic(e, scene, kFunction, loaded, musicEngine); r != SEGUE_OK)
            return r;
        if (category == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": category is NULL");
        if (const segue_result r = checkAt(kFunction, at_frame); r != SEGUE_OK) return r;
        if (musicEngine->score().findCategory(category) < 0) {
            std::string names;
            for (const auto& [name, root] : musicEngine->score().categories)
                names += (names.empty() ? "" : ", ") + name;
            return fail(SEGUE_ERROR_NOT_FOUND, std::string(kFunction) + ": " + loaded->desc.path +
                                                   ": /music/categories: no category \"" + category +
                                                   "\" (expected one of: " + names + ")");
        }
        musicEngine->setCategory(category, at_frame);
        return succeed();
    });
}

segue_result segue_music_set_intensity(segue_engine* engine, segue_scene scene, double intensity,
                                       int64_t at_frame, int64_t ramp_frames) {
    static const char* const kFunction = "segue_music_set_intensity";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        LoadedScene* loaded = nullptr;
        music::MusicEngine* musicEngine = nullptr;
        if (const segue_result r = findMusic(e, scene, kFunction, loaded, musicEngine); r != SEGUE_OK)
            return r;
        if (!(intensity >= 0.0 && intensity <= 1.0))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": intensity: expected 0..1, found " +
                                                          std::to_string(intensity));
        if (ramp_frames < 0)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": ramp_frames: expected >= 0, found " +
                                                          std::to_string(ramp_frames));
        if (const segue_result r = checkAt(kFunction, at_frame); r != SEGUE_OK) return r;
        musicEngine->setIntensity(intensity, at_frame, ramp_frames);
        return succeed();
    });
}

segue_result segue_music_trigger_stinger(segue_engine* engine, segue_scene scene, const char* stinger,
                                         int64_t at_frame) {
    static const char* const kFunction = "segue_music_trigger_stinger";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        LoadedScene* loaded = nullptr;
        music::MusicEngine* musicEngine = nullptr;
        if (const segue_result r = findMusic(e, scene, kFunction, loaded, musicEngine); r != SEGUE_OK)
            return r;
        if (stinger == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": stinger is NULL");
        if (const segue_result r = checkAt(kFunction, at_frame); r != SEGUE_OK) return r;
        if (musicEngine->score().findStinger(stinger) < 0) {
            std::string names;
            for (const auto& s : musicEngine->score().stingers)
                names += (names.empty() ? "" : ", ") + s.id;
            return fail(SEGUE_ERROR_NOT_FOUND, std::string(kFunction) + ": " + loaded->desc.path +
                                                   ": /music/stingers: no stinger \"" + stinger +
                                                   "\" (expected one of: " + names + ")");
        }
        musicEngine->triggerStinger(stinger, at_frame);
        return succeed();
    });
}

segue_result segue_music_stop(segue_engine* engine, segue_scene scene, int64_t at_frame,
                              int64_t fade_frames) {
    static const char* const kFunction = "segue_music_stop";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        LoadedScene* loaded = nullptr;
        music::MusicEngine* musicEngine = nullptr;
        if (const segue_result r = findMusic(e, scene, kFunction, loaded, musicEngine); r != SEGUE_OK)
            return r;
        if (fade_frames < 0)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": fade_frames: expected >= 0, found " +
                                                          std::to_string(fade_frames));
        if (const segue_result r = checkAt(kFunction, at_frame); r != SEGUE_OK) return r;
        music::MusicFade fade;
        fade.length = music::MusicLength{.value = double(fade_frames) / double(e.engine->config().sampleRate),
                                         .unit = music::LengthUnit::Seconds};
        musicEngine->stop(fade, music::ExitSync::Immediate, at_frame);
        return succeed();
    });
}

segue_result segue_music_current(segue_engine* engine, segue_scene scene, char* out_category,
                                 int32_t category_capacity, char* out_cue, int32_t cue_capacity) {
    static const char* const kFunction = "segue_music_current";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        LoadedScene* loaded = nullptr;
        music::MusicEngine* musicEngine = nullptr;
        if (const segue_result r = findMusic(e, scene, kFunction, loaded, musicEngine); r != SEGUE_OK)
            return r;
        if (category_capacity < 0 || cue_capacity < 0 || (category_capacity > 0 && out_category == nullptr) ||
            (cue_capacity > 0 && out_cue == nullptr))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) +
                            ": a buffer is NULL while its capacity is above 0, or a capacity < 0");
        copyName(out_category, size_t(category_capacity), musicEngine->currentCategory());
        copyName(out_cue, size_t(cue_capacity), musicEngine->currentCue());
        return succeed();
    });
}

segue_result segue_bank_trigger(segue_engine* engine, segue_scene scene, const char* bank,
                                const char* emitter, int64_t at_frame) {
    static const char* const kFunction = "segue_bank_trigger";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        music::BankPlayer* player = nullptr;
        if (const segue_result r = findBanks(e, scene, kFunction, bank, player); r != SEGUE_OK) return r;
        if (const segue_result r = checkAt(kFunction, at_frame); r != SEGUE_OK) return r;
        player->trigger(bank, text(emitter), at_frame);
        return succeed();
    });
}

segue_result segue_bank_release(segue_engine* engine, segue_scene scene, const char* bank,
                                const char* emitter, int64_t at_frame) {
    static const char* const kFunction = "segue_bank_release";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        music::BankPlayer* player = nullptr;
        if (const segue_result r = findBanks(e, scene, kFunction, bank, player); r != SEGUE_OK) return r;
        if (const segue_result r = checkAt(kFunction, at_frame); r != SEGUE_OK) return r;
        player->release(bank, text(emitter), at_frame);
        return succeed();
    });
}

} // extern "C"
