// segue.h: engines (create, destroy, update, render, stats) and the event queue.
//
// Threads: [control] (the thread that created the engine); render() plays the audio thread's part for
// offline engines, like the offline driver (segue/core/Drivers.h).
#include "CApiEngine.h"

#include "segue/core/Threading.h"
#include "segue/music/MusicScene.h"
#include "segue/music/banks/BankScene.h"
#include "segue/plugins/PluginScene.h"

#include <algorithm>

namespace segue::capi {

namespace {

segue_event makeEvent(segue_event_type type, int64_t frame) {
    segue_event event{};
    event.type = type;
    event.frame = frame;
    return event;
}

// The C form of a music event, or type 0 for one the C API does not report.
segue_event convert(const music::MusicEvent& in, uint32_t sceneId) {
    segue_event_type type = 0;
    switch (in.type) {
    case music::MusicEventType::Beat:
        type = SEGUE_EVENT_BEAT;
        break;
    case music::MusicEventType::Bar:
        type = SEGUE_EVENT_BAR;
        break;
    case music::MusicEventType::CueStart:
        type = SEGUE_EVENT_CUE_START;
        break;
    case music::MusicEventType::CueEnd:
        type = SEGUE_EVENT_CUE_END;
        break;
    case music::MusicEventType::Marker:
        type = SEGUE_EVENT_MARKER;
        break;
    case music::MusicEventType::TransitionScheduled:
        type = SEGUE_EVENT_TRANSITION_SCHEDULED;
        break;
    case music::MusicEventType::TransitionPerformed:
        type = SEGUE_EVENT_TRANSITION;
        break;
    case music::MusicEventType::StingerScheduled:
        type = SEGUE_EVENT_STINGER_SCHEDULED;
        break;
    case music::MusicEventType::StingerPlayed:
        type = SEGUE_EVENT_STINGER_PLAYED;
        break;
    case music::MusicEventType::StingerRejected:
        type = SEGUE_EVENT_STINGER_REJECTED;
        break;
    case music::MusicEventType::CategoryChanged:
        type = SEGUE_EVENT_CATEGORY_CHANGED;
        break;
    case music::MusicEventType::Stopped:
        type = SEGUE_EVENT_MUSIC_STOPPED;
        break;
    }
    segue_event event = makeEvent(type, in.frame);
    event.scene.id = sceneId;
    event.bar = in.bar;
    event.beat = in.beat;
    switch (in.type) {
    case music::MusicEventType::Marker:
        copyName(event.name, sizeof event.name, in.name);
        copyName(event.from, sizeof event.from, in.cue);
        break;
    case music::MusicEventType::CategoryChanged:
        copyName(event.name, sizeof event.name, in.name.empty() ? in.cue : in.name);
        break;
    case music::MusicEventType::StingerRejected:
        copyName(event.name, sizeof event.name, in.cue);
        copyName(event.detail, sizeof event.detail, in.name);
        break;
    default:
        copyName(event.name, sizeof event.name, in.cue);
        copyName(event.from, sizeof event.from, in.from);
        break;
    }
    return event;
}

// Decisions are reported when they are taken; everything else when its frame has been rendered.
bool reportedWhenDecided(const music::MusicEventType type) {
    return type == music::MusicEventType::TransitionScheduled ||
           type == music::MusicEventType::StingerScheduled || type == music::MusicEventType::StingerRejected;
}

} // namespace

void pushEvent(segue_engine& engine, const segue_event& event) {
    reportDroppedEvents(engine);
    // One place stays free for the overflow event (a capacity of 1 keeps none).
    const size_t room = engine.eventCapacity > 1 ? engine.eventCapacity - 1 : 1;
    if (engine.events.size() >= room || engine.droppedUnreported > 0) {
        ++engine.eventsDropped;
        ++engine.droppedUnreported;
        return;
    }
    engine.events.push_back(event);
}

void reportDroppedEvents(segue_engine& engine) {
    if (engine.droppedUnreported == 0 || engine.events.size() >= engine.eventCapacity) return;
    segue_event overflow = makeEvent(SEGUE_EVENT_OVERFLOW, engine.engine->renderedFrames());
    overflow.count = engine.droppedUnreported;
    engine.events.push_back(overflow);
    engine.droppedUnreported = 0;
}

segue_end_reason toCReason(VoiceEndReason reason) {
    switch (reason) {
    case VoiceEndReason::None:
        return SEGUE_END_NONE;
    case VoiceEndReason::Finished:
        return SEGUE_END_FINISHED;
    case VoiceEndReason::Stopped:
        return SEGUE_END_STOPPED;
    case VoiceEndReason::GroupStopped:
        return SEGUE_END_SCENE_UNLOADED;
    case VoiceEndReason::Virtual:
        return SEGUE_END_VIRTUAL;
    case VoiceEndReason::BusDestroyed:
        return SEGUE_END_BUS_DESTROYED;
    case VoiceEndReason::NoSlot:
        return SEGUE_END_NO_SLOT;
    case VoiceEndReason::LoadFailed:
        return SEGUE_END_LOAD_FAILED;
    case VoiceEndReason::Late:
        return SEGUE_END_LATE;
    case VoiceEndReason::Cancelled:
        return SEGUE_END_CANCELLED;
    case VoiceEndReason::UnknownBus:
        return SEGUE_END_UNKNOWN_BUS;
    case VoiceEndReason::TooManyVoices:
        return SEGUE_END_TOO_MANY_VOICES;
    case VoiceEndReason::Dropped:
        return SEGUE_END_DROPPED;
    }
    return SEGUE_END_NONE;
}

void dispatchScenes(segue_engine& engine, int64_t untilFrame) {
    if (untilFrame <= engine.dispatchedUntil) return;
    for (auto& [id, scene] : engine.scenes)
        scene->timeline->dispatch(*engine.engine, untilFrame);
    engine.dispatchedUntil = untilFrame;
}

void collectEvents(segue_engine& engine) {
    engine.engine->update();
    const int64_t heard = engine.engine->renderedFrames();
    std::vector<segue_event> batch;
    for (const EngineEvent& in : engine.engine->takeEvents()) {
        segue_event event{};
        switch (in.type) {
        case EngineEventType::VoiceStarted:
            event = makeEvent(SEGUE_EVENT_VOICE_STARTED, in.frame);
            engine.highestVoiceId = std::max(engine.highestVoiceId, in.voice.id);
            break;
        case EngineEventType::VoiceEnded:
            event = makeEvent(SEGUE_EVENT_VOICE_ENDED, in.frame);
            break;
        case EngineEventType::VoiceStolen:
            event = makeEvent(SEGUE_EVENT_VOICE_STOLEN, in.frame);
            break;
        case EngineEventType::VoiceRejected:
            event = makeEvent(SEGUE_EVENT_VOICE_REJECTED, in.frame);
            break;
        case EngineEventType::QueueOverflow:
            event = makeEvent(SEGUE_EVENT_OVERFLOW, in.frame);
            event.count = in.count;
            break;
        case EngineEventType::CommandsLate:
            event = makeEvent(SEGUE_EVENT_COMMANDS_LATE, in.frame);
            event.count = in.count;
            break;
        case EngineEventType::VoiceLate:
            event = makeEvent(SEGUE_EVENT_VOICE_LATE, in.frame);
            event.count = in.count;
            break;
        default:
            continue; // stream starvation and plug-in faults are counted in the stats
        }
        event.reason = toCReason(in.reason);
        event.voice.id = in.voice.id;
        batch.push_back(event);
    }
    for (auto& [id, scene] : engine.scenes) {
        music::MusicEngine* musicEngine = music::findMusicEngine(scene->instance);
        if (musicEngine == nullptr) continue;
        for (const music::MusicEvent& in : musicEngine->takeEvents()) {
            const segue_event event = convert(in, id);
            if (event.type == 0) continue;
            if (reportedWhenDecided(in.type) || in.frame < heard)
                batch.push_back(event);
            else
                engine.heldEvents.push_back(event);
        }
    }
    // Held music events whose frame has now been heard, in frame order.
    auto heldEnd = std::stable_partition(engine.heldEvents.begin(), engine.heldEvents.end(),
                                         [heard](const segue_event& e) { return e.frame < heard; });
    batch.insert(batch.end(), engine.heldEvents.begin(), heldEnd);
    engine.heldEvents.erase(engine.heldEvents.begin(), heldEnd);
    std::stable_sort(batch.begin(), batch.end(),
                     [](const segue_event& a, const segue_event& b) { return a.frame < b.frame; });
    for (const segue_event& event : batch)
        pushEvent(engine, event);

    // Buses of unloaded scenes, once their voices' fades have been rendered.
    for (auto it = engine.unloads.begin(); it != engine.unloads.end();) {
        if (heard < it->freeAtFrame) {
            ++it;
            continue;
        }
        for (BusHandle bus : it->buses)
            (void)engine.engine->destroyBus(bus);
        it = engine.unloads.erase(it);
    }
}

} // namespace segue::capi

