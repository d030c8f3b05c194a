#ifndef SEGUE_PLUGIN_EXT_THREAD_CHECK_H
#define SEGUE_PLUGIN_EXT_THREAD_CHECK_H
/* segue.thread-check/1 (host extension): lets a plug-in assert the [main] / [audio] rules. */

#include "segue_plugin/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_THREAD_CHECK "segue.thread-check/1"

typedef struct segue_host_thread_check {
    /* [any] */
    bool (*is_main_thread)(const segue_host* host);
    /* [any] */
    bool (*is_audio_thread)(const segue_host* host);
} segue_host_thread_check;

#ifdef __cplusplus
}
#endif

#endif
