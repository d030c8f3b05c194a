#ifndef SEGUE_PLUGIN_EXT_STATE_H
#define SEGUE_PLUGIN_EXT_STATE_H
/* segue.state/1: the instance's state (parameter values and whatever else it keeps) as bytes.
 *
 * Rules: save, load, save gives the same bytes; save is deterministic (no time stamps, no pointers, no
 * uninitialised padding); load of bytes it did not write (garbage, truncated, another plug-in's) returns
 * false and leaves the instance usable, never crashes. */

#include "segue_plugin/plugin.h"
#include "segue_plugin/stream.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_STATE "segue.state/1"

typedef struct segue_plugin_state {
    /* [main] any state. */
    bool (*save)(const segue_plugin* plugin, const segue_ostream* stream);
    /* [main] any state. May allocate and read files (a sampler's zones). */
    bool (*load)(const segue_plugin* plugin, const segue_istream* stream);
} segue_plugin_state;

#ifdef __cplusplus
}
#endif

#endif
