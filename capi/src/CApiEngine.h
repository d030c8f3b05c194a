#pragma once
// The C API's side of an engine (segue.h): what a segue_engine holds, the guard every C function runs its
// body in, and error translation.
//
// Threads: a segue_engine is owned by its control thread (the one that created it). Every member below is
// touched only by that thread, after checkControl() passed; the audio thread (PortAudio's callback or the
// null output's thread) sees only the segue::Engine inside.

#include "segue/core/Drivers.h"
#include "segue/core/Engine.h"
#include "segue/core/Error.h"
#include "segue/core/Scene.h"
#include "segue/segue.h"

#include <cstdint>
#include <deque>
#include <exception>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <unordered_set>
#include <vector>

namespace segue::capi {

// One loaded scene. Heap-allocated so the timeline's pointers to desc and instance stay valid.
struct LoadedScene {
    uint32_t id = 0;
    SceneDesc desc;
    SceneInstance instance;
    std::unique_ptr<SceneTimeline> timeline;
};

// Buses of an unloaded scene, destroyed once the fade of its voices has been rendered.
struct PendingUnload {
    int64_t freeAtFrame = 0;
    std::vector<BusHandle> buses;
};

} // namespace segue::capi

struct segue_engine {
    // ---- immutable after create ----
    std::thread::id controlThread;
    segue_output output = SEGUE_OUTPUT_OFFLINE;
    int64_t lookaheadFrames = 0;
    size_t eventCapacity = 4096;

    // ---- control thread only ----
    std::unique_ptr<segue::Engine> engine;
    std::unique_ptr<segue::PortAudioOutput> device;
    std::unique_ptr<segue::NullOutput> nullOutput;
    uint32_t nextSceneId = 1;
    std::map<uint32_t, std::unique_ptr<segue::capi::LoadedScene>> scenes;
    std::vector<segue::capi::PendingUnload> unloads;
    uint32_t highestVoiceId = 0;            // ids above were never issued (liveness: Engine::voiceLive)
    std::unordered_set<uint32_t> ownSounds; // loaded with segue_sound_load
    std::unordered_set<uint32_t> ownBuses;  // made with segue_bus_create
    std::deque<segue_event> events;         // ready for segue_engine_read_events
    std::vector<segue_event> heldEvents;    // music events waiting for their frame to be rendered
    int64_t eventsDropped = 0;
    int64_t droppedUnreported = 0; // dropped since the last SEGUE_EVENT_OVERFLOW was queued
    int64_t dispatchedUntil = 0;   // the frame timelines and music have been sent up to
};

namespace segue::capi {

// [any] Sets the thread's last error message and returns `code`.
segue_result fail(segue_result code, const std::string& message);
// [any] Clears the thread's last error message and returns SEGUE_OK.
segue_result succeed();
// [any] The C code of a core error code.
segue_result toResult(ErrorCode code);
// [any] fail() with a core Error, the message prefixed with `function`.
segue_result fail(const char* function, const Error& error);

// [any] Registry of live engines (made by segue_engine_create and not destroyed).
void addLiveEngine(const segue_engine* engine);
void removeLiveEngine(const segue_engine* engine);
bool isLiveEngine(const segue_engine* engine);

// The checks at the top of every [control] function taking an engine: a live engine, called on its
// control thread. Returns SEGUE_OK or the error (with its message set).
segue_result checkControl(const segue_engine* engine, const char* function);

// [control] The loaded scene `scene`, or an error: INVALID_HANDLE (0 or never issued), STALE_HANDLE
// (unloaded).
segue_result findScene(segue_engine& engine, segue_scene scene, const char* function, LoadedScene*& out);

// [control] Sends every scene's timeline (and so its music and banks) up to `untilFrame`.
void dispatchScenes(segue_engine& engine, int64_t untilFrame);
// [control] Drains engine and music events into the C queue (music events held until heard) and destroys
// the buses of unloaded scenes whose fades are over.
void collectEvents(segue_engine& engine);
// [control] Appends an event to the ready queue, counting it as dropped when the queue is full; the last
// place is kept for the SEGUE_EVENT_OVERFLOW that reports the drops (queued as soon as there is room).
void pushEvent(segue_engine& engine, const segue_event& event);
// [control] Queues the SEGUE_EVENT_OVERFLOW of drops not yet reported, if there is room.
void reportDroppedEvents(segue_engine& engine);

// [any] The checks of the arguments every timed command shares. SEGUE_OK or the error (message set).
// A frame argument below `lowest`:
segue_result checkFrame(const char* function, const char* name, int64_t value, int64_t lowest);
// gain_db in -300..24, at_frame and ramp_frames >= -1:
segue_result checkGainChange(const char* function, double gainDb, int64_t atFrame, int64_t rampFrames);
// A command the engine dropped: its overflow list was full too (reported by SEGUE_EVENT_OVERFLOW).
segue_result commandDropped(const char* function);
// [control] A live bus handle: INVALID_HANDLE for {0}, STALE_HANDLE for a bus that no longer exists.
segue_result checkBus(const segue_engine& engine, segue_bus bus, const char* function,
                      const char* name = "bus");

// [any] A number as messages show it: the shortest form that reads back the same ("60", "0.25", "nan").
std::string formatValue(double value);
// [any] INVALID_ARGUMENT unless low <= value <= high (NaN is outside): "<function>: <name>: expected
// <low>..<high>[ <unit>], found <value>".
segue_result checkRange(const char* function, const std::string& name, double value, double low, double high,
                        const std::string& unit = "");

// [any] Copies `text` into a fixed buffer, NUL-terminated, truncated.
void copyName(char* out, size_t capacity, const std::string& text);
// [any] A NULL-safe std::string of a C string.
inline std::string text(const char* value) {
    return value ? std::string(value) : std::string();
}

// Runs `body` (returning segue_result), turning any exception into SEGUE_ERROR_INTERNAL or
// SEGUE_ERROR_OUT_OF_MEMORY: no exception leaves a C function.
template <class F> segue_result guarded(const char* function, F&& body) noexcept {
    try {
        return body();
    } catch (const std::bad_alloc&) {
        try {
            return fail(SEGUE_ERROR_OUT_OF_MEMORY, std::string(function) + ": out of memory");
        } catch (...) {
            return SEGUE_ERROR_OUT_OF_MEMORY;
        }
    } catch (const std::exception& e) {
        try {
            return fail(SEGUE_ERROR_INTERNAL, std::string(function) + ": " + e.what());
        } catch (...) {
            return SEGUE_ERROR_INTERNAL;
        }
    } catch (...) {
        try {
            return fail(SEGUE_ERROR_INTERNAL, std::string(function) + ": unknown exception");
        } catch (...) {
            return SEGUE_ERROR_INTERNAL;
        }
    }
}

// guarded() plus checkControl(): the frame of every [control] function that takes an engine.
template <class F> segue_result controlCall(segue_engine* engine, const char* function, F&& body) noexcept {
    return guarded(function, [&]() -> segue_result {
        if (const segue_result checked = checkControl(engine, function); checked != SEGUE_OK) return checked;
        return body(*engine);
    });
}

// A voice that was started and has not ended: INVALID_HANDLE for an id never issued, STALE_HANDLE for
// one that ended (CApiVoices.cpp).
segue_result checkLiveVoice(const segue_engine& e, segue_voice voice, const char* function);

} // namespace segue::capi
