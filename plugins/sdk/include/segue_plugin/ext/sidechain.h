#ifndef SEGUE_PLUGIN_EXT_SIDECHAIN_H
#define SEGUE_PLUGIN_EXT_SIDECHAIN_H
/* segue.sidechain/1 (ABI 1.1): an extra audio input, the sidechain, that the host fills from another bus
 * (a compressor keyed by the dialogue, a gate keyed by a drum). A plug-in that answers this id reads it in
 * process() when the flag SEGUE_PROCESS_SIDECHAIN is set (process.h); otherwise nothing is connected and it
 * behaves as without a sidechain (a compressor detects its own input).
 *
 * Latency: the host delays the sidechain so that its frame i is the same moment as input frame i of the
 * same call (the source's path and the plug-in's own input path meet there, like every other path of
 * latency compensation). The plug-in's declared latency (segue.latency/1) is that of its audio path; it
 * should treat the sidechain exactly as it treats its input (a lookahead covers both).
 *
 * Versioning: new in ABI 1.1. A 1.0 host never asks for it and never sets the flag; a 1.0 plug-in answers
 * NULL, and the host then treats it as having no sidechain. */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_SIDECHAIN "segue.sidechain/1"

typedef struct segue_plugin_sidechain {
    /* [main] any state. The sidechain's channel count, 1..8; fixed for the instance's lifetime. */
    uint32_t (*channels)(const segue_plugin* plugin);
} segue_plugin_sidechain;

#ifdef __cplusplus
}
#endif

#endif
