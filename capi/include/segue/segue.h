/* segue.h: the C API of Segue, for games and for any language with a C foreign-function interface.
 *
 * Design note
 *   - Plain C99: opaque engine pointers, handles that are small structs of one id, fixed-size integer
 *     types, no C++ type crosses this header. Link `Segue::segue` (CMake, static) or
 *     `Segue::segue_shared` (one shared library exporting only the segue_* functions), or `segue`
 *     (pkg-config). Both hold the engine, the plug-in host, the music engine and the banks.
 *   - No exception leaves a function of this header: a failure inside becomes SEGUE_ERROR_INTERNAL (or
 *     SEGUE_ERROR_OUT_OF_MEMORY) with a message.
 *   - Errors: every function that can fail returns a segue_result (SEGUE_OK = 0). The message of the
 *     last call that returned a segue_result on the calling thread is kept in a thread-local buffer:
 *     segue_last_error() (empty after a call that succeeded). Out-parameters are written only on success.
 *   - Threads (the words of segue/core/Threading.h): every function says who may call it.
 *       [control]  the thread that created the engine (the game thread). A [control] function called on
 *                  another thread, or inside the audio callback, does nothing and returns
 *                  SEGUE_ERROR_WRONG_THREAD.
 *       [audio]    the render thread (PortAudio's callback). No C API function runs there: the engine
 *                  renders by itself once started with a device.
 *       [any]      any thread.
 *   - Handles: segue_scene, segue_sound, segue_bus and segue_voice are ids, never pointers; id 0 is never
 *     issued. An id this engine never issued gives SEGUE_ERROR_INVALID_HANDLE; a voice that has ended or a
 *     scene that was unloaded gives SEGUE_ERROR_STALE_HANDLE, which is harmless (nothing was done). An
 *     engine pointer that was destroyed (or never created) gives SEGUE_ERROR_INVALID_HANDLE.
 *   - Time is counted in frames (one frame = one sample per channel) of the engine's sample rate, as
 *     int64_t. Every "at_frame" argument is an absolute engine frame; -1 means "as soon as possible".
 *     Timed calls take their arguments in one order: the value, then `at_frame`, then the duration of the
 *     change (`ramp_frames` or `fade_frames`), as in segue_voice_stop(engine, voice, at_frame, fade_frames).
 *   - Offline engines render when you call segue_engine_render(); device engines render on PortAudio's
 *     thread and segue_engine_update() keeps the scenes' timelines and the music ahead of the play
 *     position. The same calls with the same frames give bit-identical audio in both modes.
 *
 * The reference (docs/api.md) is generated from the comments of this file by tools/gen-api-doc.py: the
 * comment just before a declaration documents it; "---- name ----" comments open sections.
 */
#ifndef SEGUE_SEGUE_H
#define SEGUE_SEGUE_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define SEGUE_API
#elif defined(__GNUC__)
#define SEGUE_API __attribute__((visibility("default")))
#else
#define SEGUE_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- version ------------------------------------------------------------------------------------ */

#define SEGUE_VERSION_MAJOR 0
#define SEGUE_VERSION_MINOR 1
#define SEGUE_VERSION_PATCH 0
/* The version this header describes, as (major << 16) | (minor << 8) | patch. */
#define SEGUE_VERSION ((SEGUE_VERSION_MAJOR << 16) | (SEGUE_VERSION_MINOR << 8) | SEGUE_VERSION_PATCH)

/* [any] The version of the library actually linked, as SEGUE_VERSION packs it. Compare it with
 * SEGUE_VERSION to detect a header/library mismatch. */
SEGUE_API uint32_t segue_version(void);
/* [any] The same version as text, "0.1.0". Static storage. */
SEGUE_API const char* segue_version_string(void);

/* ---- errors ------------------------------------------------------------------------------------- */

typedef int32_t segue_result;
enum {
    SEGUE_OK = 0,
    SEGUE_ERROR_INVALID_ARGUMENT = 1, /* a value out of range, an unknown name, a config not initialised */
    SEGUE_ERROR_NULL_POINTER = 2,     /* a required pointer argument was NULL */
    SEGUE_ERROR_INVALID_HANDLE = 3,   /* 0, an id this engine never issued, or a destroyed engine */
    SEGUE_ERROR_STALE_HANDLE = 4,     /* a voice that ended, a scene that was unloaded: nothing was done */
    SEGUE_ERROR_WRONG_THREAD = 5,     /* a [control] function called off the engine's control thread */
    SEGUE_ERROR_WRONG_MODE = 6,       /* segue_engine_render() on an engine that plays on a device */
    SEGUE_ERROR_FILE_NOT_FOUND = 7,
    SEGUE_ERROR_FILE_UNREADABLE = 8,
    SEGUE_ERROR_UNSUPPORTED_FORMAT = 9,
    SEGUE_ERROR_LIMIT_EXCEEDED = 10,
    SEGUE_ERROR_CORRUPT_FILE = 11,
    SEGUE_ERROR_SCENE_SYNTAX = 12, /* malformed JSON */
    SEGUE_ERROR_SCENE_SCHEMA = 13, /* well-formed JSON of the wrong shape; the message names the place */
    SEGUE_ERROR_ROUTING_CYCLE = 14,
    SEGUE_ERROR_CAPACITY_EXCEEDED = 15, /* voices, buses, queues or events exhausted */
    SEGUE_ERROR_NOT_FOUND = 16, /* a sound, bus, category, stinger, bank or parameter that does not exist */
    SEGUE_ERROR_DEVICE = 17,    /* PortAudio refused */
    SEGUE_ERROR_WRITE_FAILED = 18,
    SEGUE_ERROR_NOT_AVAILABLE = 19, /* the scene has no "music" (or "banks") section */
    SEGUE_ERROR_OUT_OF_MEMORY = 20,
    SEGUE_ERROR_INTERNAL = 21
};

/* [any] A stable lower-case name of a result code ("ok", "invalid-handle", ...). Static storage; an
 * unknown code gives "unknown". */
