#ifndef SEGUE_PLUGIN_EXT_PARAMS_H
#define SEGUE_PLUGIN_EXT_PARAMS_H
/* segue.params/1: parameters.
 *
 * A parameter has a stable id (kept across versions: states and scene files name it), a name (the key
 * scene files use: lower case, [a-z0-9_], unit in the name as in "cutoff_hz"), a unit for display, a plain
 * range min < max and a default inside it. Values travel as plain doubles in SEGUE_EVENT_PARAM_VALUE
 * events with frame offsets, so hosts automate them sample-accurately; the plug-in smooths where a jump
 * would click. Stepped parameters take whole numbers; enum parameters are stepped and name each value
 * (value_to_text of each step). */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_PARAMS "segue.params/1"

enum segue_param_flags {
    SEGUE_PARAM_STEPPED = 1u << 0,     /* whole numbers only */
    SEGUE_PARAM_ENUM = 1u << 1,        /* stepped, each value has a name (value_to_text) */
    SEGUE_PARAM_AUTOMATABLE = 1u << 2, /* the host may send changes while processing */
    SEGUE_PARAM_BYPASS = 1u << 3,      /* 0 = process, 1 = pass audio through (stepped, 0..1) */
};

#define SEGUE_NAME_SIZE 64
#define SEGUE_UNIT_SIZE 16

typedef struct segue_param_info {
    uint32_t id;
    uint32_t flags; /* segue_param_flags */
    char name[SEGUE_NAME_SIZE];
    char unit[SEGUE_UNIT_SIZE]; /* "Hz", "dB", "s", "%", "" */
    double min_value;
    double max_value;
    double default_value;
} segue_param_info;

typedef struct segue_plugin_params {
    /* [main] any state. Fixed for the instance's lifetime. */
    uint32_t (*count)(const segue_plugin* plugin);
    /* [main] false when index >= count. */
    bool (*get_info)(const segue_plugin* plugin, uint32_t index, segue_param_info* info);
    /* [main] The current value; false for an unknown id. */
    bool (*get_value)(const segue_plugin* plugin, uint32_t param_id, double* value);
    /* [main] Text for a value ("1.20 kHz", "Saw"), NUL-terminated in `size` bytes; false for an unknown id
     * or a buffer too small. */
    bool (*value_to_text)(const segue_plugin* plugin, uint32_t param_id, double value, char* text,
                          uint32_t size);
    /* [main] The inverse of value_to_text (text from value_to_text reads back to the same value, or within
     * the precision shown); false when the text cannot be read. */
    bool (*text_to_value)(const segue_plugin* plugin, uint32_t param_id, const char* text, double* value);
    /* [main] inactive, or [audio] active but not inside process(): applies the parameter events of
     * `in_events` (frames are ignored) without processing audio. */
    void (*flush)(const segue_plugin* plugin, const segue_input_events* in_events,
                  const segue_output_events* out_events);
} segue_plugin_params;

#ifdef __cplusplus
}
#endif

#endif
