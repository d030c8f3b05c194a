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
/* The host renders offline: faster than real time (to a file) and not on a real-time thread, and it wants
 * the same output on every run. The plug-in may then do work that waits inside process() instead of
 * handing it to another thread and picking the result up some blocks later: load what a parameter or an
 * event asks for, run its worker's jobs on the calling thread. That work may allocate, lock and do file
 * I/O; without this flag process() may not (see [audio] in version.h). The flag is the same for every
 * call between activate() and deactivate(); it changes only across a new activation.
 *
 * Versioning (version.h): an addition to ABI 1.0 that needs no version change. No struct changed; a
 * plug-in built before the flag existed ignores a bit it does not know, and a host built before it never
 * sets it, so either side alone falls back to the real-time rules. */
#define SEGUE_PROCESS_OFFLINE (1u << 1)

/* ABI 1.1: the sidechain fields at the end of segue_process are there and connected (the plug-in declared
 * segue.sidechain/1 and the host feeds it from another bus). When clear, the plug-in must not read them: a
 * 1.0 host's struct ends before them. A 1.0 plug-in never looks at this bit or those fields. */
#define SEGUE_PROCESS_SIDECHAIN (1u << 2)
/* ABI 1.1, with SEGUE_PROCESS_SIDECHAIN: every sidechain sample of this block is exactly 0. */
#define SEGUE_PROCESS_SIDECHAIN_SILENT (1u << 3)

typedef struct segue_process {
    int64_t steady_frame;  /* the host's frame counter at the first frame; -1 when it has none */
    uint32_t frames_count; /* min_frames .. max_frames given to activate() */
    uint32_t flags;        /* SEGUE_PROCESS_*; a plug-in ignores bits it does not know */

    /* The declared channel counts; each pointer is frames_count floats. When the plug-in declared
     * in-place processing, inputs[c] may equal outputs[c]; otherwise they never overlap. An instrument
     * declares 0 input channels (inputs is NULL). */
    uint32_t input_channels;
    const float* const* inputs;
    uint32_t output_channels;
    float* const* outputs;

    const segue_input_events* in_events;   /* never NULL */
    const segue_output_events* out_events; /* never NULL */

    /* ABI 1.1, valid only with SEGUE_PROCESS_SIDECHAIN: the sidechain input, sidechain_channels pointers of
     * frames_count floats each (the count segue.sidechain/1 declared), never overlapping inputs or
     * outputs. The host has already delayed it so that sidechain frame i lines up with input frame i. */
    uint32_t sidechain_channels;
    const float* const* sidechain;
} segue_process;

#ifdef __cplusplus
}
#endif

#endif