SEGUE_API const char* segue_result_name(segue_result result);
/* [any] The message of the last call on this thread that returned a segue_result: what failed, naming the
 * file, the place in it and what was expected; "" after a success. Always valid UTF-8 (bytes of a path or
 * name that are not UTF-8 are shown as \xNN). Valid until the next such call on this thread. */
SEGUE_API const char* segue_last_error(void);

/* ---- handles ------------------------------------------------------------------------------------ */

typedef struct segue_engine segue_engine; /* opaque; one per output */
typedef struct segue_scene {
    uint32_t id;
} segue_scene;
typedef struct segue_sound {
    uint32_t id;
} segue_sound;
typedef struct segue_bus {
    uint32_t id;
} segue_bus;
typedef struct segue_voice {
    uint32_t id;
} segue_voice;

/* ---- engine ------------------------------------------------------------------------------------- */

typedef int32_t segue_output;
enum {
    SEGUE_OUTPUT_OFFLINE = 0, /* nothing plays; segue_engine_render() renders into your buffer */
    SEGUE_OUTPUT_DEVICE = 1,  /* real time through PortAudio (device_name, or the default device) */
    SEGUE_OUTPUT_NULL = 2     /* real time on a thread paced by the clock, output discarded (headless) */
};

typedef int32_t segue_interpolation;
enum {
    SEGUE_INTERPOLATION_LINEAR = 0,
    SEGUE_INTERPOLATION_CUBIC = 1, /* the default, as in scene files */
    SEGUE_INTERPOLATION_SINC = 2   /* band-limited: best for pitching up */
};

typedef struct segue_engine_config {
    uint32_t struct_size;     /* set by segue_engine_config_default(); 0 is rejected */
    segue_output output;      /* default SEGUE_OUTPUT_OFFLINE */
    int32_t sample_rate;      /* 8000 .. 192000; default 48000. Scenes are converted to this rate */
    int32_t channels;         /* 1 or 2; default 2 */
    int32_t block_frames;     /* largest block rendered at once, 1 .. 8192; default 512 */
    int32_t voice_capacity;   /* voice slots; default 256 */
    int32_t event_capacity;   /* events kept for segue_engine_read_events(); more are counted as dropped;
                                 default 4096 */
    int64_t lookahead_frames; /* device/null output: how far ahead of the play position update() sends
                                 timeline and music commands; -1 (the default) = sample_rate / 5 */
    const char* device_name;  /* device output: part of a device name; NULL = the default device. Copied */
    double latency_seconds;   /* device output: 0 = the device's default low latency */
    segue_interpolation interpolation; /* default SEGUE_INTERPOLATION_CUBIC. It stands for a scene file's
                                    top-level "interpolation" key (an engine outlives its scenes); events
                                    that name their own interpolation keep it */
} segue_engine_config;

/* [any] A config with every default filled in. */
SEGUE_API segue_engine_config segue_engine_config_default(void);

/* [control] Creates an engine; the calling thread becomes its control thread. With a device or null
 * output the stream starts at once (playing silence until something plays). */
SEGUE_API segue_result segue_engine_create(const segue_engine_config* config, segue_engine** out_engine);
/* [control] Stops the output, unloads every scene and frees the engine. NULL is a no-op (SEGUE_OK). */
SEGUE_API segue_result segue_engine_destroy(segue_engine* engine);

/* [control] Housekeeping, once per game frame: device/null engines send the scenes' timelines and music
 * commands up to the play position plus lookahead_frames; every engine collects the events of what has
 * been heard so far (segue_engine_read_events) and frees what finished voices held. */
SEGUE_API segue_result segue_engine_update(segue_engine* engine);

/* [control] Offline engines only: renders `frames` interleaved frames of `channels` floats into `out`
 * (frames * channels values), driving the scenes' timelines, the music and the banks with exact frames,
 * then collects events as update() does. Any `frames` >= 0 works; a sequence of calls renders the same
 * audio as one call of their total. SEGUE_ERROR_WRONG_MODE for device and null engines. */
SEGUE_API segue_result segue_engine_render(segue_engine* engine, float* out, int64_t frames);

/* [control] The frames rendered so far (the play position). */
SEGUE_API segue_result segue_engine_rendered_frames(segue_engine* engine, int64_t* out_frames);
/* [control] How many frames late the output is: the inserts' latency along the slowest path from a
 * voice to the output (a lookahead limiter, a plug-in's declared latency). Every other path is delayed to
 * match, so everything stays aligned; 0 when no insert reports latency. Changes when inserts change. */
SEGUE_API segue_result segue_engine_output_latency_frames(segue_engine* engine, int32_t* out_frames);
/* [control] The engine's sample rate and channel count (either pointer may be NULL). */
SEGUE_API segue_result segue_engine_format(segue_engine* engine, int32_t* out_sample_rate,
                                           int32_t* out_channels);

typedef struct segue_engine_stats {
    int64_t rendered_frames;
    int32_t active_voices;
    int32_t peak_voices;
    int64_t voices_started;
    int64_t voices_stolen;
    int64_t commands_dropped;  /* the command queue and its overflow list were full: each one returned
                                  SEGUE_ERROR_CAPACITY_EXCEEDED and was reported by SEGUE_EVENT_OVERFLOW */
    int64_t events_dropped;    /* events not read before event_capacity filled up (SEGUE_EVENT_OVERFLOW) */
    int64_t underruns;         /* device output: callbacks PortAudio flagged as late */
    int64_t commands_deferred; /* waited on the game thread for room in the command queue */
    int64_t commands_late;     /* applied after their frame (SEGUE_EVENT_COMMANDS_LATE) */
    int64_t voices_rejected;
} segue_engine_stats;

/* [control] Counters of the engine and its output. */
SEGUE_API segue_result segue_engine_get_stats(segue_engine* engine, segue_engine_stats* out_stats);

/* What is in use now. After a scene is unloaded and its fade has rendered, every figure is back where it
 * was before the scene was loaded: a soak checks that, cycle after cycle. */
