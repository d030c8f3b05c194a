/* The tests' LV2 worker probe (http://segue.test/lv2/worker-probe): a one-sample "sampler" that builds its
 * sample in the LV2 worker, the way a real sampler loads a file, so the tests can see where the work took
 * effect (tests/plugins/lv2/Lv2WorkerTests.cpp). Plain C against the LV2 headers only.
 *
 *   port 0 "control"  atom sequence of MIDI:
 *                       program change p: schedule_work(load p). work() allocates the sample (one block:
 *                       header and 1000 frames, a ramp from p/128 down to p/128000) and responds with
 *                       it; work_response() installs it and schedules work that frees the old one.
 *                       note-on: plays the installed sample from the event's frame (ignored when none is
 *                       installed yet).
 *   port 1 "gain"     control input 0..1 (default 1), multiplies the output.
 *   port 2 "out"      audio output.
 *
 * With the host's log (optional), work() and work_response() each log one line, so the tests can see that
 * nothing reaches stderr from inside the host's process() call (a response is delivered there, and
 * offline, work is done there).
 */
#include <lv2/atom/atom.h>
#include <lv2/atom/util.h>
#include <lv2/core/lv2.h>
#include <lv2/log/log.h>
#include <lv2/midi/midi.h>
#include <lv2/urid/urid.h>
#include <lv2/worker/worker.h>

#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define PROBE_URI "http://segue.test/lv2/worker-probe"
#define PROBE_SAMPLE_FRAMES 1000u

enum { PORT_CONTROL = 0, PORT_GAIN = 1, PORT_OUT = 2 };
enum { JOB_LOAD = 1, JOB_FREE = 2 };

typedef struct Sample {
    uint32_t frames;
    float data[]; /* frames values */
} Sample;

typedef struct Job {
    uint32_t kind;
    uint32_t program; /* JOB_LOAD */
    Sample* sample;   /* JOB_FREE */
} Job;

typedef struct Probe {
    LV2_Worker_Schedule* schedule;
    LV2_Log_Log* log; /* may be NULL */
    LV2_URID logNote;
    LV2_URID midiEvent;
    const LV2_Atom_Sequence* control;
    const float* gain;
    float* out;
    Sample* sample; /* installed: audio thread only */
    uint32_t position;
    bool playing;
} Probe;

static LV2_Handle instantiate(const LV2_Descriptor* descriptor, double rate, const char* bundle,
                              const LV2_Feature* const* features) {
    (void)descriptor, (void)rate, (void)bundle;
    LV2_URID_Map* map = NULL;
    LV2_Worker_Schedule* schedule = NULL;
    LV2_Log_Log* log = NULL;
    for (int i = 0; features && features[i]; ++i) {
        if (!strcmp(features[i]->URI, LV2_LOG__log)) log = (LV2_Log_Log*)features[i]->data;
        if (!strcmp(features[i]->URI, LV2_URID__map)) map = (LV2_URID_Map*)features[i]->data;
        if (!strcmp(features[i]->URI, LV2_WORKER__schedule))
            schedule = (LV2_Worker_Schedule*)features[i]->data;
    }
    if (!map || !schedule) return NULL;
    Probe* self = (Probe*)calloc(1, sizeof(Probe));
    if (!self) return NULL;
    self->schedule = schedule;
    self->log = log;
    self->logNote = map->map(map->handle, LV2_LOG__Note);
    self->midiEvent = map->map(map->handle, LV2_MIDI__MidiEvent);
    return (LV2_Handle)self;
}

static void connectPort(LV2_Handle instance, uint32_t port, void* data) {
    Probe* self = (Probe*)instance;
    if (port == PORT_CONTROL) self->control = (const LV2_Atom_Sequence*)data;
    if (port == PORT_GAIN) self->gain = (const float*)data;
    if (port == PORT_OUT) self->out = (float*)data;
}

static void activate(LV2_Handle instance) {
    Probe* self = (Probe*)instance;
    self->playing = false;
    self->position = 0;
}

static void render(Probe* self, uint32_t from, uint32_t to) {
    const float gain = self->gain ? *self->gain : 1.0f;
    for (uint32_t i = from; i < to; ++i) {
        float y = 0.0f;
        if (self->playing && self->sample) {
            y = self->sample->data[self->position] * gain;
            if (++self->position == self->sample->frames) self->playing = false;
        }
        self->out[i] = y;
    }
}

