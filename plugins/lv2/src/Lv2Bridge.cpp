// The bridge: one LV2 instance behind Segue's C ABI (segue_plugin), and the factory listing the supported
// LV2 plug-ins. See segue/plugins/Lv2Host.h.
//
// An LV2 instance needs its sample rate when it is created, so the lilv instance is made in the first
// activate() (and again when the rate or the maximum block grows); until then parameter values and a
// loaded state are kept by the bridge and applied to the instance it makes.
//
// The bridge is the ABI wrapper and the lifecycle; the rest are units behind it: Lv2Ports (audio and CV
// ports, stand-in buffers), Lv2Params (control ports), Lv2Atoms (atom ports, MIDI translation), Lv2Worker
// (the worker extension), Lv2State (the saved state), Lv2Options (options, features and the log).
#include "Lv2Atoms.h"
#include "Lv2Internal.h"
#include "Lv2Options.h"
#include "Lv2Params.h"
#include "Lv2Ports.h"
#include "Lv2State.h"
#include "Lv2Worker.h"

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

namespace segue::plugins::lv2 {

namespace {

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

// [audio] The log stays quiet for the whole of an [audio] call (process(), reset()) on this thread.
class AudioCallScope {
public:
    explicit AudioCallScope(Lv2Log& log) noexcept : m_log(log) { m_log.enterAudioCall(); }
    ~AudioCallScope() { m_log.leaveAudioCall(); }
    AudioCallScope(const AudioCallScope&) = delete;
    AudioCallScope& operator=(const AudioCallScope&) = delete;

private:
    Lv2Log& m_log;
};

class Bridge {
public:
    Bridge(const Entry& entry, const segue_host* host)
        : m_entry(entry), m_info(entry.info), m_host(host), m_ports(entry),
          m_params(entry.info, m_ports.count()) {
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
        initExtensions();
    }

    ~Bridge() {
        if (m_active) deactivate();
        freeInstance();
    }

    const segue_plugin* plugin() const { return &m_plugin; }

private:
    static Bridge* self(const segue_plugin* p) { return static_cast<Bridge*>(p->plugin_data); }

    void initExtensions() {
        m_abi.params.count = [](const segue_plugin* p) { return uint32_t(self(p)->m_info.params.size()); };
        m_abi.params.get_info = [](const segue_plugin* p, uint32_t index, segue_param_info* info) {
            return self(p)->m_params.info(index, info);
        };
        m_abi.params.get_value = [](const segue_plugin* p, uint32_t id, double* value) {
            return self(p)->m_params.value(id, value);
        };
        m_abi.params.value_to_text = [](const segue_plugin* p, uint32_t id, double value, char* text,
                                        uint32_t size) {
            return self(p)->m_params.valueToText(id, value, text, size);
        };
        m_abi.params.text_to_value = [](const segue_plugin* p, uint32_t id, const char* text, double* value) {
            return self(p)->m_params.textToValue(id, text, value);
        };
        m_abi.params.flush = [](const segue_plugin* p, const segue_input_events* in,
                                const segue_output_events*) {
            const uint32_t n = in->size(in);
            for (uint32_t k = 0; k < n; ++k) {
                const segue_event_header* h = in->get(in, k);
                if (h && h->type == SEGUE_EVENT_PARAM_VALUE) {
                    const auto* e = reinterpret_cast<const segue_event_param_value*>(h);
                    self(p)->m_params.set(e->param_id, e->value);
                }
            }
        };
        m_abi.state.save = [](const segue_plugin* p, const segue_ostream* s) {
            return self(p)->saveState(s);
        };
        m_abi.state.load = [](const segue_plugin* p, const segue_istream* s) {
            return self(p)->loadState(s);
        };
        m_abi.latency.get = [](const segue_plugin* p) { return self(p)->m_params.latency(); };
        m_abi.tail.get = [](const segue_plugin*) {
            return uint32_t(SEGUE_TAIL_INFINITE);
        }; // LV2 declares no tail
        m_abi.ports.get = [](const segue_plugin* p, segue_audio_ports_info* info) {
            const Bridge* b = self(p);
            info->input_channels = b->m_ports.inputChannels();
            info->output_channels = b->m_ports.outputChannels();
            info->flags = 0;
            return true;
        };
    }

