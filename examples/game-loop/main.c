/* game-loop: a small "game" driving Segue through its C API (segue.h), the way an engine integration does.
 *
 * A 60 Hz update loop plays a scripted session: the player explores, tension builds, a fight breaks out
 * (music state and intensity), picks up coins and spins a slot machine (bank triggers), and the score
 * answers with stingers. Each tick it reads the engine's events (bars, cue changes, voices that ended) and
 * prints the musical ones.
 *
 *   game-loop [--realtime] [--seconds S] [--sample-rate HZ] [--scene game.json] [OUTPUT.wav|.flac]
 *
 * Offline (the default) each tick renders exactly its share of frames into OUTPUT, as fast as the CPU
 * allows: the same session always gives the same file (CI compares it with a golden). --realtime plays on
 * the default audio device instead, ticking at 60 Hz of wall time.
 *
 * Threads: everything runs on the main thread, the engine's [control] thread; in real time PortAudio's
 * callback renders on its own thread.
 */
#define _POSIX_C_SOURCE 200112L

#include <segue/segue.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef GAME_LOOP_DEFAULT_SCENE
#define GAME_LOOP_DEFAULT_SCENE "game.json"
#endif

#define TICKS_PER_SECOND 60

/* Stops the program with the message of the failed call. */
static void check(segue_result result, const char* what) {
    if (result == SEGUE_OK) return;
    fprintf(stderr, "game-loop: %s: %s (%s)\n", what, segue_last_error(), segue_result_name(result));
    exit(1);
}

/* The session, tick by tick. Frame -1 means "now": in offline renders that is exactly the tick's first
 * frame, so every run is identical. */
static void play_tick(segue_engine* engine, segue_scene scene, long tick, int sample_rate) {
    const long second = tick / TICKS_PER_SECOND;
    const int first_tick_of_second = tick % TICKS_PER_SECOND == 0;
    if (tick == 0) {
        check(segue_music_set_category(engine, scene, "explore", -1), "explore");
        check(segue_music_set_intensity(engine, scene, 0.2, -1, 0), "intensity");
    }
    /* A coin every 1.5 s while exploring, from the player. */
    if (tick % 90 == 45 && second < 8) check(segue_bank_trigger(engine, scene, "coin", "player", -1), "coin");
    if (!first_tick_of_second) return;
    switch (second) {
    case 3:
        check(segue_music_set_category(engine, scene, "tension", -1), "tension");
        check(segue_music_set_intensity(engine, scene, 0.6, -1, 2 * (int64_t)sample_rate), "intensity");
        break;
    case 4:
        check(segue_bank_trigger(engine, scene, "spin", "machine", -1), "spin");
        break;
    case 6:
        check(segue_bank_release(engine, scene, "spin", "machine", -1), "spin release");
        check(segue_bank_trigger(engine, scene, "reel_stop", "machine", -1), "reel stop");
        break;
    case 7:
        check(segue_music_set_category(engine, scene, "battle", -1), "battle");
        check(segue_music_set_intensity(engine, scene, 1.0, -1, (int64_t)sample_rate / 2), "intensity");
        break;
    case 9:
        check(segue_music_trigger_stinger(engine, scene, "hit", -1), "stinger hit");
        break;
    case 11:
        check(segue_bank_trigger(engine, scene, "win_small", "machine", -1), "win");
        break;
    case 12:
        check(segue_music_set_category(engine, scene, "explore", -1), "explore");
        check(segue_music_set_intensity(engine, scene, 0.3, -1, 2 * (int64_t)sample_rate), "intensity");
        check(segue_music_trigger_stinger(engine, scene, "discover", -1), "stinger discover");
        break;
    case 15:
        check(segue_bank_trigger(engine, scene, "win_big", "machine", -1), "big win");
        break;
    case 17:
        check(segue_music_stop(engine, scene, -1, 2 * (int64_t)sample_rate), "music stop");
        break;
    default:
        break;
    }
}

/* Prints what a game would react to: the music's cues, states and stingers. Counts the rest. */
static void read_events(segue_engine* engine, int sample_rate, long* bars, long* voices_ended) {
    segue_event events[64];
    int32_t count = 0, i;
    do {
        check(segue_engine_read_events(engine, events, 64, &count), "read events");
        for (i = 0; i < count; ++i) {
            const segue_event* e = &events[i];
            const double t = (double)e->frame / sample_rate;
            switch (e->type) {
            case SEGUE_EVENT_BAR:
                ++*bars;
                break;
            case SEGUE_EVENT_VOICE_ENDED:
                ++*voices_ended;
                break;
            case SEGUE_EVENT_CUE_START:
            case SEGUE_EVENT_CATEGORY_CHANGED:
            case SEGUE_EVENT_STINGER_PLAYED:
            case SEGUE_EVENT_STINGER_REJECTED:
            case SEGUE_EVENT_MUSIC_STOPPED:
                printf("%8.3f s  frame %9lld  %-16s %s\n", t, (long long)e->frame,
                       segue_event_type_name(e->type), e->name);
                break;
            default:
                break;
            }
        }
    } while (count == 64);
}

