// segue_engine_get_profile (segue.h, "profile"): a live picture of the engine for monitors and overlays.
//
// Threads: [control]. The counters and meters come from Engine::stats() and Engine::busMeter(), which load
// the atomics the audio thread stores after every block; the scenes' bus names and the music's state are
// the control thread's own. Nothing here takes a lock or waits for the audio thread.
#include "CApiEngine.h"

#include "segue/music/MusicEngine.h"
#include "segue/music/MusicScene.h"

#include <algorithm>

namespace segue::capi {
namespace {

void addBus(segue_profile& p, const segue_engine& e, BusHandle bus, uint32_t scene, const std::string& name) {
    ++p.bus_total;
    if (p.bus_count >= SEGUE_PROFILE_MAX_BUSES) return;
    segue_profile_bus& out = p.buses[p.bus_count++];
    const BusMeter meter = e.engine->busMeter(bus);
    out.bus = segue_bus{bus.id};
    out.scene = segue_scene{scene};
    copyName(out.name, sizeof out.name, name);
    out.peak = meter.peak;
    out.rms = meter.rms;
}

} // namespace
} // namespace segue::capi

using namespace segue;
using namespace segue::capi;

segue_result segue_engine_get_profile(segue_engine* engine, segue_profile* out_profile) {
    static const char* const kFunction = "segue_engine_get_profile";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_profile == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_profile is NULL");
        if (out_profile->struct_size != sizeof(segue_profile))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": out_profile->struct_size: expected " +
                                                          std::to_string(sizeof(segue_profile)) + ", found " +
                                                          std::to_string(out_profile->struct_size));
        const EngineStats stats = e.engine->stats();
        segue_profile& p = *out_profile;
        p = segue_profile{};
        p.struct_size = sizeof(segue_profile);
        p.rendered_frames = stats.renderedFrames;
        p.voices_virtual = stats.virtualVoices;
        p.voices_real = std::max(0, stats.activeVoices - stats.virtualVoices);
        p.peak_voices = stats.peakVoices;
        p.voices_started = stats.voicesStarted;
        p.voices_stolen = stats.voicesStolen;
        p.faulty_nodes = stats.faultyNodes;
        p.stream_starved_frames = stats.streamStarvedFrames;
        const BusHandle master = e.engine->masterBus();
        addBus(p, e, master, 0, "master");
        for (const auto& [id, scene] : e.scenes) {
            for (const auto& [name, bus] : scene->instance.buses)
                if (bus.id != master.id) addBus(p, e, bus, id, name);
            if (p.music_scene.id != 0) continue;
            if (const music::MusicEngine* m = music::findMusicEngine(scene->instance)) {
                p.music_scene = segue_scene{id};
                copyName(p.music_category, sizeof p.music_category, m->currentCategory());
                copyName(p.music_cue, sizeof p.music_cue, m->currentCue());
            }
        }
        return succeed();
    });
}