typedef struct segue_engine_usage {
    uint32_t struct_size; /* set it to sizeof(segue_engine_usage) */
    int32_t voices;       /* voices alive (waiting for a sound, playing or fading out) */
    int32_t buses;        /* buses alive, master included */
    int32_t bus_slots_free;
    int32_t streams;          /* stream slots open or closing */
    int32_t sounds;           /* sounds loaded or loading */
    int32_t nodes;            /* insert nodes in bus chains */
    int32_t scenes;           /* scenes loaded */
    int32_t scenes_unloading; /* unloaded scenes whose buses wait for their fade to render */
    int32_t commands_in_flight;
    int32_t commands_waiting; /* in the overflow list on the game thread */
} segue_engine_usage;

/* [control] Fills `*out_usage` (its struct_size must be set). */
SEGUE_API segue_result segue_engine_get_usage(segue_engine* engine, segue_engine_usage* out_usage);

/* ---- scenes ------------------------------------------------------------------------------------- */

/* [control] Loads a scene file (docs/scene-format.md, with optional "music" and "banks" sections and
 * plug-in inserts) into the engine, all or nothing: its sounds, buses and effects, its timeline, its music
 * and its banks. The scene is converted to the engine's sample rate. Its timeline, music and banks count
 * from the frame it is loaded at: the first frame not yet rendered (offline) or not yet sent ahead (real
 * time, lookahead_frames later), so nothing of a level loaded mid-game is late. Each loaded scene is an
 * instance of its own: its buses, voices and pending starts belong to it, so any number of scenes may be
 * loaded at once, the same file twice included (bus ids are scoped per instance: segue_scene_bus_find).
 * Errors name the file and the place in it (a JSON pointer): SEGUE_ERROR_FILE_NOT_FOUND, _SCENE_SYNTAX,
 * _SCENE_SCHEMA, ... and nothing of the scene stays loaded. */
SEGUE_API segue_result segue_scene_load(segue_engine* engine, const char* path, segue_scene* out_scene);
/* [control] Unloads a scene: fades out that scene's voices over `fade_frames` (>= 0), cancels its starts
 * already sent ahead for later frames, and drops its timeline, music and banks now; other scenes' voices
 * play on. Its buses and sounds are freed once the fade has been rendered. The same file may be loaded
 * again at once. The handle is stale from now on. */
SEGUE_API segue_result segue_scene_unload(segue_engine* engine, segue_scene scene, int64_t fade_frames);
/* [control] Whether the scene's timeline, music and banks have nothing more to start (1) or not (0). */
SEGUE_API segue_result segue_scene_finished(segue_engine* engine, segue_scene scene, int32_t* out_finished);

/* ---- sounds and buses --------------------------------------------------------------------------- */

/* [control] The sound a loaded scene knows by `sound_id` (its "sounds" entry). */
SEGUE_API segue_result segue_sound_find(segue_engine* engine, segue_scene scene, const char* sound_id,
                                        segue_sound* out_sound);
/* [control] Decodes an audio file (WAV, FLAC, AIFF, Ogg ...) and waits for it. */
SEGUE_API segue_result segue_sound_load(segue_engine* engine, const char* path, segue_sound* out_sound);
/* [control] Starts decoding an audio file and returns at once; the game thread never waits for it. A
 * voice may be played from the sound at once: it starts when the sound arrives (on its start_frame if the
 * sound arrives in time; else at once, reported by SEGUE_EVENT_VOICE_LATE, or not at all with
 * params.reject_if_late), and is rejected (SEGUE_EVENT_VOICE_REJECTED) if the load fails. */
SEGUE_API segue_result segue_sound_load_async(segue_engine* engine, const char* path, segue_sound* out_sound);

typedef int32_t segue_sound_state;
enum {
    SEGUE_SOUND_LOADING = 1,
    SEGUE_SOUND_READY = 2,
    SEGUE_SOUND_FAILED = 3 /* segue_sound_wait() returns the error */
};
/* [control] Where a sound's load stands; never waits. */
SEGUE_API segue_result segue_sound_state_get(segue_engine* engine, segue_sound sound,
                                             segue_sound_state* out_state);
/* [control] Waits for a sound's load; returns its error (naming the file) when it failed. */
SEGUE_API segue_result segue_sound_wait(segue_engine* engine, segue_sound sound);
/* [control] Frees a sound from segue_sound_load() once no voice plays it. Scene sounds are freed with
 * their scene (SEGUE_ERROR_INVALID_ARGUMENT). */
SEGUE_API segue_result segue_sound_unload(segue_engine* engine, segue_sound sound);

/* [control] The master bus. */
SEGUE_API segue_result segue_bus_master(segue_engine* engine, segue_bus* out_bus);
/* [control] A bus of any loaded scene by its id ("master" included). SEGUE_ERROR_INVALID_ARGUMENT when
 * more than one loaded scene has a bus of that id: ask segue_scene_bus_find. */
SEGUE_API segue_result segue_bus_find(segue_engine* engine, const char* bus_id, segue_bus* out_bus);
/* [control] The bus that one loaded scene knows by `bus_id` ("master" included). */
SEGUE_API segue_result segue_scene_bus_find(segue_engine* engine, segue_scene scene, const char* bus_id,
                                            segue_bus* out_bus);
/* [control] Sets a bus gain in dB (-300 .. +24), ramped over `ramp_frames` (-1 = the engine's 5 ms
 * smoothing) starting at `at_frame` (-1 = the next block). */
SEGUE_API segue_result segue_bus_set_gain(segue_engine* engine, segue_bus bus, double gain_db,
                                          int64_t at_frame, int64_t ramp_frames);

/* What segue_bus_create makes. */
typedef struct segue_bus_desc {
    uint32_t struct_size; /* set by segue_bus_desc_default(); 0 is rejected */
    const char* name;     /* required, unique among the engine's buses (a scene's are "scene<id>/<bus>") */
    segue_bus parent;     /* {0} = the master */
    double gain_db;       /* -300 .. +24; default 0 */
    int32_t muted;        /* 1 = starts muted; default 0 */
} segue_bus_desc;

/* [any] A bus description with every default filled in. */
SEGUE_API segue_bus_desc segue_bus_desc_default(void);
/* [control] Creates a bus of the game's own (no scene's). SEGUE_ERROR_CAPACITY_EXCEEDED when all 64 bus
 * slots are in use (the master's, every loaded scene's and the game's own; a destroyed bus gives its slot
 * back); SEGUE_ERROR_STALE_HANDLE for a parent that no longer exists. */
