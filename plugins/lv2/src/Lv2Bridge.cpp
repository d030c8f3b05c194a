// The bridge: one LV2 instance behind Segue's C ABI (segue_plugin), and the factory listing the supported
// LV2 plug-ins. See segue/plugins/Lv2Host.h.
//
// An LV2 instance needs its sample rate when it is created, so the lilv instance is made in the first
// activate() (and again when the rate or the maximum block grows); until then parameter values and a
// loaded state are kept by the bridge and applied to the instance it makes.
#include "Lv2Internal.h"
#include "Lv2Worker.h"

#include <lv2/atom/atom.h>
#include <lv2/atom/util.h>
#include <lv2/buf-size/buf-size.h>
#include <lv2/log/log.h>
#include <lv2/midi/midi.h>
#include <lv2/parameters/parameters.h>
#include <lv2/state/state.h>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>

namespace segue::plugins::lv2 {

namespace {

constexpr uint32_t kAtomBytes = 16384;
constexpr const char* kStateMagic = "segue-lv2-state 1";

uint64_t fnv64(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

std::string formatValue(double v) {
    char b[48];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
}

struct Prop {
    std::string key, type;
    uint32_t flags = 0;
    std::string value;
};

struct Urids {
    LV2_URID atomSequence, atomChunk, atomInt, atomFloat, midiEvent, minBlock, maxBlock, nominalBlock,
        sequenceSize, sampleRate;
    Urids() {
        UridMap& m = UridMap::global();
        atomSequence = m.map(LV2_ATOM__Sequence);
        atomChunk = m.map(LV2_ATOM__Chunk);
        atomInt = m.map(LV2_ATOM__Int);
        atomFloat = m.map(LV2_ATOM__Float);
        midiEvent = m.map(LV2_MIDI__MidiEvent);
        minBlock = m.map(LV2_BUF_SIZE__minBlockLength);
        maxBlock = m.map(LV2_BUF_SIZE__maxBlockLength);
        nominalBlock = m.map(LV2_BUF_SIZE__nominalBlockLength);
        sequenceSize = m.map(LV2_BUF_SIZE__sequenceSize);
        sampleRate = m.map(LV2_PARAMETERS__sampleRate);
    }
};

const Urids& urids() {
    static const Urids u;
    return u;
}

// The log's handle is the instance's "inside run()" flag: messages logged during run() are dropped (the
// audio thread never does I/O). No thread_local: in a dlopened library its first use allocates.
int logPrintf(LV2_Log_Handle, LV2_URID, const char* format, ...);
int logVprintf(LV2_Log_Handle handle, LV2_URID, const char* format, va_list args) {
    if (static_cast<const std::atomic<bool>*>(handle)->load(std::memory_order_relaxed)) return 0;
    std::fputs("lv2: ", stderr);
    return std::vfprintf(stderr, format, args);
}
int logPrintf(LV2_Log_Handle handle, LV2_URID type, const char* format, ...) {
    va_list args;
    va_start(args, format);
    const int n = logVprintf(handle, type, format, args);
    va_end(args);
    return n;
}

char* absoluteToAbstract(LV2_State_Map_Path_Handle, const char* path) {
    return strdup(path ? path : "");
}
char* abstractToAbsolute(LV2_State_Map_Path_Handle, const char* path) {
    return strdup(path ? path : "");
}
void freePath(LV2_State_Free_Path_Handle, char* path) {
    std::free(path);
}

// Flush-to-zero and denormals-are-zero while an LV2 plug-in runs (restored afterwards).
struct DenormalsOff {
#if defined(__SSE__)
    unsigned int saved = _mm_getcsr();
    DenormalsOff() {
        _mm_setcsr(saved | 0x8040u);
    }
    ~DenormalsOff() {
        _mm_setcsr(saved);
    }
#endif
};

class Bridge {
public:
    Bridge(const Entry& entry, const segue_host* host) : m_entry(entry), m_info(entry.info), m_host(host) {
        m_plugin.desc = &entry.descriptor;
        m_plugin.plugin_data = this;
        m_plugin.init = [](const segue_plugin*) { return true; };
        m_plugin.destroy = [](const segue_plugin* p) { delete self(p); };
        m_plugin.activate = [](const segue_plugin* p, double rate, uint32_t minFrames, uint32_t maxFrames) {
            return self(p)->activate(rate, minFrames, maxFrames);
        };
        m_plugin.deactivate = [](const segue_plugin* p) { self(p)->deactivate(); };
        m_plugin.reset = [](const segue_plugin* p) { self(p)->reset(); };
        m_plugin.process = [](const segue_plugin* p, const segue_process* process) {
            return self(p)->process(*process);
        };
        m_plugin.get_extension = [](const segue_plugin* p, const char* id) { return self(p)->extension(id); };

        const uint32_t ports = lilv_plugin_get_num_ports(entry.plugin);
        m_controls.assign(ports, 0.0f);
        m_portParam.assign(ports, -1);
        for (size_t i = 0; i < m_info.params.size(); ++i) {
            const Lv2Param& p = m_info.params[i];
            m_values.push_back(double(float(p.defaultValue)));
            m_controls[p.portIndex] = float(p.defaultValue);
            m_portParam[p.portIndex] = int(i);
        }
        World& w = world();
        for (uint32_t i = 0; i < ports; ++i) {
            const LilvPort* port = lilv_plugin_get_port_by_index(entry.plugin, i);
            const bool in = lilv_port_is_a(entry.plugin, port, w.inputPort);
            if (lilv_port_is_a(entry.plugin, port, w.audioPort))
                (in ? m_audioIn : m_audioOut).push_back(i);
            else if (lilv_port_is_a(entry.plugin, port, w.cvPort))
                (in ? m_cvIn : m_cvOut).push_back(i);
            else if (lilv_port_is_a(entry.plugin, port, w.atomPort)) {
                if (in && m_midiPort < 0 && lilv_port_supports_event(entry.plugin, port, w.midiEvent))
                    m_midiPort = int(i);
                else
                    (in ? m_atomIn : m_atomOut).push_back(i);
            }
        }
        m_instrument = m_info.kind == Lv2Kind::Instrument;

        m_params.count = [](const segue_plugin* p) { return uint32_t(self(p)->m_info.params.size()); };
        m_params.get_info = [](const segue_plugin* p, uint32_t index, segue_param_info* info) {
            return self(p)->paramInfo(index, info);
        };
        m_params.get_value = [](const segue_plugin* p, uint32_t id, double* value) {
            const int i = self(p)->paramIndex(id);
            if (i < 0 || !value) return false;
            *value = self(p)->m_values[size_t(i)];
            return true;
        };
        m_params.value_to_text = [](const segue_plugin* p, uint32_t id, double value, char* text,
                                    uint32_t size) { return self(p)->valueToText(id, value, text, size); };
        m_params.text_to_value = [](const segue_plugin* p, uint32_t id, const char* text, double* value) {
            return self(p)->textToValue(id, text, value);
        };
        m_params.flush = [](const segue_plugin* p, const segue_input_events* in, const segue_output_events*) {
            const uint32_t n = in->size(in);
            for (uint32_t k = 0; k < n; ++k) {
                const segue_event_header* h = in->get(in, k);
                if (h && h->type == SEGUE_EVENT_PARAM_VALUE) {
                    const auto* e = reinterpret_cast<const segue_event_param_value*>(h);
                    self(p)->setParam(e->param_id, e->value);
                }
            }
        };
        m_state.save = [](const segue_plugin* p, const segue_ostream* s) { return self(p)->saveState(s); };
        m_state.load = [](const segue_plugin* p, const segue_istream* s) { return self(p)->loadState(s); };
        m_latency.get = [](const segue_plugin* p) { return self(p)->latency(); };
        m_tail.get = [](const segue_plugin*) {
            return uint32_t(SEGUE_TAIL_INFINITE);
        }; // LV2 declares no tail
        m_ports.get = [](const segue_plugin* p, segue_audio_ports_info* info) {
            const Bridge* b = self(p);
            info->input_channels = b->m_instrument ? 0u : uint32_t(b->m_audioIn.size());
            info->output_channels = uint32_t(b->m_audioOut.size());
            info->flags = 0;
            return true;
        };
    }

    ~Bridge() {
        if (m_active) deactivate();
        freeInstance();
    }

    const segue_plugin* plugin() const { return &m_plugin; }

private:
    static Bridge* self(const segue_plugin* p) { return static_cast<Bridge*>(p->plugin_data); }

    const void* extension(const char* id) const {
        if (!id) return nullptr;
        if (!std::strcmp(id, SEGUE_EXT_PARAMS)) return &m_params;
        if (!std::strcmp(id, SEGUE_EXT_STATE)) return &m_state;
        if (!std::strcmp(id, SEGUE_EXT_LATENCY)) return &m_latency;
        if (!std::strcmp(id, SEGUE_EXT_TAIL)) return &m_tail;
        if (!std::strcmp(id, SEGUE_EXT_AUDIO_PORTS)) return &m_ports;
        return nullptr;
    }

    // ---- parameters ----
    int paramIndex(uint32_t id) const noexcept { return id < m_portParam.size() ? m_portParam[id] : -1; }

    bool paramInfo(uint32_t index, segue_param_info* info) const {
        if (!info || index >= m_info.params.size()) return false;
        const Lv2Param& p = m_info.params[index];
        *info = segue_param_info{};
        info->id = p.portIndex;
        info->flags = (p.integer || p.toggled ? uint32_t(SEGUE_PARAM_STEPPED) : 0u) |
                      (p.enumComplete ? uint32_t(SEGUE_PARAM_ENUM) : 0u) |
                      (p.automatable ? uint32_t(SEGUE_PARAM_AUTOMATABLE) : 0u);
        std::snprintf(info->name, sizeof info->name, "%s", p.symbol.c_str());
        std::snprintf(info->unit, sizeof info->unit, "%s", p.unit.c_str());
        info->min_value = p.minValue;
        info->max_value = p.maxValue;
        info->default_value = double(float(p.defaultValue));
        return true;
    }

    // [main] or [audio]: values are kept as floats (what the port holds).
    void setParam(uint32_t id, double value) noexcept {
        const int i = paramIndex(id);
        if (i < 0 || !std::isfinite(value)) return;
        const Lv2Param& p = m_info.params[size_t(i)];
        value = std::clamp(value, p.minValue, p.maxValue);
        if (p.integer || p.toggled) value = std::round(value);
        const float f = float(value);
        m_values[size_t(i)] = double(f);
        m_controls[p.portIndex] = f;
    }

    bool valueToText(uint32_t id, double value, char* text, uint32_t size) const {
        const int i = paramIndex(id);
        if (i < 0 || !text || size == 0) return false;
        const Lv2Param& p = m_info.params[size_t(i)];
        std::string s;
        for (const Lv2ScalePoint& point : p.scalePoints)
            if (point.value == value && !point.label.empty()) s = point.label;
        if (s.empty()) s = formatValue(value);
        if (s.size() + 1 > size) return false;
        std::memcpy(text, s.c_str(), s.size() + 1);
        return true;
    }

    bool textToValue(uint32_t id, const char* text, double* value) const {
        const int i = paramIndex(id);
        if (i < 0 || !text || !value) return false;
        for (const Lv2ScalePoint& point : m_info.params[size_t(i)].scalePoints)
            if (point.label == text) {
                *value = point.value;
                return true;
            }
        char* end = nullptr;
        const double v = std::strtod(text, &end);
        if (end == text || !std::isfinite(v)) return false;
        *value = v;
        return true;
    }

    uint32_t latency() const noexcept {
        if (m_info.latencyPort < 0) return 0;
        const float v = m_controls[size_t(m_info.latencyPort)];
        return std::isfinite(v) && v > 0.0f ? uint32_t(std::lround(v)) : 0u;
    }

    // ---- lifecycle ----
    bool instantiate(double rate, uint32_t maxFrames) {
        const Urids& u = urids();
        m_minBlock = 1;
        m_maxBlock = int32_t(maxFrames);
        m_nominalBlock = int32_t(std::min<uint32_t>(maxFrames, 512));
        m_sequenceSize = int32_t(kAtomBytes);
        m_rateFloat = float(rate);
        m_options = {
            LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, u.minBlock, sizeof(int32_t), u.atomInt, &m_minBlock},
            LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, u.maxBlock, sizeof(int32_t), u.atomInt, &m_maxBlock},
            LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, u.nominalBlock, sizeof(int32_t), u.atomInt,
                               &m_nominalBlock},
            LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, u.sequenceSize, sizeof(int32_t), u.atomInt,
                               &m_sequenceSize},
            LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, u.sampleRate, sizeof(float), u.atomFloat,
                               &m_rateFloat},
            LV2_Options_Option{LV2_OPTIONS_INSTANCE, 0, 0, 0, 0, nullptr}};
        m_log = LV2_Log_Log{&m_inRun, &logPrintf, &logVprintf};
        m_mapPath = LV2_State_Map_Path{this, &absoluteToAbstract, &abstractToAbsolute};
        m_freePath = LV2_State_Free_Path{this, &freePath};
        m_worker = std::make_unique<Worker>();
        UridMap& map = UridMap::global();
        m_featureStore = {LV2_Feature{LV2_URID__map, map.mapFeature()},
                          LV2_Feature{LV2_URID__unmap, map.unmapFeature()},
                          LV2_Feature{LV2_OPTIONS__options, m_options.data()},
                          LV2_Feature{LV2_BUF_SIZE__boundedBlockLength, nullptr},
                          LV2_Feature{LV2_WORKER__schedule, m_worker->feature()},
                          LV2_Feature{LV2_LOG__log, &m_log},
                          LV2_Feature{LV2_STATE__mapPath, &m_mapPath},
                          LV2_Feature{LV2_STATE__freePath, &m_freePath},
                          LV2_Feature{LV2_CORE__isLive, nullptr},
                          LV2_Feature{LV2_CORE__inPlaceBroken, nullptr},
                          LV2_Feature{LV2_CORE__hardRTCapable, nullptr}};
        m_features.clear();
        for (LV2_Feature& f : m_featureStore)
            m_features.push_back(&f);
        m_features.push_back(nullptr);
        m_instance = lilv_plugin_instantiate(m_entry.plugin, rate, m_features.data());
        if (!m_instance) {
            std::fprintf(stderr, "lv2: %s could not be instantiated (lilv_plugin_instantiate failed)\n",
                         m_info.uri.c_str());
            m_worker.reset();
            return false;
        }
        m_rate = rate;
        m_capacity = maxFrames;
        m_workerIface = static_cast<const LV2_Worker_Interface*>(
            lilv_instance_get_extension_data(m_instance, LV2_WORKER__interface));
        m_worker->attach(m_workerIface, lilv_instance_get_handle(m_instance));
        m_stateIface = static_cast<const LV2_State_Interface*>(
            lilv_instance_get_extension_data(m_instance, LV2_STATE__interface));
        m_zeros.assign(maxFrames, 0.0f);
        m_scratch.assign(maxFrames, 0.0f);
        m_sequence.assign(kAtomBytes / 8, 0);
        m_emptySequence.assign(kAtomBytes / 8, 0);
        m_atomOutputs.assign(m_atomOut.size(), std::vector<uint64_t>(kAtomBytes / 8, 0));
        m_silentIn.assign(std::max<size_t>(m_audioIn.size(), 1), m_zeros.data());
        m_scratchOut.assign(std::max<size_t>(m_audioOut.size(), 1), m_scratch.data());
        for (size_t i = 0; i < m_controls.size(); ++i)
            lilv_instance_connect_port(m_instance, uint32_t(i), &m_controls[i]);
        clearSequence(seq(m_sequence));
        clearSequence(seq(m_emptySequence));
        if (m_midiPort >= 0) lilv_instance_connect_port(m_instance, uint32_t(m_midiPort), m_sequence.data());
        for (uint32_t port : m_atomIn)
            lilv_instance_connect_port(m_instance, port, m_emptySequence.data());
        for (size_t k = 0; k < m_atomOut.size(); ++k)
            lilv_instance_connect_port(m_instance, m_atomOut[k], m_atomOutputs[k].data());
        if (m_stateIface && m_stateIface->restore) {
            // state:loadDefaultState (and every plug-in with a default lv2:state): the plug-in's default
            // state first, then a state the scene loaded.
            if (LilvState* defaults = lilv_state_new_from_world(world().world, UridMap::global().mapFeature(),
                                                                lilv_plugin_get_uri(m_entry.plugin))) {
                const LV2_Feature* features[] = {&m_featureStore[6], &m_featureStore[7], &m_featureStore[4],
                                                 nullptr};
                lilv_state_restore(defaults, m_instance, nullptr, nullptr, 0, features);
                lilv_state_free(defaults);
            }
        }
        if (!m_pendingProps.empty()) restoreProps(m_pendingProps);
        m_pendingProps.clear();
        return true;
    }

    void freeInstance() {
        if (!m_instance) return;
        if (m_worker) {
            m_worker->stop();
            // The worker spec: work scheduled with success is passed to work() eventually (a plug-in frees
            // what it no longer needs that way). Its answers have no run() left to go to.
            m_worker->runPendingHere();
        }
        lilv_instance_free(m_instance);
        m_instance = nullptr;
        m_worker.reset();
    }

    bool activate(double rate, uint32_t minFrames, uint32_t maxFrames) {
        if (m_active || !(rate >= 8000.0 && rate <= 384000.0) || maxFrames == 0 || minFrames > maxFrames)
            return false;
        if (m_instance && (rate != m_rate || maxFrames > m_capacity)) {
            m_pendingProps = saveProps();
            freeInstance();
        }
        if (!m_instance && !instantiate(rate, maxFrames)) return false;
        m_maxFrames = maxFrames;
        lilv_instance_activate(m_instance);
        // Work scheduled while inactive (a state restore's) is done now, on [main], in either render mode.
        m_worker->runPendingHere();
        m_active = true;
        settle();
        // The thread starts after settle(): what settle's run() schedules waits in the ring, so whichever
        // mode the first process() call picks, it is done before that call's run().
        m_worker->start();
        m_renderModeKnown = false;
        return true;
    }

    // One silent block after activation: plug-ins report their latency from run().
    void settle() noexcept {
        if (m_info.latencyPort < 0) return;
        const uint32_t frames = std::min<uint32_t>(m_maxFrames, 256);
        segue_process p{};
        p.frames_count = frames;
        p.inputs = m_silentIn.data();
        p.input_channels = m_instrument ? 0u : uint32_t(m_audioIn.size());
        p.outputs = m_scratchOut.data();
        p.output_channels = uint32_t(m_audioOut.size());
        clearSequence(seq(m_sequence));
        runSegment(p, 0, frames);
    }

    void deactivate() {
        if (!m_active) return;
        if (m_worker) m_worker->stop();
        lilv_instance_deactivate(m_instance);
        m_active = false;
    }

    // LV2 has no reset: deactivate and activate again (plug-ins may allocate in activate; documented).
    void reset() noexcept {
        if (!m_active) return;
        lilv_instance_deactivate(m_instance);
        lilv_instance_activate(m_instance);
        settle();
    }

    // ---- processing ----
    static LV2_Atom_Sequence* seq(std::vector<uint64_t>& buffer) {
        return reinterpret_cast<LV2_Atom_Sequence*>(buffer.data());
    }

    void clearSequence(LV2_Atom_Sequence* s) const noexcept {
        s->atom.type = urids().atomSequence;
        s->atom.size = sizeof(LV2_Atom_Sequence_Body);
        s->body.unit = 0;
        s->body.pad = 0;
    }

    void appendMidi(uint32_t frame, const uint8_t* data) noexcept {
        const uint8_t status = data[0];
        if (status < 0x80 || status >= 0xF0) return;
        const uint32_t size = (status & 0xF0) == 0xC0 || (status & 0xF0) == 0xD0 ? 2u : 3u;
        struct {
            LV2_Atom_Event event;
            uint8_t bytes[8];
        } e{};
        e.event.time.frames = int64_t(frame);
        e.event.body.size = size;
        e.event.body.type = urids().midiEvent;
        std::memcpy(e.bytes, data, size);
        if (!lv2_atom_sequence_append_event(seq(m_sequence), kAtomBytes - sizeof(LV2_Atom), &e.event))
            ++m_droppedMidi;
    }

    void runSegment(const segue_process& p, uint32_t from, uint32_t to) noexcept {
        const uint32_t frames = to - from;
        if (frames == 0) return;
        for (size_t c = 0; c < m_audioIn.size(); ++c) {
            const float* x =
                (m_instrument || c >= p.input_channels || !p.inputs) ? m_zeros.data() : p.inputs[c] + from;
            lilv_instance_connect_port(m_instance, m_audioIn[c], const_cast<float*>(x));
        }
        for (size_t c = 0; c < m_audioOut.size(); ++c)
            lilv_instance_connect_port(m_instance, m_audioOut[c],
                                       c < p.output_channels ? p.outputs[c] + from : m_scratch.data());
        for (uint32_t port : m_cvIn)
            lilv_instance_connect_port(m_instance, port, m_zeros.data());
        for (uint32_t port : m_cvOut)
            lilv_instance_connect_port(m_instance, port, m_scratch.data());
        for (auto& out : m_atomOutputs) {
            auto* atom = reinterpret_cast<LV2_Atom*>(out.data());
            atom->type = urids().atomChunk;
            atom->size = kAtomBytes - sizeof(LV2_Atom);
        }
        m_inRun.store(true, std::memory_order_relaxed);
        lilv_instance_run(m_instance, frames);
        m_inRun.store(false, std::memory_order_relaxed);
        m_worker->deliver();
    }

    segue_process_status process(const segue_process& p) noexcept {
        if (!m_active || p.frames_count == 0 || p.frames_count > m_maxFrames) return SEGUE_PROCESS_ERROR;
        if (!m_renderModeKnown) {
            // The first call of the activation says how the host renders, for the whole activation
            // (SEGUE_PROCESS_OFFLINE does not change before deactivate). Offline, the worker runs inline:
            // work scheduled in run() is done there and answered after it, so the render is the same on
            // every run. Joining the idle worker thread waits, which an offline render allows.
            m_renderModeKnown = true;
            if ((p.flags & SEGUE_PROCESS_OFFLINE) != 0) m_worker->runInline();
        }
        const DenormalsOff denormalsOff; // as on the engine's audio thread, whoever calls
        const uint32_t frames = p.frames_count;
        uint32_t start = 0;
        clearSequence(seq(m_sequence));
        const uint32_t count = p.in_events ? p.in_events->size(p.in_events) : 0;
        for (uint32_t k = 0; k < count; ++k) {
            const segue_event_header* h = p.in_events->get(p.in_events, k);
            if (!h) continue;
            const uint32_t frame = std::min(h->frame, frames - 1);
            if (h->type == SEGUE_EVENT_PARAM_VALUE) {
                const auto* e = reinterpret_cast<const segue_event_param_value*>(h);
                if (paramIndex(e->param_id) < 0) continue;
                if (frame > start) { // split: the change applies from its exact frame
                    runSegment(p, start, frame);
                    start = frame;
                    clearSequence(seq(m_sequence));
                }
                setParam(e->param_id, e->value);
            } else if (h->type == SEGUE_EVENT_MIDI && m_midiPort >= 0) {
                appendMidi(std::max(frame, start) - start,
                           reinterpret_cast<const segue_event_midi*>(h)->data);
            }
        }
        runSegment(p, start, frames);
        return SEGUE_PROCESS_CONTINUE;
    }

    // ---- state ----
    static LV2_State_Status storeProp(LV2_State_Handle handle, uint32_t key, const void* value, size_t size,
                                      uint32_t type, uint32_t flags) {
        auto* props = static_cast<std::vector<Prop>*>(handle);
        UridMap& map = UridMap::global();
        const char* k = map.unmap(key);
        const char* t = map.unmap(type);
        if (!k || !t || (!value && size)) return LV2_STATE_ERR_UNKNOWN;
        Prop p{k, t, flags, std::string(static_cast<const char*>(value), size)};
        for (Prop& existing : *props)
            if (existing.key == p.key) {
                existing = p;
                return LV2_STATE_SUCCESS;
            }
        props->push_back(std::move(p));
        return LV2_STATE_SUCCESS;
    }

    static const void* retrieveProp(LV2_State_Handle handle, uint32_t key, size_t* size, uint32_t* type,
                                    uint32_t* flags) {
        const auto* props = static_cast<const std::vector<Prop>*>(handle);
        const char* k = UridMap::global().unmap(key);
        if (!k) return nullptr;
        for (const Prop& p : *props)
            if (p.key == k) {
                if (size) *size = p.value.size();
                if (type) *type = UridMap::global().map(p.type.c_str());
                if (flags) *flags = p.flags;
                return p.value.data();
            }
        return nullptr;
    }

    std::vector<Prop> saveProps() {
        if (!m_instance || !m_stateIface || !m_stateIface->save) return m_pendingProps;
        std::vector<Prop> props;
        const LV2_Feature* features[] = {&m_featureStore[6], &m_featureStore[7],
                                         nullptr}; // mapPath, freePath
        m_stateIface->save(lilv_instance_get_handle(m_instance), &storeProp, &props,
                           LV2_STATE_IS_POD | LV2_STATE_IS_PORTABLE, features);
        std::sort(props.begin(), props.end(), [](const Prop& a, const Prop& b) { return a.key < b.key; });
        return props;
    }

    bool restoreProps(const std::vector<Prop>& props) {
        if (!m_stateIface || !m_stateIface->restore) return props.empty();
        // No worker:schedule: restore is called on [main] while the instance does not run, so the plug-in
        // restores synchronously (a schedule here made eg-sampler crash in its scheduled restore). That is
        // the same in both render modes: a restored state is complete before the next process() call.
        const LV2_Feature* features[] = {&m_featureStore[6], &m_featureStore[7], nullptr};
        const LV2_State_Status status = m_stateIface->restore(
            lilv_instance_get_handle(m_instance), &retrieveProp, const_cast<std::vector<Prop>*>(&props),
            LV2_STATE_IS_POD | LV2_STATE_IS_PORTABLE, features);
        return status == LV2_STATE_SUCCESS;
    }

    static std::string hex(const std::string& bytes) {
        static const char digits[] = "0123456789abcdef";
        std::string out;
        out.reserve(bytes.size() * 2);
        for (unsigned char c : bytes)
            out += digits[c >> 4], out += digits[c & 15];
        return out;
    }

    static bool unhex(const std::string& text, std::string& bytes) {
        if (text.size() % 2) return false;
        bytes.clear();
        const auto nibble = [](char c) {
            return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
        };
        for (size_t i = 0; i < text.size(); i += 2) {
            const int hi = nibble(text[i]), lo = nibble(text[i + 1]);
            if (hi < 0 || lo < 0) return false;
            bytes += char(hi << 4 | lo);
        }
        return true;
    }

    bool saveState(const segue_ostream* stream) {
        if (!stream || !stream->write) return false;
        std::string text = std::string(kStateMagic) + "\nplugin " + m_info.uri + "\n";
        for (size_t i = 0; i < m_info.params.size(); ++i)
            text += "port " + m_info.params[i].symbol + " " + formatValue(m_values[i]) + "\n";
        for (const Prop& p : saveProps())
            text +=
                "prop " + p.key + " " + p.type + " " + std::to_string(p.flags) + " " + hex(p.value) + "\n";
        char check[40];
        std::snprintf(check, sizeof check, "check %016" PRIx64 "\n", fnv64(text));
        text += check;
        for (size_t done = 0; done < text.size();) {
            const int64_t n = stream->write(stream, text.data() + done, text.size() - done);
            if (n <= 0) return false;
            done += size_t(n);
        }
        return true;
    }

    bool loadState(const segue_istream* stream) {
        if (!stream || !stream->read) return false;
        std::string text;
        char buffer[4096];
        for (;;) {
            const int64_t n = stream->read(stream, buffer, sizeof buffer);
            if (n < 0) return false;
            if (n == 0) break;
            text.append(buffer, size_t(n));
            if (text.size() > (64u << 20)) return false;
        }
        // The checksum line closes the text and covers everything before it.
        const size_t last = text.rfind("check ");
        if (last == std::string::npos || text.empty() || text.back() != '\n') return false;
        const std::string body = text.substr(0, last);
        char expected[40];
        std::snprintf(expected, sizeof expected, "check %016" PRIx64 "\n", fnv64(body));
        if (text.substr(last) != expected) return false;
        std::vector<std::string> lines;
        for (size_t at = 0; at < body.size();) {
            const size_t end = body.find('\n', at);
            if (end == std::string::npos) return false;
            lines.push_back(body.substr(at, end - at));
            at = end + 1;
        }
        if (lines.size() < 2 || lines[0] != kStateMagic || lines[1] != "plugin " + m_info.uri) return false;
        std::vector<std::pair<uint32_t, double>> values;
        std::vector<Prop> props;
        for (size_t i = 2; i < lines.size(); ++i) {
            std::vector<std::string> words;
            for (size_t at = 0; at <= lines[i].size();) {
                size_t end = lines[i].find(' ', at);
                if (end == std::string::npos) end = lines[i].size();
                words.push_back(lines[i].substr(at, end - at));
                at = end + 1;
            }
            if (words.size() == 3 && words[0] == "port") {
                const auto it = std::find_if(m_info.params.begin(), m_info.params.end(),
                                             [&](const Lv2Param& p) { return p.symbol == words[1]; });
                char* end = nullptr;
                const double v = std::strtod(words[2].c_str(), &end);
                if (it == m_info.params.end() || !end || *end || !std::isfinite(v)) return false;
                values.emplace_back(it->portIndex, v);
            } else if (words.size() == 5 && words[0] == "prop") {
                Prop p;
                p.key = words[1];
                p.type = words[2];
                char* end = nullptr;
                p.flags = uint32_t(std::strtoul(words[3].c_str(), &end, 10));
                if (!end || *end || !unhex(words[4], p.value)) return false;
                props.push_back(std::move(p));
            } else {
                return false;
            }
        }
        // Valid: apply.
        for (const auto& [id, v] : values)
            setParam(id, v);
        if (m_instance) {
            if (!props.empty() && !restoreProps(props)) return false;
            if (!m_active && m_worker) m_worker->runPendingHere();
        } else {
            m_pendingProps = std::move(props);
        }
        return true;
    }

    // Immutable after construction.
    segue_plugin m_plugin{};
    const Entry& m_entry;
    const Lv2PluginInfo& m_info;
    const segue_host* m_host;
    segue_plugin_params m_params{};
    segue_plugin_state m_state{};
    segue_plugin_latency m_latency{};
    segue_plugin_tail m_tail{};
    segue_plugin_audio_ports m_ports{};
    std::vector<uint32_t> m_audioIn, m_audioOut, m_cvIn, m_cvOut, m_atomIn, m_atomOut;
    int m_midiPort = -1;
    bool m_instrument = false;
    std::vector<int> m_portParam; // port index -> parameter index, -1 = not a parameter

    // Made at instantiation ([main]); the features point into these.
    LilvInstance* m_instance = nullptr;
    double m_rate = 0.0;
    uint32_t m_capacity = 0, m_maxFrames = 0;
    int32_t m_minBlock = 1, m_maxBlock = 0, m_nominalBlock = 0, m_sequenceSize = 0;
    float m_rateFloat = 0.0f;
    std::array<LV2_Options_Option, 6> m_options{};
    LV2_Log_Log m_log{};
    LV2_State_Map_Path m_mapPath{};
    LV2_State_Free_Path m_freePath{};
    std::array<LV2_Feature, 11> m_featureStore{};
    std::vector<const LV2_Feature*> m_features;
    std::unique_ptr<Worker> m_worker;
    const LV2_Worker_Interface* m_workerIface = nullptr;
    const LV2_State_Interface* m_stateIface = nullptr;
    std::vector<float> m_zeros, m_scratch;
    std::vector<uint64_t> m_sequence, m_emptySequence; // 8-byte aligned atom buffers
    std::vector<std::vector<uint64_t>> m_atomOutputs;
    std::vector<const float*> m_silentIn;
    std::vector<float*> m_scratchOut;
    std::vector<Prop> m_pendingProps; // a loaded state's properties, for the instance not made yet
    bool m_active = false;
    bool m_renderModeKnown = false; // [audio] the activation's first process() call has set the worker mode

    // Port values: written by [main] while inactive and by the audio thread in process().
    std::vector<double> m_values;  // per parameter
    std::vector<float> m_controls; // per port (the buffers the control ports are connected to)
    int64_t m_droppedMidi = 0;
    std::atomic<bool> m_inRun{false};
};

