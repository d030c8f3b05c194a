#ifndef SEGUE_PLUGIN_EXT_LOG_H
#define SEGUE_PLUGIN_EXT_LOG_H
/* segue.log/1 (host extension): messages for people. */

#include "segue_plugin/host.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SEGUE_EXT_LOG "segue.log/1"

typedef enum segue_log_severity {
    SEGUE_LOG_DEBUG = 0,
    SEGUE_LOG_INFO = 1,
    SEGUE_LOG_WARNING = 2,
    SEGUE_LOG_ERROR = 3,
    SEGUE_LOG_PLUGIN_MISBEHAVING = 4, /* the plug-in reports that it was called against this ABI */
} segue_log_severity;

typedef struct segue_host_log {
    /* [any] Never blocks: from [audio] the host may drop the message (and count it). */
    void (*log)(const segue_host* host, segue_log_severity severity, const char* message);
} segue_host_log;

#ifdef __cplusplus
}
#endif

#endif