SEGUE_API segue_result segue_bus_create(segue_engine* engine, const segue_bus_desc* desc, segue_bus* out_bus);
/* [control] Destroys a bus made by segue_bus_create. Its voices end (SEGUE_END_BUS_DESTROYED), its children
 * move to its parent and the sends to it go. A scene's buses go with their scene
 * (SEGUE_ERROR_INVALID_ARGUMENT), the master never. The handle is stale from now on, also when a later bus
 * takes its slot. */
SEGUE_API segue_result segue_bus_destroy(segue_engine* engine, segue_bus bus);
/* [control] Routes `bus` into `parent`. SEGUE_ERROR_INVALID_ARGUMENT for the master,
 * SEGUE_ERROR_ROUTING_CYCLE for a parent that the bus feeds. */
SEGUE_API segue_result segue_bus_set_parent(segue_engine* engine, segue_bus bus, segue_bus parent);

typedef int32_t segue_send_tap;
enum {
    SEGUE_SEND_POST_FADER = 0, /* after the bus's gain and mute */
    SEGUE_SEND_PRE_FADER = 1   /* after its inserts and its mute, before its gain */
};
/* [control] Sends `from` into `to` at gain_db (-300 .. +24), replacing an existing send between them.
 * SEGUE_ERROR_ROUTING_CYCLE for a send to itself or one that would close a loop. */
SEGUE_API segue_result segue_bus_set_send(segue_engine* engine, segue_bus from, segue_bus to, double gain_db,
                                          segue_send_tap tap);
/* [control] The level of the send from `from` to `to`: gain_db (-300 .. +24) from `at_frame` (-1 = the next
 * block), reached over ramp_frames (a per-sample ramp; -1 = the engine's gain smoothing, 0 = a step), as
 * segue_bus_set_gain. SEGUE_ERROR_NOT_FOUND when there is no such send. */
SEGUE_API segue_result segue_bus_set_send_gain(segue_engine* engine, segue_bus from, segue_bus to,
                                               double gain_db, int64_t at_frame, int64_t ramp_frames);
/* [control] Removes the send from `from` to `to`; SEGUE_ERROR_NOT_FOUND when there is none. */
SEGUE_API segue_result segue_bus_remove_send(segue_engine* engine, segue_bus from, segue_bus to);
/* [control] Mutes (1) or unmutes (0) a bus at `at_frame` (-1 = the next block), with the engine's smoothing.
 */
SEGUE_API segue_result segue_bus_set_mute(segue_engine* engine, segue_bus bus, int32_t muted,
                                          int64_t at_frame);
/* [control] Solos (1) or unsolos (0) a bus at `at_frame`: while any bus is soloed, only soloed buses, the
 * buses under them and the buses above them sound. */
SEGUE_API segue_result segue_bus_set_solo(segue_engine* engine, segue_bus bus, int32_t soloed,
                                          int64_t at_frame);
/* [control] Replaces a bus's insert chain with the one `inserts_json` describes, written as a bus's inserts
 * in a scene file: {"inserts": [{"type": "filter", "params": {"cutoff_hz": 800}}, {"type": "plugin", "id":
 * "lv2:http://..."}]} (at most 16; every built-in, Segue plug-in and LV2 type). Errors name the JSON pointer:
 * "segue_bus_set_inserts: inserts_json: /inserts/0/params/q: expected ...". Inserts already live elsewhere
 * are not shared: every call makes new instances, prepared here (never on the audio thread). On any error the
 * chain is unchanged. */
SEGUE_API segue_result segue_bus_set_inserts(segue_engine* engine, segue_bus bus, const char* inserts_json);
/* [control] Sets parameter `parameter` (by name, as in the scene file) of insert `insert` (0-based) of `bus`
 * to `value` at `at_frame` (-1 = the next block); the node smooths the change. SEGUE_ERROR_NOT_FOUND for a
 * name the insert does not have (the message lists the names), SEGUE_ERROR_INVALID_ARGUMENT for a value
 * outside the parameter's range (the message gives the range and unit) or an insert index out of range. */
SEGUE_API segue_result segue_bus_set_parameter(segue_engine* engine, segue_bus bus, int32_t insert,
                                               const char* parameter, double value, int64_t at_frame);

#define SEGUE_UNIT_CAPACITY 16
typedef struct segue_parameter_info {
    uint32_t struct_size; /* the caller sets sizeof(segue_parameter_info) */
    double min_value;
    double max_value;
    double default_value;
    char unit[SEGUE_UNIT_CAPACITY]; /* "Hz", "dB", "s", ... ("" when it has none), NUL-terminated */
} segue_parameter_info;
/* [control] The range, default and unit of parameter `parameter` of insert `insert` of `bus`. */
SEGUE_API segue_result segue_bus_get_parameter_info(segue_engine* engine, segue_bus bus, int32_t insert,
                                                    const char* parameter, segue_parameter_info* out_info);

/* ---- voices ------------------------------------------------------------------------------------- */

typedef struct segue_play_params {
    uint32_t struct_size;   /* set by segue_play_params_default(); 0 is rejected */
    segue_bus bus;          /* {0} = the master */
    double gain_db;         /* default 0 */
    double pan;             /* -1 (left) .. +1 (right); default 0 */
    double pitch_semitones; /* default 0 */
    int32_t loop;           /* 1 = loop the whole sound; default 0 */
    int32_t priority;       /* larger survives voice stealing longer; default 0 */
    int64_t start_frame;    /* engine frame to start at; -1 = the next block */
    int64_t fade_in_frames; /* default 0 */
    int32_t reject_if_late; /* the sound is still loading and arrives after start_frame: 1 = do not start
                               (SEGUE_EVENT_VOICE_REJECTED), 0 = start at once (SEGUE_EVENT_VOICE_LATE) */
} segue_play_params;

/* [any] Play parameters with every default filled in. */
SEGUE_API segue_play_params segue_play_params_default(void);

