#ifndef SEGUE_PLUGIN_PROCESS_H
#define SEGUE_PLUGIN_PROCESS_H
/* One call of process(): planar 32-bit float audio with the channel counts the plug-in declared
 * (segue.audio-ports/1), one input event list and one output event list. */

#include "segue_plugin/events.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum segue_process_status {
    /* Something went wrong: the host treats the instance as faulty (bypasses it, silences an instrument)
     * and reports it. The C++ helper layer returns this when an exception reaches the ABI. */
    SEGUE_PROCESS_ERROR = 0,
    /* Keep calling. */
    SEGUE_PROCESS_CONTINUE = 1,
    /* The output of this block is silent and stays silent for silent input and no events: the tail has
     * ended. The host may stop calling process() until an input event arrives or the input is not silent
     * (then it calls again without a reset). */
    SEGUE_PROCESS_SLEEP = 2,
} segue_process_status;

/* Every input sample of this block is exactly 0. */
#define SEGUE_PROCESS_INPUT_SILENT (1u << 0)

typedef struct segue_process {
    int64_t steady_frame;  /* the host's frame counter at the first frame; -1 when it has none */
    uint32_t frames_count; /* min_frames .. max_frames given to activate() */
    uint32_t flags;        /* SEGUE_PROCESS_* */

    /* The declared channel counts; each pointer is frames_count floats. When the plug-in declared
     * in-place processing, inputs[c] may equal outputs[c]; otherwise they never overlap. An instrument
     * declares 0 input channels (inputs is NULL). */
    uint32_t input_channels;
    const float* const* inputs;
    uint32_t output_channels;
    float* const* outputs;

    const segue_input_events* in_events;   /* never NULL */
    const segue_output_events* out_events; /* never NULL */
} segue_process;

#ifdef __cplusplus
}
#endif

#endif
