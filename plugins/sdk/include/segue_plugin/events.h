#ifndef SEGUE_PLUGIN_EVENTS_H
#define SEGUE_PLUGIN_EVENTS_H
/* Events: one time-sorted list per block, in and out.
 *
 * Every event starts with a segue_event_header; `type` says which struct it is and `size` its size in
 * bytes (so a plug-in skips types it does not know). Input events are sorted by `frame` (0 <= frame <
 * frames_count); events at one frame keep the order the host gives. Plain values only: a parameter
 * value is in the parameter's own unit and range (never normalised).
 *
 * MIDI is MIDI 1.0 channel voice messages as the host received them, and they may be inconsistent: a
 * note-off without a note-on, two note-ons of one key, a note-on with velocity 0 (a note-off), CC 120 /
 * 123 (all sound off / all notes off). A plug-in must stay well-behaved with any bytes. */

#include "segue_plugin/version.h"

#ifdef __cplusplus
extern "C" {
#endif

enum segue_event_type {
    SEGUE_EVENT_MIDI = 0,        /* segue_event_midi */
    SEGUE_EVENT_PARAM_VALUE = 1, /* segue_event_param_value */
    SEGUE_EVENT_TRANSPORT = 2,   /* segue_event_transport */
};

typedef struct segue_event_header {
    uint32_t size;  /* bytes of the whole event */
    uint32_t frame; /* offset inside the block */
    uint16_t type;  /* segue_event_type */
    uint16_t flags; /* 0 */
} segue_event_header;

typedef struct segue_event_midi {
    segue_event_header header;
    uint16_t port;    /* 0 */
    uint8_t data[3];  /* status, data1, data2 (unused bytes are 0): note on/off 0x9n/0x8n, polyphonic
                         aftertouch 0xAn, CC 0xBn, program change 0xCn, channel aftertouch 0xDn, pitch
                         bend 0xEn (14 bits, LSB first, 8192 = centre) */
} segue_event_midi;

typedef struct segue_event_param_value {
    segue_event_header header;
    uint32_t param_id; /* a segue.params/1 id; unknown ids are ignored */
    double value;      /* plain value; the plug-in clamps it to the parameter's range */
} segue_event_param_value;

#define SEGUE_TRANSPORT_PLAYING (1u << 0)

/* The host's musical time at `frame`. Positions are computed by the host from its frame clock and tempo
 * map (never accumulated); a host sends one at frame 0 of every block in which it knows the transport. */
typedef struct segue_event_transport {
    segue_event_header header;
    uint32_t flags;              /* SEGUE_TRANSPORT_* */
    double tempo_bpm;            /* quarter notes per minute, > 0 */
    double song_position_beats;  /* quarter notes since the song's start */
    int64_t bar_index;           /* 0-based bar at `frame` */
    double bar_start_beats;      /* song position of that bar's first beat */
    uint16_t time_signature_numerator;
    uint16_t time_signature_denominator;
} segue_event_transport;

typedef struct segue_input_events {
    void* ctx; /* the host's */
    /* [audio] */
    uint32_t (*size)(const struct segue_input_events* list);
    /* [audio] NULL when index >= size */
    const segue_event_header* (*get)(const struct segue_input_events* list, uint32_t index);
} segue_input_events;

typedef struct segue_output_events {
    void* ctx; /* the host's */
    /* [audio] Copies the event; false when the host's list is full (the event is dropped). Frames must
     * not decrease. Only SEGUE_EVENT_MIDI is defined for output (MIDI out of MIDI effects). */
    bool (*try_push)(const struct segue_output_events* list, const segue_event_header* event);
} segue_output_events;

#ifdef __cplusplus
}
#endif

#endif