/* [control] Starts a voice; `params` may be NULL for the defaults (gain_db -300..24). Never waits, not even
 * for a sound that is still loading (see segue_sound_load_async). SEGUE_ERROR_INVALID_HANDLE for a sound
 * that is unknown or failed to load, SEGUE_ERROR_CAPACITY_EXCEEDED when the command could not even wait on
 * the game thread (its overflow list is full too; reported by SEGUE_EVENT_OVERFLOW). Whether a voice slot
 * is free is decided on the audio thread: a voice that finds none is reported by a
 * SEGUE_EVENT_VOICE_REJECTED or steals another (SEGUE_EVENT_VOICE_STOLEN). */
SEGUE_API segue_result segue_voice_play(segue_engine* engine, segue_sound sound,
                                        const segue_play_params* params, segue_voice* out_voice);
/* [control] Stops a voice at `at_frame` (-1 = the next block) with a linear fade of `fade_frames` (>= 0).
 * A voice that already ended gives SEGUE_ERROR_STALE_HANDLE (nothing to do); a dropped command
 * SEGUE_ERROR_CAPACITY_EXCEEDED, as for every command below. */
SEGUE_API segue_result segue_voice_stop(segue_engine* engine, segue_voice voice, int64_t at_frame,
                                        int64_t fade_frames);
/* [control] Sets a voice's gain in dB, ramped over `ramp_frames` (-1 = the engine's smoothing) from
 * `at_frame` (-1 = the next block). */
SEGUE_API segue_result segue_voice_set_gain(segue_engine* engine, segue_voice voice, double gain_db,
                                            int64_t at_frame, int64_t ramp_frames);
/* [control] Sets a voice's pitch in semitones (-48 .. +48) from `at_frame`, ramped over `ramp_frames` (-1 =
 * the engine's smoothing, 0 = a step). */
SEGUE_API segue_result segue_voice_set_pitch(segue_engine* engine, segue_voice voice, double semitones,
                                             int64_t at_frame, int64_t ramp_frames);
/* [control] Sets a voice's pan (-1 left .. +1 right) from `at_frame`, ramped over `ramp_frames`. */
SEGUE_API segue_result segue_voice_set_pan(segue_engine* engine, segue_voice voice, double pan,
                                           int64_t at_frame, int64_t ramp_frames);
/* [control] Whether a voice is still alive (1: waiting for its sound, playing or fading out) or has ended
 * (0), as far as segue_engine_update() has learnt. */
SEGUE_API segue_result segue_voice_playing(segue_engine* engine, segue_voice voice, int32_t* out_playing);

/* ---- 3D voices and listeners (docs/spatial.md) ------------------------------------------------- */

/* Metres (or metres per second, or a direction of any length) in Segue's space: right-handed, +x right,
 * +y up, -z forward. */
typedef struct segue_vec3 {
    double x, y, z;
} segue_vec3;

typedef int32_t segue_distance_model;
enum {
    SEGUE_DISTANCE_NONE = 0,
    SEGUE_DISTANCE_INVERSE = 1,
    SEGUE_DISTANCE_INVERSE_CLAMPED = 2, /* the default */
    SEGUE_DISTANCE_LINEAR = 3,
    SEGUE_DISTANCE_LINEAR_CLAMPED = 4,
    SEGUE_DISTANCE_EXPONENT = 5,
    SEGUE_DISTANCE_EXPONENT_CLAMPED = 6
};

/* What makes a voice a 3D voice (segue_voice_play_3d). */
typedef struct segue_voice_3d {
    uint32_t struct_size;                /* set by segue_voice_3d_default(); 0 is rejected */
    segue_vec3 position;                 /* metres, at the voice's start */
    segue_vec3 velocity;                 /* metres per second */
    segue_vec3 direction;                /* where its cone points; {0, 0, 0} = omnidirectional */
    segue_distance_model distance_model; /* default SEGUE_DISTANCE_INVERSE_CLAMPED */
    double reference_distance_m;         /* > 0, default 1 */
    double max_distance_m;               /* >= reference_distance_m, default 100 */
    double rolloff;                      /* >= 0, default 1 */
    double cone_inner_deg;               /* full angle 0 .. 360, default 360 */
    double cone_outer_deg;               /* cone_inner_deg .. 360, default 360 */
    double cone_outer_gain_db;           /* outside the outer cone, -120 .. 0, default -120 */
    double cone_outer_lowpass_hz;        /* outside the outer cone; 0 = none (default) */
    double doppler_factor;               /* 0 .. 10: 1 physical (default), 0 none */
    double spread;                       /* 0 (a point, default) .. 1 (every speaker) */
    double occlusion;                    /* 0 .. 1, default 0 */
    double obstruction;                  /* 0 .. 1, default 0 */
    double occluded_gain_db;             /* at occlusion 1: -120 .. 0, default -18 */
    double occluded_lowpass_hz;          /* at occlusion 1: default 1000; 0 = none */
    double obstructed_gain_db;           /* at obstruction 1: default -9 */
    double obstructed_lowpass_hz;        /* at obstruction 1: default 3000 */
} segue_voice_3d;

/* [any] A 3D description with every default filled in. */
SEGUE_API segue_voice_3d segue_voice_3d_default(void);
/* [control] segue_voice_play for a 3D voice: heard by the nearest enabled listener, attenuated, panned
 * over the output's speakers and delayed by its distance (doppler). SEGUE_ERROR_INVALID_ARGUMENT names the
 * field of `spatial` that is wrong (NaN, a range, struct_size), SEGUE_ERROR_NULL_POINTER for NULL. */
SEGUE_API segue_result segue_voice_play_3d(segue_engine* engine, segue_sound sound,
                                           const segue_play_params* params, const segue_voice_3d* spatial,
                                           segue_voice* out_voice);
/* [control] Moves a 3D voice: at `at_frame` (-1 = the next block) it is at `position`, moving at
 * `velocity`, its cone along `direction`; the engine moves it in a straight line per sample from there
 * (docs/spatial.md). SEGUE_ERROR_INVALID_ARGUMENT for NaN or a 2D voice, SEGUE_ERROR_STALE_HANDLE for a
 * voice that ended. */