    const void* extension(const char* id) const {
        if (!id) return nullptr;
        if (!std::strcmp(id, SEGUE_EXT_PARAMS)) return &m_abi.params;
        if (!std::strcmp(id, SEGUE_EXT_STATE)) return &m_abi.state;
        if (!std::strcmp(id, SEGUE_EXT_LATENCY)) return &m_abi.latency;
        if (!std::strcmp(id, SEGUE_EXT_TAIL)) return &m_abi.tail;
        if (!std::strcmp(id, SEGUE_EXT_AUDIO_PORTS)) return &m_abi.ports;
        return nullptr;
    }

    // ---- lifecycle ----
    bool instantiate(double rate, uint32_t maxFrames) {
        m_worker = std::make_unique<Worker>();
        m_features.build(rate, maxFrames, m_worker->feature(), m_log.feature());
        m_instance = lilv_plugin_instantiate(m_entry.plugin, rate, m_features.all());
        if (!m_instance) {
            std::fprintf(stderr, "lv2: %s could not be instantiated (lilv_plugin_instantiate failed)\n",
                         m_info.uri.c_str());
            m_worker.reset();
            return false;
        }
        m_rate = rate;
        m_capacity = maxFrames;
        m_worker->attach(static_cast<const LV2_Worker_Interface*>(
                             lilv_instance_get_extension_data(m_instance, LV2_WORKER__interface)),
                         lilv_instance_get_handle(m_instance));
        m_stateIface = static_cast<const LV2_State_Interface*>(
            lilv_instance_get_extension_data(m_instance, LV2_STATE__interface));
        m_ports.allocate(maxFrames);
        m_atoms.allocate(m_ports.atomOut().size());
        m_params.connect(m_instance);
        m_atoms.connect(m_instance, m_ports.midiPort(), m_ports.atomIn(), m_ports.atomOut());
        if (m_stateIface && m_stateIface->restore) {
            // state:loadDefaultState (and every plug-in with a default lv2:state): the plug-in's default
            // state first, then a state the scene loaded.
            if (LilvState* defaults = lilv_state_new_from_world(world().world, UridMap::global().mapFeature(),
                                                                lilv_plugin_get_uri(m_entry.plugin))) {
                const LV2_Feature* features[] = {m_features.mapPath(), m_features.freePath(),
                                                 m_features.schedule(), nullptr};
                lilv_state_restore(defaults, m_instance, nullptr, nullptr, 0, features);
                lilv_state_free(defaults);
            }
        }
        if (!m_pendingProps.empty()) restorePluginProps(m_pendingProps);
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
            m_pendingProps = pluginProps();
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
        const segue_process p = m_ports.silentProcess(frames);
        m_atoms.clearMidi();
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
        const AudioCallScope quiet(m_log); // [audio]: no I/O from the log until reset() returns
        lilv_instance_deactivate(m_instance);
        lilv_instance_activate(m_instance);
        settle();
    }

    // ---- processing ----
    void runSegment(const segue_process& p, uint32_t from, uint32_t to) noexcept {
        const uint32_t frames = to - from;
        if (frames == 0) return;
        m_ports.connectSegment(m_instance, p, from);
        m_atoms.prepareOutputs();
        m_log.setInRun(true);
        lilv_instance_run(m_instance, frames);
        m_log.setInRun(false);
        m_worker->deliver();
    }

