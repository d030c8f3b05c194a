#ifndef SEGUE_PLUGIN_EXT_TAIL_H
#define SEGUE_PLUGIN_EXT_TAIL_H
/* segue.tail/1: after the input falls silent (and no event arrives), the output is below -100 dBFS
 * (relative to a full-scale input) after at most this many frames, and the plug-in returns
 * SEGUE_PROCESS_SLEEP within one more block. Without the extension the tail is 0. */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_TAIL "segue.tail/1"
#define SEGUE_TAIL_INFINITE UINT32_MAX

typedef struct segue_plugin_tail {
    /* [main][audio] active. May change with parameters. */
    uint32_t (*get)(const segue_plugin* plugin);
} segue_plugin_tail;

#ifdef __cplusplus
}
#endif

#endif