SEGUE_API segue_result segue_voice_set_3d(segue_engine* engine, segue_voice voice, segue_vec3 position,
                                          segue_vec3 velocity, segue_vec3 direction, int64_t at_frame);
/* [control] A 3D voice's occlusion and obstruction (0 .. 1) from `at_frame`, moving there over
 * `ramp_frames` (-1 = the engine's smoothing). */
SEGUE_API segue_result segue_voice_set_occlusion(segue_engine* engine, segue_voice voice, double occlusion,
                                                 double obstruction, int64_t at_frame, int64_t ramp_frames);
/* [control] Listener `index` (0 .. 3): position and velocity move as a voice's do; `forward` and `up` (not
 * zero, not parallel) orient it. Listener 0 starts enabled at the origin looking down -z. */
SEGUE_API segue_result segue_listener_set(segue_engine* engine, int32_t index, segue_vec3 position,
                                          segue_vec3 velocity, segue_vec3 forward, segue_vec3 up,
                                          int64_t at_frame);
/* [control] Enables (1) or disables (0) listener `index` from `at_frame`; each 3D voice is heard by the
 * nearest enabled listener, and none at all when every listener is disabled. */
SEGUE_API segue_result segue_listener_enable(segue_engine* engine, int32_t index, int32_t enabled,
                                             int64_t at_frame);

/* ---- events ------------------------------------------------------------------------------------- */

typedef int32_t segue_event_type;
enum {
    SEGUE_EVENT_VOICE_STARTED = 1,
    SEGUE_EVENT_VOICE_ENDED = 2, /* played to its end or stopped; `frame` is its last frame + 1 */
    SEGUE_EVENT_VOICE_STOLEN = 3,
    SEGUE_EVENT_VOICE_REJECTED = 4, /* never started: `reason` says why */
    SEGUE_EVENT_VOICE_LATE = 5,     /* its sound arrived late: it started `count` frames after start_frame */
    SEGUE_EVENT_BEAT = 10,          /* `bar`, `beat` */
    SEGUE_EVENT_BAR = 11,           /* `bar` (beat 1) */
    SEGUE_EVENT_CUE_START = 12,     /* `name` = the cue */
    SEGUE_EVENT_CUE_END = 13,       /* `name` = the cue that stopped being current (its tail may sound on) */
    SEGUE_EVENT_MARKER = 14,        /* `name` = the marker, `from` = its cue */
    SEGUE_EVENT_TRANSITION_SCHEDULED = 15, /* `frame` = when it will happen, `name` = to, `from` = from */
    SEGUE_EVENT_TRANSITION = 16,           /* `name` = the cue entered, `from` = the cue left */
    SEGUE_EVENT_STINGER_SCHEDULED = 17,
    SEGUE_EVENT_STINGER_PLAYED = 18,   /* `name` = the stinger */
    SEGUE_EVENT_STINGER_REJECTED = 19, /* `name` = the stinger, `detail` = why */
    SEGUE_EVENT_CATEGORY_CHANGED = 20, /* `name` = the new music category */
    SEGUE_EVENT_MUSIC_STOPPED = 21,
    SEGUE_EVENT_OVERFLOW = 30,     /* `count` events or commands were dropped (a queue was full) */
    SEGUE_EVENT_COMMANDS_LATE = 31 /* `count` commands were applied after their frame, at `frame` */
};

/* Why a voice ended (SEGUE_EVENT_VOICE_ENDED) or never started (SEGUE_EVENT_VOICE_REJECTED). */
typedef int32_t segue_end_reason;
enum {
    SEGUE_END_NONE = 0,
    SEGUE_END_FINISHED = 1,
    SEGUE_END_STOPPED = 2,
    SEGUE_END_SCENE_UNLOADED = 3,
    SEGUE_END_VIRTUAL = 4,
    SEGUE_END_BUS_DESTROYED = 5,
    SEGUE_END_NO_SLOT = 6,
    SEGUE_END_LOAD_FAILED = 7,
    SEGUE_END_LATE = 8,
    SEGUE_END_CANCELLED = 9,
    SEGUE_END_UNKNOWN_BUS = 10,
    SEGUE_END_TOO_MANY_VOICES = 11,
    SEGUE_END_DROPPED = 12
};

#define SEGUE_EVENT_NAME_CAPACITY 64

typedef struct segue_event {
    segue_event_type type;
    segue_scene scene;                    /* music events: the scene whose music sent it; {0} otherwise */
    int64_t frame;                        /* engine frame it happens at */
    segue_voice voice;                    /* voice events */
    int64_t bar;                          /* music events: 1-based bar since the music started */
    int32_t beat;                         /* music events: 1-based beat in the bar */
    int64_t count;                        /* SEGUE_EVENT_OVERFLOW, _COMMANDS_LATE, _VOICE_LATE */
    segue_end_reason reason;              /* SEGUE_EVENT_VOICE_ENDED, _VOICE_REJECTED */
    char name[SEGUE_EVENT_NAME_CAPACITY]; /* NUL-terminated, cut on a UTF-8 boundary; "" when unused */
    char from[SEGUE_EVENT_NAME_CAPACITY];
    char
        detail[SEGUE_EVENT_NAME_CAPACITY]; /* SEGUE_EVENT_STINGER_REJECTED: why ("pending": a play of it waits
                                              on the same sync frame; "cooldown": within its cooldown_s) */
} segue_event;

/* [control] Copies up to `capacity` events, oldest first, into `out` and removes them; `*out_count` gets
 * how many (fewer than `capacity`: the queue is empty now). Events are collected by update() and render(),
 * in frame order per collection; music events are held back until their frame has been rendered, so a beat
 * arrives when it is heard (scheduled and rejected events: when they are decided). When event_capacity
 * events wait unread, newer ones are dropped and counted in segue_engine_stats.events_dropped. */
SEGUE_API segue_result segue_engine_read_events(segue_engine* engine, segue_event* out, int32_t capacity,
                                                int32_t* out_count);
/* [any] A stable lower-case name of an event type ("voice-ended", "beat", ...); "unknown" otherwise. */
SEGUE_API const char* segue_event_type_name(segue_event_type type);

/* ---- ducking (docs/parameters.md#ducking-and-sidechain) ------------------------------------------ */