static void run(LV2_Handle instance, uint32_t frames) {
    Probe* self = (Probe*)instance;
    uint32_t done = 0;
    LV2_ATOM_SEQUENCE_FOREACH(self->control, ev) {
        if (ev->body.type != self->midiEvent || ev->body.size < 2) continue;
        const uint32_t frame = ev->time.frames < 0 ? 0u : (uint32_t)ev->time.frames;
        if (frame > done && frame <= frames) {
            render(self, done, frame);
            done = frame;
        }
        const uint8_t* midi = (const uint8_t*)(ev + 1);
        if ((midi[0] & 0xF0) == LV2_MIDI_MSG_PGM_CHANGE) {
            const Job job = {JOB_LOAD, midi[1], NULL};
            self->schedule->schedule_work(self->schedule->handle, sizeof job, &job);
        } else if ((midi[0] & 0xF0) == LV2_MIDI_MSG_NOTE_ON && ev->body.size >= 3 && midi[2] > 0 &&
                   self->sample) {
            self->playing = true;
            self->position = 0;
        }
    }
    render(self, done, frames);
}

static LV2_Worker_Status work(LV2_Handle instance, LV2_Worker_Respond_Function respond,
                              LV2_Worker_Respond_Handle handle, uint32_t size, const void* data) {
    Probe* self = (Probe*)instance;
    if (size != sizeof(Job) || !data) return LV2_WORKER_ERR_UNKNOWN;
    Job job;
    memcpy(&job, data, sizeof job);
    if (self->log) self->log->printf(self->log->handle, self->logNote, "worker probe: work (job %u)\n", job.kind);
    if (job.kind == JOB_FREE) {
        free(job.sample);
        return LV2_WORKER_SUCCESS;
    }
    if (job.kind != JOB_LOAD) return LV2_WORKER_ERR_UNKNOWN;
    Sample* sample = (Sample*)malloc(sizeof(Sample) + PROBE_SAMPLE_FRAMES * sizeof(float));
    if (!sample) return LV2_WORKER_ERR_UNKNOWN;
    sample->frames = PROBE_SAMPLE_FRAMES;
    const float peak = (float)job.program / 128.0f;
    for (uint32_t i = 0; i < PROBE_SAMPLE_FRAMES; ++i)
        sample->data[i] = peak * (float)(PROBE_SAMPLE_FRAMES - i) / (float)PROBE_SAMPLE_FRAMES;
    if (respond(handle, sizeof sample, &sample) != LV2_WORKER_SUCCESS) {
        free(sample);
        return LV2_WORKER_ERR_NO_SPACE;
    }
    return LV2_WORKER_SUCCESS;
}

static LV2_Worker_Status workResponse(LV2_Handle instance, uint32_t size, const void* data) {
    Probe* self = (Probe*)instance;
    if (size != sizeof(Sample*) || !data) return LV2_WORKER_ERR_UNKNOWN;
    Sample* old = self->sample;
    memcpy(&self->sample, data, sizeof self->sample);
    if (self->log) self->log->printf(self->log->handle, self->logNote, "worker probe: sample installed\n");
    self->playing = false; /* a new sample waits for its note */
    if (old) {
        const Job job = {JOB_FREE, 0, old};
        if (self->schedule->schedule_work(self->schedule->handle, sizeof job, &job) != LV2_WORKER_SUCCESS)
            return LV2_WORKER_ERR_NO_SPACE; /* leaks `old` rather than freeing it on the audio thread */
    }
    return LV2_WORKER_SUCCESS;
}

static void cleanup(LV2_Handle instance) {
    Probe* self = (Probe*)instance;
    free(self->sample);
    free(self);
}

static const void* extensionData(const char* uri) {
    static const LV2_Worker_Interface worker = {work, workResponse, NULL};
    return !strcmp(uri, LV2_WORKER__interface) ? &worker : NULL;
}

static const LV2_Descriptor kDescriptor = {PROBE_URI, instantiate, connectPort, activate,
                                           run,       NULL,        cleanup,     extensionData};

LV2_SYMBOL_EXPORT const LV2_Descriptor* lv2_descriptor(uint32_t index) {
    return index == 0 ? &kDescriptor : NULL;
}