static void sleep_until(struct timespec* next) {
    next->tv_nsec += 1000000000L / TICKS_PER_SECOND;
    if (next->tv_nsec >= 1000000000L) {
        next->tv_nsec -= 1000000000L;
        next->tv_sec += 1;
    }
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, next, NULL);
}

int main(int argc, char** argv) {
    const char* scene_path = GAME_LOOP_DEFAULT_SCENE;
    const char* output = NULL;
    double seconds = 20.0;
    int realtime = 0, sample_rate = 44100, i;
    segue_engine_config config;
    segue_engine* engine = NULL;
    segue_scene scene;
    segue_writer* writer = NULL;
    float* block = NULL;
    long tick, ticks, bars = 0, voices_ended = 0;
    int64_t rendered = 0;
    segue_engine_stats stats;
    struct timespec next;

    for (i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--realtime") == 0)
            realtime = 1;
        else if (strcmp(argv[i], "--seconds") == 0 && i + 1 < argc)
            seconds = atof(argv[++i]);
        else if (strcmp(argv[i], "--sample-rate") == 0 && i + 1 < argc)
            sample_rate = atoi(argv[++i]);
        else if (strcmp(argv[i], "--scene") == 0 && i + 1 < argc)
            scene_path = argv[++i];
        else if (argv[i][0] != '-')
            output = argv[i];
        else {
            fprintf(stderr, "usage: game-loop [--realtime] [--seconds S] [--sample-rate HZ] [--scene FILE] "
                            "[OUTPUT.wav|.flac]\n");
            return 2;
        }
    }
    if (!realtime && output == NULL) output = "game-loop.wav";
    if (segue_version() != SEGUE_VERSION) fprintf(stderr, "game-loop: header and library versions differ\n");

    /* Initialise: an engine (offline or on the device), then the scene with the music and the banks. */
    config = segue_engine_config_default();
    config.output = realtime ? SEGUE_OUTPUT_DEVICE : SEGUE_OUTPUT_OFFLINE;
    config.sample_rate = sample_rate;
    check(segue_engine_create(&config, &engine), "create the engine");
    check(segue_scene_load(engine, scene_path, &scene), "load the scene");
    if (!realtime) {
        check(segue_writer_open(output, sample_rate, 2, strstr(output, ".flac") ? 24 : 16, &writer),
              "open the output");
        block = malloc(sizeof(float) * 2 * (size_t)(sample_rate / TICKS_PER_SECOND + 1));
        if (block == NULL) return 1;
    }
    printf("game-loop: Segue %s, %s, %d Hz, %.1f s\n", segue_version_string(),
           realtime ? "real time" : output, sample_rate, seconds);

    /* The game loop. Offline, tick t covers frames [t * rate / 60, (t + 1) * rate / 60). */
    ticks = (long)(seconds * TICKS_PER_SECOND + 0.5);
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (tick = 0; tick < ticks; ++tick) {
        play_tick(engine, scene, tick, sample_rate);
        if (realtime) {
            check(segue_engine_update(engine), "update");
            sleep_until(&next);
        } else {
            const int64_t until = (int64_t)(tick + 1) * sample_rate / TICKS_PER_SECOND;
            check(segue_engine_render(engine, block, until - rendered), "render");
            check(segue_writer_write(writer, block, until - rendered), "write");
            rendered = until;
        }
        read_events(engine, sample_rate, &bars, &voices_ended);
    }

    /* Shut down: close the file, unload the scene, destroy the engine. */
    check(segue_engine_get_stats(engine, &stats), "stats");
    printf("game-loop: %ld ticks, %ld bars, %ld voices ended, %lld voices started, %d at most at once\n",
           ticks, bars, voices_ended, (long long)stats.voices_started, (int)stats.peak_voices);
    if (writer) check(segue_writer_close(writer), "close the output");
    check(segue_scene_unload(engine, scene, 0), "unload the scene");
    check(segue_engine_destroy(engine), "destroy the engine");
    free(block);
    return 0;
}
