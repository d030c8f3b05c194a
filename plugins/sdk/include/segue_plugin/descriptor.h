#ifndef SEGUE_PLUGIN_DESCRIPTOR_H
#define SEGUE_PLUGIN_DESCRIPTOR_H
/* What a plug-in is, known without creating it. Descriptors are static data owned by the library and
 * valid from init() to deinit(). */

#include "segue_plugin/version.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum segue_plugin_kind {
    /* Played by MIDI: ignores audio input (it declares 0 input channels) and writes its output. */
    SEGUE_PLUGIN_INSTRUMENT = 1,
    /* Audio in, audio out; MIDI, if any, is ignored. */
    SEGUE_PLUGIN_EFFECT = 2,
    /* An effect that also takes MIDI: notes and controllers automate it like an instrument (a "MIDI-driven
     * effect"). Its CC -> parameter mappings are declared with segue.midi-mappings/1. */
    SEGUE_PLUGIN_TRANSFORMER = 3,
} segue_plugin_kind;

/* Well-known feature strings (free text is allowed too; lower case, no spaces). */
#define SEGUE_FEATURE_SYNTHESIZER "synthesizer"
#define SEGUE_FEATURE_SAMPLER "sampler"
#define SEGUE_FEATURE_FILTER "filter"
#define SEGUE_FEATURE_EQUALIZER "equalizer"
#define SEGUE_FEATURE_DELAY "delay"
#define SEGUE_FEATURE_REVERB "reverb"
#define SEGUE_FEATURE_COMPRESSOR "compressor"
#define SEGUE_FEATURE_LIMITER "limiter"
#define SEGUE_FEATURE_CHORUS "chorus"
#define SEGUE_FEATURE_DISTORTION "distortion"
#define SEGUE_FEATURE_STEREO "stereo"
#define SEGUE_FEATURE_MONO "mono"

typedef struct segue_plugin_descriptor {
    segue_version abi;       /* the ABI the plug-in was built against */
    const char* id;          /* reverse-domain, unique and stable: "org.segue.synth". Characters
                                [A-Za-z0-9._-], at least one dot, no empty component */
    const char* name;        /* for people: "Segue Synth" */
    const char* vendor;      /* "Segue" */
    const char* version;     /* the plug-in's own version, "1.2.0" */
    const char* description; /* one line; may be "" */
    segue_plugin_kind kind;
    const char* const* features; /* NULL-terminated list; may be empty, never NULL */
} segue_plugin_descriptor;

#ifdef __cplusplus
}
#endif

#endif
