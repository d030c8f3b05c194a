#ifndef SEGUE_PLUGIN_PLUGIN_H
#define SEGUE_PLUGIN_PLUGIN_H
/* One plug-in instance and its lifecycle.
 *
 *   create_plugin --> init --> [inactive] --activate--> [active] --deactivate--> [inactive] --> destroy
 *                                              process / reset, on [audio]
 *
 * activate() is where memory is allocated (delay lines sized for the sample rate and max_frames);
 * process() must not allocate, lock, do I/O or let an exception out. Parameters keep their values across
 * deactivate/activate; reset() clears signal state (delay lines, voices, envelopes) but not parameters. */

#include "segue_plugin/descriptor.h"
#include "segue_plugin/host.h"
#include "segue_plugin/process.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct segue_plugin {
    const segue_plugin_descriptor* desc; /* the descriptor it was created from */
    void* plugin_data;                   /* the plug-in's */

    /* [main] Once, right after create_plugin. false = unusable: the host calls destroy. */
    bool (*init)(const struct segue_plugin* plugin);
    /* [main] inactive. Frees the instance; `plugin` is invalid afterwards. */
    void (*destroy)(const struct segue_plugin* plugin);
    /* [main] inactive -> active. sample_rate 8000..384000; every process() call then gets
     * min_frames <= frames_count <= max_frames (a host that splits blocks at events passes min_frames 1).
     * Allocation allowed. false = not activated (still inactive). */
    bool (*activate)(const struct segue_plugin* plugin, double sample_rate, uint32_t min_frames,
                     uint32_t max_frames);
    /* [main] active -> inactive. */
    void (*deactivate)(const struct segue_plugin* plugin);
    /* [audio] active. Clears signal state as if the instance had just been activated, without
     * allocating; parameter values stay. */
    void (*reset)(const struct segue_plugin* plugin);
    /* [audio] active. */
    segue_process_status (*process)(const struct segue_plugin* plugin, const segue_process* process);
    /* [any] An extension by id with revision ("segue.params/1"); NULL when unsupported. The table returned
     * is valid for the instance's lifetime. */
    const void* (*get_extension)(const struct segue_plugin* plugin, const char* extension_id);
} segue_plugin;

#ifdef __cplusplus
}
#endif

#endif