using namespace segue;
using namespace segue::capi;

extern "C" {

segue_engine_config segue_engine_config_default(void) {
    segue_engine_config config{};
    config.struct_size = sizeof(segue_engine_config);
    config.output = SEGUE_OUTPUT_OFFLINE;
    config.sample_rate = 48000;
    config.channels = 2;
    config.block_frames = 512;
    config.voice_capacity = 256;
    config.event_capacity = 4096;
    config.lookahead_frames = -1; // sample_rate / 5
    config.device_name = nullptr;
    config.latency_seconds = 0.0;
    config.interpolation = SEGUE_INTERPOLATION_CUBIC;
    return config;
}

segue_result segue_engine_create(const segue_engine_config* config, segue_engine** out_engine) {
    static const char* const kFunction = "segue_engine_create";
    return guarded(kFunction, [&]() -> segue_result {
        if (config == nullptr || out_engine == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": config and out_engine must not be NULL");
        if (config->struct_size != sizeof(segue_engine_config))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": config.struct_size: expected " +
                            std::to_string(sizeof(segue_engine_config)) +
                            " (fill the config with segue_engine_config_default()), found " +
                            std::to_string(config->struct_size));
        if (config->output != SEGUE_OUTPUT_OFFLINE && config->output != SEGUE_OUTPUT_DEVICE &&
            config->output != SEGUE_OUTPUT_NULL)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) +
                            ": config.output: expected SEGUE_OUTPUT_OFFLINE, _DEVICE or "
                            "_NULL, found " +
                            std::to_string(config->output));
        if (config->event_capacity < 1 || config->event_capacity > (1 << 20))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": config.event_capacity: expected 1..1048576, found " +
                            std::to_string(config->event_capacity));
        // The scene sections of the modules linked into this library.
        music::registerSceneExtensions();
        music::registerBankSceneExtension();
        plugins::registerSceneTypes();

        EngineConfig engineConfig;
        engineConfig.sampleRate = config->sample_rate;
        engineConfig.outputChannels = config->channels;
        engineConfig.blockFrames = config->block_frames;
        engineConfig.voiceCapacity = config->voice_capacity;
        switch (config->interpolation) {
        case SEGUE_INTERPOLATION_LINEAR:
            engineConfig.interpolation = InterpolationTier::Linear;
            break;
        case SEGUE_INTERPOLATION_CUBIC:
            engineConfig.interpolation = InterpolationTier::Cubic;
            break;
        case SEGUE_INTERPOLATION_SINC:
            engineConfig.interpolation = InterpolationTier::Sinc;
            break;
        default:
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) +
                            ": config.interpolation: expected SEGUE_INTERPOLATION_LINEAR, "
                            "_CUBIC or _SINC, found " +
                            std::to_string(config->interpolation));
        }
        engineConfig.renderMode =
            config->output == SEGUE_OUTPUT_OFFLINE ? RenderMode::Offline : RenderMode::RealTime;
        if (auto valid = validate(engineConfig); !valid) return fail(kFunction, valid.error());

        auto engine = std::make_unique<segue_engine>();
        engine->controlThread = std::this_thread::get_id();
        engine->output = config->output;
        engine->eventCapacity = size_t(config->event_capacity);
        engine->lookaheadFrames =
            config->lookahead_frames >= 0 ? config->lookahead_frames : config->sample_rate / 5;
        auto created = Engine::create(engineConfig);
        if (!created) return fail(kFunction, created.error());
        engine->engine = std::move(*created);
        if (config->output == SEGUE_OUTPUT_DEVICE) {
            PortAudioOptions options;
            options.deviceName = text(config->device_name);
            options.latencySeconds = config->latency_seconds;
            auto device = PortAudioOutput::start(*engine->engine, options);
            if (!device) return fail(kFunction, device.error());
            engine->device = std::move(*device);
        } else if (config->output == SEGUE_OUTPUT_NULL) {
            auto output = NullOutput::start(*engine->engine);
            if (!output) return fail(kFunction, output.error());
            engine->nullOutput = std::move(*output);
        }
        addLiveEngine(engine.get());
        *out_engine = engine.release();
        return succeed();
    });
}

