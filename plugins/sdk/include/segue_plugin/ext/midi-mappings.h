#ifndef SEGUE_PLUGIN_EXT_MIDI_MAPPINGS_H
#define SEGUE_PLUGIN_EXT_MIDI_MAPPINGS_H
/* segue.midi-mappings/1: MIDI CC -> parameter mappings the plug-in declares (how a transformer is
 * automated through MIDI).
 *
 * The host turns a mapped CC into a SEGUE_EVENT_PARAM_VALUE at the CC's frame, with the value
 * min + (cc / 127) * (max - min) (rounded for stepped parameters), instead of passing the CC on. A host
 * may let the user learn more mappings (the next CC received binds to a chosen parameter) or override
 * these; the plug-in sees only the parameter events. */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_MIDI_MAPPINGS "segue.midi-mappings/1"

typedef struct segue_midi_mapping {
    int16_t channel;   /* 0..15, or -1 for every channel */
    uint8_t cc;        /* 0..119 */
    uint32_t param_id; /* a segue.params/1 id */
} segue_midi_mapping;

typedef struct segue_plugin_midi_mappings {
    /* [main] any state. */
    uint32_t (*count)(const segue_plugin* plugin);
    /* [main] false when index >= count. */
    bool (*get)(const segue_plugin* plugin, uint32_t index, segue_midi_mapping* mapping);
} segue_plugin_midi_mappings;

#ifdef __cplusplus
}
#endif

#endif
