/* The C API from C: this file is compiled as C99 (-std=c99 -pedantic-errors), which proves segue.h is
 * plain C, and it drives an engine through a short session. Exit 0 on success.
 *
 *   capi_c_test <source dir>
 */
#include "segue/segue.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;

#define CHECK(cond)                                                                                          \
    do {                                                                                                     \
        if (!(cond)) {                                                                                       \
            fprintf(stderr, "%s:%d: CHECK(%s) failed; last error: %s\n", __FILE__, __LINE__, #cond,          \
                    segue_last_error());                                                                     \
            ++failures;                                                                                      \
        }                                                                                                    \
    } while (0)

int main(int argc, char** argv) {
    char path[4096];
    segue_engine_config config;
    segue_engine* engine = NULL;
    segue_scene scene = {0};
    segue_scene missing = {0};
    segue_result result;
    float* buffer;
    int64_t frames = 0;
    int64_t i;
    float peak = 0.0f;
    segue_event events[256];
    int32_t count = 0;
    int32_t ended = 0;
    int32_t rate = 0, channels = 0;

    if (argc < 2) {
        fprintf(stderr, "usage: capi_c_test <source dir>\n");
        return 2;
    }
    CHECK(segue_version() == SEGUE_VERSION);
    CHECK(strcmp(segue_version_string(), "0.1.0") == 0);
    CHECK(strcmp(segue_result_name(SEGUE_ERROR_FILE_NOT_FOUND), "file-not-found") == 0);
    CHECK(strcmp(segue_event_type_name(SEGUE_EVENT_BEAT), "beat") == 0);

    config = segue_engine_config_default();
    config.sample_rate = 44100;
    CHECK(segue_engine_create(&config, &engine) == SEGUE_OK);
    CHECK(engine != NULL);
    CHECK(strcmp(segue_last_error(), "") == 0);
    CHECK(segue_engine_format(engine, &rate, &channels) == SEGUE_OK);
    CHECK(rate == 44100 && channels == 2);

    /* A missing scene: an error code, and a message that names the file. */
    snprintf(path, sizeof path, "%s/content/no-such-scene.json", argv[1]);
    result = segue_scene_load(engine, path, &missing);
    CHECK(result == SEGUE_ERROR_FILE_NOT_FOUND);
    CHECK(strstr(segue_last_error(), "no-such-scene.json") != NULL);
    CHECK(missing.id == 0);

    /* The slot machine: its own bank triggers, plus one of ours. */
    snprintf(path, sizeof path, "%s/content/slots.json", argv[1]);
    CHECK(segue_scene_load(engine, path, &scene) == SEGUE_OK);
    CHECK(scene.id != 0);
    CHECK(segue_bank_trigger(engine, scene, "coin", "player", 22050) == SEGUE_OK);
    CHECK(segue_bank_trigger(engine, scene, "no-such-bank", NULL, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(strstr(segue_last_error(), "no-such-bank") != NULL);
    CHECK(segue_music_set_category(engine, scene, "battle", -1) == SEGUE_ERROR_NOT_AVAILABLE);

    buffer = (float*)malloc(sizeof(float) * 2 * 44100);
    CHECK(buffer != NULL);
    CHECK(segue_engine_render(engine, buffer, 44100) == SEGUE_OK);
    for (i = 0; i < 2 * 44100; ++i)
        if (fabsf(buffer[i]) > peak) peak = fabsf(buffer[i]);
    CHECK(peak > 0.01f && peak <= 1.0f);
    CHECK(segue_engine_rendered_frames(engine, &frames) == SEGUE_OK);
    CHECK(frames == 44100);
    CHECK(segue_engine_read_events(engine, events, 256, &count) == SEGUE_OK);
    CHECK(count > 0);
    for (i = 0; i < count; ++i) {
        CHECK(events[i].frame >= 0 && events[i].frame < 44100);
        if (events[i].type == SEGUE_EVENT_VOICE_ENDED) ++ended;
    }
    CHECK(segue_scene_unload(engine, scene, 441) == SEGUE_OK);
    CHECK(segue_scene_unload(engine, scene, 0) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_engine_render(engine, buffer, 4410) == SEGUE_OK);
    CHECK(segue_engine_destroy(engine) == SEGUE_OK);
    CHECK(segue_engine_destroy(NULL) == SEGUE_OK);
    free(buffer);
    (void)ended;
    if (failures)
        fprintf(stderr, "%d checks failed\n", failures);
    else
        printf("capi_c_test: all checks passed (peak %.3f, %d events)\n", (double)peak, (int)count);
    return failures ? 1 : 0;
}