segue_result segue_engine_destroy(segue_engine* engine) {
    if (engine == nullptr) return succeed();
    return controlCall(engine, "segue_engine_destroy", [&](segue_engine& e) -> segue_result {
        removeLiveEngine(&e);
        e.device.reset(); // the audio thread stops before anything it renders goes away
        e.nullOutput.reset();
        e.scenes.clear();
        e.engine.reset();
        delete &e;
        return succeed();
    });
}

segue_result segue_engine_update(segue_engine* engine) {
    return controlCall(engine, "segue_engine_update", [&](segue_engine& e) -> segue_result {
        if (e.output != SEGUE_OUTPUT_OFFLINE)
            dispatchScenes(e, e.engine->renderedFrames() + e.lookaheadFrames);
        collectEvents(e);
        return succeed();
    });
}

segue_result segue_engine_render(segue_engine* engine, float* out, int64_t frames) {
    static const char* const kFunction = "segue_engine_render";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (e.output != SEGUE_OUTPUT_OFFLINE)
            return fail(SEGUE_ERROR_WRONG_MODE,
                        std::string(kFunction) +
                            ": the engine plays on a device; only offline engines render here");
        if (frames < 0)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": frames: expected >= 0, found " + std::to_string(frames));
        if (frames > 0 && out == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out is NULL");
        const EngineConfig& config = e.engine->config();
        const int channels = config.outputChannels;
        int64_t done = 0;
        while (done < frames) {
            const int n = int(std::min<int64_t>(config.blockFrames, frames - done));
            dispatchScenes(e, e.engine->renderedFrames() + n);
            e.engine->update();
            e.engine->waitForStreams(n);
            {
                ScopedAudioThread audio;
                e.engine->render(out + done * channels, n);
            }
            done += n;
            collectEvents(e);
        }
        collectEvents(e);
        return succeed();
    });
}