typedef struct segue_duck_rule_handle {
    uint32_t id;
} segue_duck_rule_handle;
typedef int32_t segue_duck_trigger;
enum {
    SEGUE_DUCK_ON_VOICES = 0, /* while a voice plays on the source bus or a bus below it */
    SEGUE_DUCK_ON_LEVEL = 1   /* while the source's post-fader peak is at or above threshold_db */
};
/* A ducking rule: `target` is turned down by up to depth_db while `source` is active. */
typedef struct segue_duck_rule {
    uint32_t struct_size; /* set by segue_duck_rule_default(); 0 is rejected */
    segue_bus target, source;
    segue_duck_trigger trigger; /* default SEGUE_DUCK_ON_VOICES */
    double depth_db;            /* -96 .. 0; default -12 */
    double threshold_db;        /* SEGUE_DUCK_ON_LEVEL only: -120 .. 0; default -40 */
    int64_t attack_frames;      /* 0 dB to depth_db, linear in dB; default 480 */
    int64_t hold_frames;        /* engaged this long after the trigger ends; default 0 */
    int64_t release_frames;     /* depth_db back to 0 dB; default 12000 */
} segue_duck_rule;
/* [any] A rule with every default filled in (target and source {0}: set both). */
SEGUE_API segue_duck_rule segue_duck_rule_default(void);
/* [control] Adds a ducking rule, computed per sample on the audio thread from the next block; the source
 * is mixed before the target. SEGUE_ERROR_INVALID_ARGUMENT for a value out of range, a bus ducking itself
 * or a rule that would close a cycle (the message says which), SEGUE_ERROR_CAPACITY_EXCEEDED past 64 rules,
 * SEGUE_ERROR_STALE_HANDLE for a bus that no longer exists. A rule ends with its target or source bus. */
SEGUE_API segue_result segue_duck_rule_add(segue_engine* engine, const segue_duck_rule* rule,
                                           segue_duck_rule_handle* out_rule);
/* [control] Removes a rule; SEGUE_ERROR_NOT_FOUND for a removed or ended one. */
SEGUE_API segue_result segue_duck_rule_remove(segue_engine* engine, segue_duck_rule_handle rule);

/* ---- game parameters (the scene's "parameters" section, docs/parameters.md) ------------------------ */

/* [control] Sets game parameter `parameter` of `scene` to `value` (within the parameter's min .. max) from
 * `at_frame` (-1 = now: the frame the scene has been sent up to; an earlier frame is moved there). The value
 * moves at the parameter's seek speed and its targets (bus gains, mutes, insert parameters) follow its
 * curves, frame-exact. SEGUE_ERROR_NOT_FOUND for a parameter the scene does not have (the message lists
 * them), SEGUE_ERROR_INVALID_ARGUMENT for a value out of range. */
SEGUE_API segue_result segue_parameter_set(segue_engine* engine, segue_scene scene, const char* parameter,
                                           double value, int64_t at_frame);
/* A global game parameter of one scene, found once by name: a game that sets many parameters every frame
 * sets them by id and skips the lookup by name. Valid while the scene is loaded. */
typedef struct segue_parameter_id {
    int32_t index;
} segue_parameter_id;
/* [control] The id of global game parameter `parameter` of `scene`: SEGUE_ERROR_NOT_FOUND for a parameter
 * the scene does not have, SEGUE_ERROR_INVALID_ARGUMENT for a voice parameter (set those on a voice). */
SEGUE_API segue_result segue_parameter_find(segue_engine* engine, segue_scene scene, const char* parameter,
                                            segue_parameter_id* out_id);
/* [control] segue_parameter_set by id; SEGUE_ERROR_NOT_FOUND for an id `scene` did not give. */
SEGUE_API segue_result segue_parameter_set_by_id(segue_engine* engine, segue_scene scene,
                                                 segue_parameter_id id, double value, int64_t at_frame);
/* [control] The value a game parameter was last set to (its default before any set). */
SEGUE_API segue_result segue_parameter_get(segue_engine* engine, segue_scene scene, const char* parameter,
                                           double* out_value);
/* [control] Sets voice parameter `parameter` (one with "scope": "voice") of `voice` to `value` from
 * `at_frame` (-1 = now). Each voice of a sound the parameter targets has its own value, starting at the
 * default; the voice's gain, pitch and pan follow the curves, frame-exact, as for segue_parameter_set.
 * Voices started with segue_voice_play of a scene's sound (segue_sound_find) and the scene's own plays
 * have them. SEGUE_ERROR_NOT_FOUND for a voice without voice parameters or a parameter its sound does not
 * have (the message lists them), SEGUE_ERROR_INVALID_ARGUMENT for a value out of range or the id of a
 * global parameter, SEGUE_ERROR_STALE_HANDLE for a voice that ended. */
SEGUE_API segue_result segue_voice_set_parameter(segue_engine* engine, segue_voice voice,
                                                 const char* parameter, double value, int64_t at_frame);
/* [control] The value a voice parameter of `voice` was last set to (its default before any set). */
SEGUE_API segue_result segue_voice_get_parameter(segue_engine* engine, segue_voice voice,
                                                 const char* parameter, double* out_value);

/* ---- snapshots (the scene's "snapshots" section, docs/parameters.md#snapshots) --------------------- */

/* [control] Starts snapshot `snapshot` of `scene` from `at_frame` (-1 = now, as for segue_parameter_set):
 * its weight rises from where it is to 1 at its fade-in rate, and its bus gains and insert parameters blend
 * over the mix by the documented rule. Starting an active snapshot changes nothing.
 * SEGUE_ERROR_NOT_FOUND for a snapshot the scene does not have (the message lists them). */
SEGUE_API segue_result segue_snapshot_start(segue_engine* engine, segue_scene scene, const char* snapshot,
                                            int64_t at_frame);
/* [control] Stops snapshot `snapshot` from `at_frame` (-1 = now): its weight falls to 0 at its fade-out
 * rate. */
SEGUE_API segue_result segue_snapshot_stop(segue_engine* engine, segue_scene scene, const char* snapshot,
                                           int64_t at_frame);