// ---- the factory ----

std::vector<const Entry*>& supportedEntries() {
    static std::vector<const Entry*> entries = [] {
        std::vector<const Entry*> out;
        for (const Entry& e : world().entries)
            if (e.info.supported) out.push_back(&e);
        return out;
    }();
    return entries;
}

const segue_plugin_factory kFactory{
    [](const segue_plugin_factory*) { return uint32_t(supportedEntries().size()); },
    [](const segue_plugin_factory*, uint32_t index) -> const segue_plugin_descriptor* {
        return index < supportedEntries().size() ? &supportedEntries()[index]->descriptor : nullptr;
    },
    [](const segue_plugin_factory*, const segue_host* host, const char* id) -> const segue_plugin* {
        if (!id || !host) return nullptr;
        for (const Entry* e : supportedEntries())
            if (e->info.id == id) {
                static std::map<const Entry*, std::string> loadProblems; // [main] the binary checked once
                auto it = loadProblems.find(e);
                if (it == loadProblems.end()) it = loadProblems.emplace(e, checkBinaryLoads(e->info)).first;
                if (!it->second.empty()) {
                    std::fprintf(stderr, "lv2: %s\n", it->second.c_str());
                    return nullptr;
                }
                return (new Bridge(*e, host))->plugin();
            }
        return nullptr;
    }};

} // namespace

const segue_plugin_factory* bridgeFactory() {
    return &kFactory;
}

} // namespace segue::plugins::lv2