segue_result segue_engine_rendered_frames(segue_engine* engine, int64_t* out_frames) {
    return controlCall(engine, "segue_engine_rendered_frames", [&](segue_engine& e) -> segue_result {
        if (out_frames == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, "segue_engine_rendered_frames: out_frames is NULL");
        *out_frames = e.engine->renderedFrames();
        return succeed();
    });
}

segue_result segue_engine_output_latency_frames(segue_engine* engine, int32_t* out_frames) {
    return controlCall(engine, "segue_engine_output_latency_frames", [&](segue_engine& e) -> segue_result {
        if (out_frames == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, "segue_engine_output_latency_frames: out_frames is NULL");
        *out_frames = e.engine->outputLatencyFrames();
        return succeed();
    });
}

segue_result segue_engine_format(segue_engine* engine, int32_t* out_sample_rate, int32_t* out_channels) {
    return controlCall(engine, "segue_engine_format", [&](segue_engine& e) -> segue_result {
        if (out_sample_rate) *out_sample_rate = e.engine->config().sampleRate;
        if (out_channels) *out_channels = e.engine->config().outputChannels;
        return succeed();
    });
}

segue_result segue_engine_get_stats(segue_engine* engine, segue_engine_stats* out_stats) {
    return controlCall(engine, "segue_engine_get_stats", [&](segue_engine& e) -> segue_result {
        if (out_stats == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, "segue_engine_get_stats: out_stats is NULL");
        const EngineStats stats = e.engine->stats();
        segue_engine_stats s{};
        s.rendered_frames = stats.renderedFrames;
        s.active_voices = stats.activeVoices;
        s.peak_voices = stats.peakVoices;
        s.voices_started = stats.voicesStarted;
        s.voices_stolen = stats.voicesStolen;
        s.commands_dropped = stats.commandsDropped;
        s.events_dropped = stats.eventsDropped + e.eventsDropped;
        s.underruns = e.device ? e.device->underruns() : 0;
        s.commands_deferred = stats.commandsDeferred;
        s.commands_late = stats.commandsLate;
        s.voices_rejected = stats.voicesRejected;
        *out_stats = s;
        return succeed();
    });
}

segue_result segue_engine_get_usage(segue_engine* engine, segue_engine_usage* out_usage) {
    static const char* const kFunction = "segue_engine_get_usage";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_usage == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_usage is NULL");
        if (out_usage->struct_size != sizeof(segue_engine_usage))
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": out_usage->struct_size: expected " +
                            std::to_string(sizeof(segue_engine_usage)) + ", found " +
                            std::to_string(out_usage->struct_size));
        const EngineUsage u = e.engine->usage();
        segue_engine_usage out{};
        out.struct_size = sizeof(segue_engine_usage);
        out.voices = u.liveVoiceIds;
        out.buses = u.buses;
        out.bus_slots_free = u.busSlotsFree;
        out.streams = u.streamsInUse;
        out.sounds = u.sounds;
        out.nodes = u.nodes;
        out.scenes = int32_t(e.scenes.size());
        out.scenes_unloading = int32_t(e.unloads.size());
        out.commands_in_flight = u.commandsInFlight;
        out.commands_waiting = u.commandsWaiting;
        *out_usage = out;
        return succeed();
    });
}

segue_result segue_engine_read_events(segue_engine* engine, segue_event* out, int32_t capacity,
                                      int32_t* out_count) {
    static const char* const kFunction = "segue_engine_read_events";
    return controlCall(engine, kFunction, [&](segue_engine& e) -> segue_result {
        if (out_count == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out_count is NULL");
        if (capacity < 0)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": capacity: expected >= 0, found " +
                                                          std::to_string(capacity));
        if (capacity > 0 && out == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": out is NULL");
        int32_t count = 0;
        while (count < capacity && !e.events.empty()) {
            out[count++] = e.events.front();
            e.events.pop_front();
            if (e.events.empty()) reportDroppedEvents(e);
        }
        reportDroppedEvents(e);
        *out_count = count;
        return succeed();
    });
}

} // extern "C"