    segue_process_status process(const segue_process& p) noexcept {
        if (!m_active || p.frames_count == 0 || p.frames_count > m_maxFrames) return SEGUE_PROCESS_ERROR;
        const AudioCallScope quiet(m_log); // no I/O from the log until process() returns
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
        m_atoms.clearMidi();
        const uint32_t count = p.in_events ? p.in_events->size(p.in_events) : 0;
        for (uint32_t k = 0; k < count; ++k) {
            const segue_event_header* h = p.in_events->get(p.in_events, k);
            if (!h) continue;
            const uint32_t frame = std::min(h->frame, frames - 1);
            if (h->type == SEGUE_EVENT_PARAM_VALUE) {
                const auto* e = reinterpret_cast<const segue_event_param_value*>(h);
                if (m_params.index(e->param_id) < 0) continue;
                if (frame > start) { // split: the change applies from its exact frame
                    runSegment(p, start, frame);
                    start = frame;
                    m_atoms.clearMidi();
                }
                m_params.set(e->param_id, e->value);
            } else if (h->type == SEGUE_EVENT_MIDI && m_ports.midiPort() >= 0) {
                m_atoms.appendMidi(std::max(frame, start) - start,
                                   reinterpret_cast<const segue_event_midi*>(h)->data);
            }
        }
        runSegment(p, start, frames);
        return SEGUE_PROCESS_CONTINUE;
    }

    // ---- state ----
    std::vector<Lv2Prop> pluginProps() {
        if (!m_instance || !m_stateIface || !m_stateIface->save) return m_pendingProps;
        const LV2_Feature* features[] = {m_features.mapPath(), m_features.freePath(), nullptr};
        return saveProps(*m_stateIface, lilv_instance_get_handle(m_instance), features);
    }

    bool restorePluginProps(const std::vector<Lv2Prop>& props) {
        if (!m_stateIface || !m_stateIface->restore) return props.empty();
        // No worker:schedule: restore is called on [main] while the instance does not run, so the plug-in
        // restores synchronously (a schedule here made eg-sampler crash in its scheduled restore). That is
        // the same in both render modes: a restored state is complete before the next process() call.
        const LV2_Feature* features[] = {m_features.mapPath(), m_features.freePath(), nullptr};
        return restoreProps(*m_stateIface, lilv_instance_get_handle(m_instance), props, features);
    }

    bool saveState(const segue_ostream* stream) {
        if (!stream || !stream->write) return false;
        std::vector<double> values;
        for (size_t i = 0; i < m_info.params.size(); ++i)
            values.push_back(m_params.valueAt(i));
        return writeAll(stream, encodeState(m_info, values, pluginProps()));
    }

    bool loadState(const segue_istream* stream) {
        std::string text;
        if (!readAll(stream, text)) return false;
        std::vector<std::pair<uint32_t, double>> values;
        std::vector<Lv2Prop> props;
        if (!decodeState(text, m_info, values, props)) return false;
        // Valid: apply.
        for (const auto& [id, v] : values)
            m_params.set(id, v);
        if (m_instance) {
            if (!props.empty() && !restorePluginProps(props)) return false;
            if (!m_active && m_worker) m_worker->runPendingHere();
        } else {
            m_pendingProps = std::move(props);
        }
        return true;
    }

    // ---- the ABI wrapper: immutable after construction ----
    segue_plugin m_plugin{};
    struct AbiExtensions {
        segue_plugin_params params{};
        segue_plugin_state state{};
        segue_plugin_latency latency{};
        segue_plugin_tail tail{};
        segue_plugin_audio_ports ports{};
    } m_abi;
    const Entry& m_entry;
    const Lv2PluginInfo& m_info;
    const segue_host* m_host;

    // ---- the units behind it ----
    Lv2Ports m_ports;       // port layout immutable; buffers made at instantiation
    Lv2Params m_params;     // written by [main] while inactive and by the audio thread in process()
    Lv2AtomPorts m_atoms;   // buffers made at instantiation, then [audio]
    Lv2Log m_log;           // [any]
    Lv2Features m_features; // made at instantiation ([main]); the instance points into it
    std::unique_ptr<Worker> m_worker;

    // ---- the instance ([main] unless marked) ----
    LilvInstance* m_instance = nullptr;
    const LV2_State_Interface* m_stateIface = nullptr;
    double m_rate = 0.0;
    uint32_t m_capacity = 0, m_maxFrames = 0;
    std::vector<Lv2Prop> m_pendingProps; // a loaded state's properties, for the instance not made yet
    bool m_active = false;
    bool m_renderModeKnown = false; // [audio] the activation's first process() call has set the worker mode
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