/* [control] Whether `snapshot` was last started (1) or stopped (0), and its weight (fade envelope times
 * intensity, 0 to 1) at `at_frame` (-1 = now) as scheduled; either out-parameter may be NULL. */
SEGUE_API segue_result segue_snapshot_get_state(segue_engine* engine, segue_scene scene, const char* snapshot,
                                                int64_t at_frame, int32_t* out_active, double* out_weight);

/* ---- music (the scene's "music" section; SEGUE_ERROR_NOT_AVAILABLE without one) ------------------ */

/* [control] Asks the music of `scene` to move to category `category` (a key of the score's "categories") at
 * `at_frame` (-1 = now: the frame the music has been sent up to). The transition rules of the score decide
 * where it lands. SEGUE_ERROR_NOT_FOUND for a category the score does not have. */
SEGUE_API segue_result segue_music_set_category(segue_engine* engine, segue_scene scene, const char* category,
                                                int64_t at_frame);
/* [control] Sets the music intensity (0 .. 1) from `at_frame`, reached over `ramp_frames` (>= 0). */
SEGUE_API segue_result segue_music_set_intensity(segue_engine* engine, segue_scene scene, double intensity,
                                                 int64_t at_frame, int64_t ramp_frames);
/* [control] Plays stinger `stinger` on its sync point after `at_frame`. A trigger within its cooldown, or one
 * whose sync frame already has a play of it waiting, is rejected by the music (a SEGUE_EVENT_STINGER_REJECTED
 * event whose `detail` says which), not by this call. */
SEGUE_API segue_result segue_music_trigger_stinger(segue_engine* engine, segue_scene scene,
                                                   const char* stinger, int64_t at_frame);
/* [control] Stops the music from `at_frame` with a fade of `fade_frames` (>= 0). */
SEGUE_API segue_result segue_music_stop(segue_engine* engine, segue_scene scene, int64_t at_frame,
                                        int64_t fade_frames);
/* [control] The current music category and cue, NUL-terminated and truncated to `capacity` bytes on a UTF-8
 * character boundary (either buffer may be NULL when its capacity is 0). */
SEGUE_API segue_result segue_music_current(segue_engine* engine, segue_scene scene, char* out_category,
                                           int32_t category_capacity, char* out_cue, int32_t cue_capacity);

/* ---- banks (the scene's "banks" section; SEGUE_ERROR_NOT_AVAILABLE without one) ------------------ */

/* [control] Triggers bank `bank` for `emitter` (a name such as "player"; NULL or "" = the default emitter)
 * at `at_frame` (-1 = now). Quantisation, cooldowns, rate and voice limits apply as the bank says.
 * SEGUE_ERROR_NOT_FOUND for an unknown bank. */
SEGUE_API segue_result segue_bank_trigger(segue_engine* engine, segue_scene scene, const char* bank,
                                          const char* emitter, int64_t at_frame);
/* [control] Releases a multi-part or scatter bank of `emitter` (its stop part at the loop's next wrap). */
SEGUE_API segue_result segue_bank_release(segue_engine* engine, segue_scene scene, const char* bank,
                                          const char* emitter, int64_t at_frame);

/* ---- audio files (for offline renders) ---------------------------------------------------------- */

typedef struct segue_writer segue_writer; /* opaque */

/* [control] Creates an audio file: the format follows the extension (.wav, .flac, .aiff), `bits` is 16
 * (TPDF-dithered with a fixed seed), 24 or 32 (float; WAV and AIFF only). */
SEGUE_API segue_result segue_writer_open(const char* path, int32_t sample_rate, int32_t channels,
                                         int32_t bits, segue_writer** out_writer);
/* [control] Appends `frames` interleaved frames. */
SEGUE_API segue_result segue_writer_write(segue_writer* writer, const float* interleaved, int64_t frames);
/* [control] Flushes, closes and frees the writer (also when the flush fails). NULL is a no-op. */
SEGUE_API segue_result segue_writer_close(segue_writer* writer);

/* ---- profile (a live picture of the engine, for a monitor or an in-game overlay) ----------------- */

#define SEGUE_PROFILE_MAX_BUSES 32
#define SEGUE_PROFILE_NAME_CAPACITY 64

typedef struct segue_profile_bus {
    segue_bus bus;
    segue_scene scene;                      /* the scene that made it; {0} for the master */
    char name[SEGUE_PROFILE_NAME_CAPACITY]; /* the scene's id of the bus ("master" for the master) */
    float peak;                             /* linear, largest |sample| of the last ~50 ms metered */
    float rms;                              /* linear, over the same window, all channels */
} segue_profile_bus;

typedef struct segue_profile {
    uint32_t struct_size; /* set it to sizeof(segue_profile) */
    int64_t rendered_frames;
    int32_t voices_real;    /* playing and mixed */
    int32_t voices_virtual; /* playing virtually: below the audibility threshold or over the budget */
    int32_t peak_voices;
    int64_t voices_started;
    int64_t voices_stolen;
    int64_t faulty_nodes; /* plug-in inserts found faulty and bypassed */
    int64_t stream_starved_frames;
    int32_t bus_total; /* buses of the master and every loaded scene */
    int32_t bus_count; /* of which in `buses` (at most SEGUE_PROFILE_MAX_BUSES) */
    segue_profile_bus buses[SEGUE_PROFILE_MAX_BUSES]; /* the master first, then each scene's in id order */
    segue_scene music_scene; /* the first loaded scene with a "music" section; {0}: none */
    char music_category[SEGUE_PROFILE_NAME_CAPACITY]; /* its current category and cue; "" when silent */
    char music_cue[SEGUE_PROFILE_NAME_CAPACITY];
} segue_profile;

/* [control] Fills `*out_profile` (its struct_size must be set): voice counts, meters, the music's state.
 * Lock-free: it reads the counters and meters the audio thread publishes as atomics and the control
 * thread's own records, so a game may call it every frame (60 Hz and more) and the audio thread never
 * waits for it. Meters and counts are those of the last block rendered. */
SEGUE_API segue_result segue_engine_get_profile(segue_engine* engine, segue_profile* out_profile);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* SEGUE_SEGUE_H */
