#ifndef SEGUE_PLUGIN_EXT_LATENCY_H
#define SEGUE_PLUGIN_EXT_LATENCY_H
/* segue.latency/1: how many frames the output lags the input (a lookahead). The host measures nothing:
 * it trusts this (and `segue plugin validate` checks it against an impulse). When it changes, the
 * plug-in calls host->request_restart; the new value applies after the next activate. */

#include "segue_plugin/plugin.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_LATENCY "segue.latency/1"

typedef struct segue_plugin_latency {
    /* [main] active. */
    uint32_t (*get)(const segue_plugin* plugin);
} segue_plugin_latency;

#ifdef __cplusplus
}
#endif

#endif
