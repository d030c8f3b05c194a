#ifndef SEGUE_PLUGIN_EXT_AUDIO_PORTS_H
#define SEGUE_PLUGIN_EXT_AUDIO_PORTS_H
/* segue.audio-ports/1: the channel counts of process().
 * Without it a host assumes: instrument 0 in / 2 out, effect and transformer 2 in / 2 out, not in place. */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_AUDIO_PORTS "segue.audio-ports/1"

/* inputs[c] may be the same buffer as outputs[c]. */
#define SEGUE_AUDIO_PORTS_IN_PLACE (1u << 0)

typedef struct segue_audio_ports_info {
    uint32_t input_channels;  /* 0 for an instrument, 1..8 otherwise */
    uint32_t output_channels; /* 1..8 */
    uint32_t flags;           /* SEGUE_AUDIO_PORTS_* */
} segue_audio_ports_info;

typedef struct segue_plugin_audio_ports {
    /* [main] any state. Fixed for the instance's lifetime. */
    bool (*get)(const segue_plugin* plugin, segue_audio_ports_info* info);
} segue_plugin_audio_ports;

#ifdef __cplusplus
}
#endif

#endif
