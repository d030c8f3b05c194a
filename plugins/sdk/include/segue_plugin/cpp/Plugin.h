#pragma once
// The C++ helper layer of the Segue plug-in SDK: derive from Plugin, declare parameters in the
// constructor, implement render(), and the ABI (segue_plugin.h) is done for you. Header-only, C++17.
//
// Aims:
//   - A plug-in is a page of code: parameters are a table (ParamSpec), state save/load, value <-> text,
//     MIDI decoding, sample-accurate splitting of the block at events and sleeping after the tail are
//     done here. Sleeping and waking happen on exact frames (tail frames into silent input; the first
//     non-zero sample or event), so a plug-in's output does not depend on the host's block sizes.
//   - Nothing C++ crosses the ABI: every entry point catches exceptions. One escaping render() makes
//     process() return SEGUE_PROCESS_ERROR (the host bypasses the instance and reports a fault).
//   - process() never allocates or locks: parameter values set on [main] (state load, flush) reach the
//     audio thread through per-parameter atomics, applied at the start of the next block. In an offline
//     render (AudioBlock::offline, offline()) the derived class may wait and allocate in its hooks.
//
// Threads (see segue_plugin/version.h): the constructor, activate(), deactivate(), saveExtra() and
// loadExtra() run on [main]; reset(), paramChanged(), midi(), transport(), render() and quiet() on
// [audio]. paramChanged() is also called on [main] inside activate, before processing starts.
//
// Ownership: the instance owns everything it allocates; the host pointer is borrowed for its lifetime.

#include "segue_plugin/cpp/Midi.h"
#include "segue_plugin/cpp/Params.h"
#include "segue_plugin/segue_plugin.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#if defined(__x86_64__) || defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace segue::sdk {

// One stretch of the block between two events: frames [offset, offset + frames) of the process call.
struct AudioBlock {
    const float* const* inputs = nullptr; // whole-block pointers; use in(c)
    float* const* outputs = nullptr;      // whole-block pointers; use out(c)
    uint32_t inputChannels = 0;
    uint32_t outputChannels = 0;
    uint32_t offset = 0;
    uint32_t frames = 0;
    bool inputSilent = false;
    // SEGUE_PROCESS_OFFLINE: the host renders offline, so work that waits (a load) may be done here, and
    // it may allocate. The same for every block of an activation.
    bool offline = false;
    // The sidechain (segue.sidechain/1, declared with setSidechain): null when the host connected none,
    // else sidechainChannels whole-block pointers, aligned with the inputs; use sidechainIn(c).
    const float* const* sidechain = nullptr;
    uint32_t sidechainChannels = 0;

    const float* in(uint32_t channel) const noexcept { return inputs[channel] + offset; }
    const float* sidechainIn(uint32_t channel) const noexcept { return sidechain[channel] + offset; }
    float* out(uint32_t channel) const noexcept { return outputs[channel] + offset; }
};

// Sets flush-to-zero and denormals-are-zero for the scope of a call and restores the caller's flags.
class ScopedFlushToZero {
public:
#if defined(__x86_64__) || defined(__SSE__)
    ScopedFlushToZero() noexcept : m_saved(_mm_getcsr()) {
        _mm_setcsr(m_saved | 0x8040u);
    }
    ~ScopedFlushToZero() {
        _mm_setcsr(m_saved);
    }

private:
    unsigned m_saved;
#endif
};

class Plugin {
public:
    Plugin(const segue_host* host, const segue_plugin_descriptor* descriptor) : m_host(host) {
        m_plugin.desc = descriptor;
        m_plugin.plugin_data = this;
        m_plugin.init = &Plugin::abiInit;
        m_plugin.destroy = &Plugin::abiDestroy;
        m_plugin.activate = &Plugin::abiActivate;
        m_plugin.deactivate = &Plugin::abiDeactivate;
        m_plugin.reset = &Plugin::abiReset;
        m_plugin.process = &Plugin::abiProcess;
        m_plugin.get_extension = &Plugin::abiGetExtension;
    }
    virtual ~Plugin() = default;
    Plugin(const Plugin&) = delete;
    Plugin& operator=(const Plugin&) = delete;

    const segue_plugin* abi() const noexcept { return &m_plugin; }

protected:
    // ---- declarations [main], in the derived constructor ---------------------------------------------
    void addParam(const ParamSpec& spec) {
        auto slot = std::make_unique<ParamSlot>();
        slot->spec = spec;
        slot->audioValue = spec.defaultValue;
        slot->mainValue.store(spec.defaultValue, std::memory_order_relaxed);
        if (spec.id < 1024) {
            if (m_indexById.size() <= spec.id) m_indexById.resize(spec.id + 1, -1);
            m_indexById[spec.id] = int(m_params.size());
        }
        if (spec.flags & SEGUE_PARAM_BYPASS) m_bypassIndex = int(m_params.size());
        m_params.push_back(std::move(slot));
    }
    void addMidiMapping(int channel, int cc, uint32_t paramId) {
        m_mappings.push_back(segue_midi_mapping{int16_t(channel), uint8_t(cc), paramId});
    }
    // segue.sidechain/1: a sidechain input of `channels` (1..8) the host may connect to another bus; render()
    // then finds it in AudioBlock::sidechain (null when none is connected).
    void setSidechain(uint32_t channels) { m_sidechainChannels = std::min<uint32_t>(channels, 8); }
    void setAudioPorts(uint32_t inputChannels, uint32_t outputChannels, bool inPlace) {
        m_ports =
            segue_audio_ports_info{inputChannels, outputChannels, inPlace ? SEGUE_AUDIO_PORTS_IN_PLACE : 0u};
    }

    // ---- hooks --------------------------------------------------------------------------------------
    // [main] Allocate here. Parameters already hold their values; paramChanged() and reset() follow.
    virtual bool activate(double sampleRate, uint32_t minFrames, uint32_t maxFrames) {
        (void)sampleRate, (void)minFrames, (void)maxFrames;
        return true;
    }
    virtual void deactivate() {}
    // [audio] Clears signal state and snaps smoothers to their targets. Called after activate too.
    virtual void reset() noexcept {}
    // [audio] A parameter changed (value clamped to its range). Set smoother targets here.
    virtual void paramChanged(uint32_t id, double value) noexcept { (void)id, (void)value; }
    // [audio] A MIDI message at `frame` (render() has produced everything before it).
    virtual void midi(const MidiMessage& message, uint32_t frame) noexcept { (void)message, (void)frame; }
    // [audio]
    virtual void transport(const segue_event_transport& t) noexcept { (void)t; }
    // [audio] Produce block.frames frames of output. May throw: the helper catches it at the ABI.
    virtual void render(const AudioBlock& block) = 0;
    // [main][audio] active.
    virtual uint32_t latencyFrames() const noexcept { return 0; }
    virtual uint32_t tailFrames() const noexcept { return 0; }
    // [audio] True when silent input would give silent output from now on, judged after a block with
    // silent input and no event (an instrument: no voice sounds); the instance then sleeps from the end
    // of that block. The default: false. An effect does not need it: it sleeps exactly tailFrames()
    // frames into a run of silent input (see processBlock), when tailFrames() is finite.
    virtual bool quiet() const noexcept { return false; }
    // [main] State beyond the parameters (a sampler's zones). Deterministic bytes.
    virtual void saveExtra(std::string& out) const { (void)out; }
    virtual bool loadExtra(const std::string& in) { return in.empty(); }

    // ---- for the derived class ----------------------------------------------------------------------
    // [audio] The current value of a parameter (the default for an unknown id: 0).
    double param(uint32_t id) const noexcept {
        const int index = indexOf(id);
        return index < 0 ? 0.0 : m_params[size_t(index)]->audioValue;
    }
    double sampleRate() const noexcept { return m_sampleRate; }
    // [audio] Inside a process call (render() and the event hooks): SEGUE_PROCESS_OFFLINE, as in
    // AudioBlock::offline. The same for the whole activation; false before the first call.
    bool offline() const noexcept { return m_offline; }
    uint32_t maxFrames() const noexcept { return m_maxFrames; }
    const segue_host* host() const noexcept { return m_host; }
    // [audio] inside render(): MIDI out at a frame of the current process call.
    bool pushMidiOut(uint32_t frame, const uint8_t data[3]) noexcept {
        if (!m_outEvents) return false;
        segue_event_midi e{};
        e.header = segue_event_header{uint32_t(sizeof e), frame, SEGUE_EVENT_MIDI, 0};
        std::memcpy(e.data, data, 3);
        return m_outEvents->try_push(m_outEvents, &e.header);
    }
    // [main] Through the host's segue.log/1, when it has one.
    void log(segue_log_severity severity, const char* message) const noexcept {
        if (!m_host || !m_host->get_extension) return;
        const auto* log = static_cast<const segue_host_log*>(m_host->get_extension(m_host, SEGUE_EXT_LOG));
        if (log && log->log) log->log(m_host, severity, message);
    }
    void requestRestart() const noexcept {
        if (m_host && m_host->request_restart) m_host->request_restart(m_host);
    }

private:
    struct ParamSlot {
        ParamSpec spec;
        double audioValue = 0.0;          // audio thread
        std::atomic<double> mainValue{0}; // last value, for [main] (get_value, save); written by both
        std::atomic<bool> dirty{false};   // [main] changed mainValue: apply at the next block
    };

    static Plugin& self(const segue_plugin* p) noexcept { return *static_cast<Plugin*>(p->plugin_data); }

    int indexOf(uint32_t id) const noexcept {
        if (id < m_indexById.size()) return m_indexById[id];
        for (size_t i = 0; i < m_params.size(); ++i)
            if (m_params[i]->spec.id == id) return int(i);
        return -1;
    }

    // [audio] A value from an event (or [main] in activate).
    void applyParam(size_t index, double value) noexcept {
        ParamSlot& slot = *m_params[index];
        value = slot.spec.clamp(value);
        slot.audioValue = value;
        slot.mainValue.store(value, std::memory_order_relaxed);
        paramChanged(slot.spec.id, value);
    }
    // [main] A value set while not processing (state, flush): the audio thread applies it.
    void setFromMain(size_t index, double value) noexcept {
        ParamSlot& slot = *m_params[index];
        slot.mainValue.store(slot.spec.clamp(value), std::memory_order_relaxed);
        slot.dirty.store(true, std::memory_order_release);
    }
    void applyDirty() noexcept {
        for (size_t i = 0; i < m_params.size(); ++i) {
            ParamSlot& slot = *m_params[i];
            if (slot.dirty.exchange(false, std::memory_order_acquire))
                applyParam(i, slot.mainValue.load(std::memory_order_relaxed));
        }
    }

    static void zeroOutputs(const segue_process& p) noexcept {
        for (uint32_t c = 0; c < p.output_channels; ++c)
            std::fill(p.outputs[c], p.outputs[c] + p.frames_count, 0.0f);
    }

    void renderRange(const segue_process& p, uint32_t from, uint32_t to, bool silent) {
        if (to <= from) return;
        AudioBlock block{p.inputs, p.outputs, p.input_channels, p.output_channels, from, to - from, silent};
        block.offline = m_offline;
        if (sidechainConnected(p)) {
            block.sidechain = p.sidechain;
            block.sidechainChannels = p.sidechain_channels;
        }
        if (m_bypassIndex >= 0 && m_params[size_t(m_bypassIndex)]->audioValue >= 0.5) {
            for (uint32_t c = 0; c < p.output_channels; ++c) {
                float* out = block.out(c);
                if (p.input_channels == 0)
                    std::fill(out, out + block.frames, 0.0f);
                else {
                    const float* in = block.in(std::min(c, p.input_channels - 1));
                    if (in != out) std::copy(in, in + block.frames, out);
                }
            }
            return;
        }
        render(block);
    }

    // Renders [from, to), applying the events (index `next` on) whose frame is before `to` at their frames;
    // events before `from` (only the transport, while asleep) are applied without rendering.
    void renderSpan(const segue_process& p, uint32_t from, uint32_t to, uint32_t& next, bool silent) {
        const uint32_t count = p.in_events ? p.in_events->size(p.in_events) : 0;
        uint32_t position = from;
        for (; next < count; ++next) {
            const segue_event_header* e = p.in_events->get(p.in_events, next);
            if (!e) continue;
            if (e->frame >= to && to < p.frames_count) break;
            const uint32_t frame = std::clamp(e->frame, position, to);
            renderRange(p, position, frame, silent);
            position = frame;
            if (e->type == SEGUE_EVENT_PARAM_VALUE && e->size >= sizeof(segue_event_param_value)) {
                const auto* pv = reinterpret_cast<const segue_event_param_value*>(e);
                const int index = indexOf(pv->param_id);
                if (index >= 0) applyParam(size_t(index), pv->value);
            } else if (e->type == SEGUE_EVENT_MIDI && e->size >= sizeof(segue_event_midi)) {
                midi(MidiMessage::decode(reinterpret_cast<const segue_event_midi*>(e)->data),
                     std::min(frame, p.frames_count - 1));
            } else if (e->type == SEGUE_EVENT_TRANSPORT && e->size >= sizeof(segue_event_transport)) {
                transport(*reinterpret_cast<const segue_event_transport*>(e));
            }
        }
        renderRange(p, position, to, silent);
    }

    // ABI 1.1: the host set the sidechain fields (and this plug-in declared one).
    bool sidechainConnected(const segue_process& p) const noexcept {
        return m_sidechainChannels > 0 && (p.flags & SEGUE_PROCESS_SIDECHAIN) && p.sidechain &&
               p.sidechain_channels >= m_sidechainChannels;
    }

    // An effect with a finite tail sleeps by the tail rule; an instrument by quiet().
    bool sleepsAfterTail(const segue_process& p) const noexcept {
        return p.input_channels > 0 && tailFrames() != SEGUE_TAIL_INFINITE;
    }

    static void zeroRange(const segue_process& p, uint32_t from, uint32_t to) noexcept {
        for (uint32_t c = 0; c < p.output_channels; ++c)
            std::fill(p.outputs[c] + from, p.outputs[c] + to, 0.0f);
    }

    // Sleeping is exact to the frame, so that output never depends on how the host splits time into
    // blocks: an effect with a finite tail goes to sleep (output 0, reset()) exactly `tail` frames into
    // a run of silent input without events, and a sleeping instance wakes on the frame of the first
    // non-zero input sample or event, not at the start of the block that brings it.
    segue_process_status processBlock(const segue_process& p) {
        m_offline = (p.flags & SEGUE_PROCESS_OFFLINE) != 0;
        applyDirty();
        const uint32_t frames = p.frames_count;
        const bool silent = (p.flags & SEGUE_PROCESS_INPUT_SILENT) != 0;
        const uint32_t count = p.in_events ? p.in_events->size(p.in_events) : 0;
        // The first and the last frame with activity: a non-zero input sample or an event that is not
        // the transport.
        uint32_t first = frames;
        int64_t last = -1;
        for (uint32_t i = 0; i < count; ++i) {
            const segue_event_header* e = p.in_events->get(p.in_events, i);
            if (!e || e->type == SEGUE_EVENT_TRANSPORT) continue;
            const uint32_t f = std::min(e->frame, frames - 1);
            first = std::min(first, f);
            last = std::max<int64_t>(last, f);
        }
        // A connected sidechain's samples are activity too: a keyed effect tracks its key while its own
        // input is silent.
        if (sidechainConnected(p) && !(p.flags & SEGUE_PROCESS_SIDECHAIN_SILENT))
            for (uint32_t c = 0; c < p.sidechain_channels; ++c) {
                const float* x = p.sidechain[c];
                for (uint32_t i = 0; i < first; ++i)
                    if (x[i] != 0.0f) {
                        first = i;
                        break;
                    }
                for (int64_t i = int64_t(frames) - 1; i > last; --i)
                    if (x[i] != 0.0f) {
                        last = i;
                        break;
                    }
            }
        if (!silent && p.inputs) {
            for (uint32_t c = 0; c < p.input_channels; ++c) {
                const float* x = p.inputs[c];
                for (uint32_t i = 0; i < first; ++i)
                    if (x[i] != 0.0f) {
                        first = i;
                        break;
                    }
                for (int64_t i = int64_t(frames) - 1; i > last; --i)
                    if (x[i] != 0.0f) {
                        last = i;
                        break;
                    }
            }
        }
        m_outEvents = p.out_events;
        uint32_t next = 0;
        uint32_t position = 0; // the next frame to render
        const uint32_t tail = tailFrames();
        if (m_asleep) {
            if (first == frames) {
                renderSpan(p, frames, frames, next, silent); // transport events only
                m_outEvents = nullptr;
                zeroOutputs(p);
                return SEGUE_PROCESS_SLEEP;
            }
            zeroRange(p, 0, first);
            m_asleep = false;
            m_silentFramesBeforeBlock = 0;
            position = first;
        } else {
            // The run of silence that ends this block's leading part (before `first`) reaches the tail.
            if (sleepsAfterTail(p) && m_silentFramesBeforeBlock + first > 0 &&
                m_silentFramesBeforeBlock + first >= uint64_t(tail)) {
                // The tail ends at frame `end` of this block, before any activity.
                const uint32_t end = uint32_t(uint64_t(tail) > m_silentFramesBeforeBlock
                                                  ? uint64_t(tail) - m_silentFramesBeforeBlock
                                                  : 0);
                renderSpan(p, 0, end, next, silent);
                zeroRange(p, end, first);
                reset();
                if (first == frames) {
                    renderSpan(p, frames, frames, next, silent);
                    m_outEvents = nullptr;
                    m_asleep = true;
                    // SLEEP promises a silent block: only when the tail ended before it began.
                    return end == 0 ? SEGUE_PROCESS_SLEEP : SEGUE_PROCESS_CONTINUE;
                }
                m_silentFramesBeforeBlock = 0;
                position = first;
            }
        }
        if (position > 0) renderSpan(p, position, position, next, silent); // events before the wake frame
        // The run of silence after the last activity reaches the tail inside this block: asleep there.
        if (sleepsAfterTail(p) && last >= 0 && uint64_t(last) + 1 + tail < frames) {
            const uint32_t at = uint32_t(last) + 1 + tail;
            renderSpan(p, position, at, next, silent);
            zeroRange(p, at, frames);
            renderSpan(p, frames, frames, next, silent); // transport events only
            m_outEvents = nullptr;
            reset();
            m_asleep = true; // SLEEP from the next silent block (this one is not silent)
            return SEGUE_PROCESS_CONTINUE;
        }
        renderSpan(p, position, frames, next, silent);
        m_outEvents = nullptr;
        m_silentFramesBeforeBlock =
            last < 0 ? m_silentFramesBeforeBlock + frames : uint64_t(frames - 1 - uint32_t(last));
        // A plug-in's own judgement (an instrument whose voices have all ended): asleep from the end of
        // this block, whose output stands; SLEEP (a silent block) from the next one.
        if (last < 0 && quiet()) {
            reset();
            m_asleep = true;
        }
        return SEGUE_PROCESS_CONTINUE;
    }

    // ---- the ABI ------------------------------------------------------------------------------------
    static bool abiInit(const segue_plugin*) { return true; }
    static void abiDestroy(const segue_plugin* p) { delete &self(p); }
    static bool abiActivate(const segue_plugin* p, double sampleRate, uint32_t minFrames,
                            uint32_t maxFrames) {
        Plugin& s = self(p);
        if (s.m_active || !(sampleRate > 0.0) || maxFrames == 0 || minFrames > maxFrames) return false;
        try {
            s.m_sampleRate = sampleRate;
            s.m_maxFrames = maxFrames;
            // param() inside activate() already reads the values set on [main] (state, flush).
            for (const auto& slot : s.m_params)
                slot->audioValue = slot->spec.clamp(slot->mainValue.load(std::memory_order_relaxed));
            if (!s.activate(sampleRate, minFrames, maxFrames)) return false;
            for (size_t i = 0; i < s.m_params.size(); ++i) {
                s.m_params[i]->dirty.store(false, std::memory_order_relaxed);
                s.applyParam(i, s.m_params[i]->mainValue.load(std::memory_order_relaxed));
            }
            s.reset();
            s.m_silentFramesBeforeBlock = 0;
            s.m_asleep = false;
            s.m_offline = false;
            s.m_active = true;
            return true;
        } catch (...) {
            return false;
        }
    }
    static void abiDeactivate(const segue_plugin* p) {
        Plugin& s = self(p);
        if (!s.m_active) return;
        s.m_active = false;
        try {
            s.deactivate();
        } catch (...) {
        }
    }
    static void abiReset(const segue_plugin* p) {
        Plugin& s = self(p);
        if (!s.m_active) return;
        try {
            ScopedFlushToZero ftz;
            s.reset();
            s.m_silentFramesBeforeBlock = 0;
            s.m_asleep = false;
        } catch (...) {
            s.m_faulted = true;
        }
    }
    static segue_process_status abiProcess(const segue_plugin* p, const segue_process* process) {
        Plugin& s = self(p);
        if (!s.m_active || !process || s.m_faulted) return SEGUE_PROCESS_ERROR;
        try {
            ScopedFlushToZero ftz;
            return s.processBlock(*process);
        } catch (...) {
            s.m_faulted = true; // an exception reached the ABI: the host treats the instance as faulty
            s.m_outEvents = nullptr;
            return SEGUE_PROCESS_ERROR;
        }
    }

    // segue.audio-ports/1
    static bool abiPortsGet(const segue_plugin* p, segue_audio_ports_info* info) {
        if (!info) return false;
        *info = self(p).m_ports;
        return true;
    }
    // segue.params/1
    static uint32_t abiParamsCount(const segue_plugin* p) { return uint32_t(self(p).m_params.size()); }
    static bool abiParamsInfo(const segue_plugin* p, uint32_t index, segue_param_info* info) {
        const Plugin& s = self(p);
        if (!info || index >= s.m_params.size()) return false;
        const ParamSpec& spec = s.m_params[index]->spec;
        std::memset(info, 0, sizeof *info);
        info->id = spec.id;
        info->flags = spec.flags;
        std::strncpy(info->name, spec.name, SEGUE_NAME_SIZE - 1);
        std::strncpy(info->unit, spec.unit, SEGUE_UNIT_SIZE - 1);
        info->min_value = spec.minValue;
        info->max_value = spec.maxValue;
        info->default_value = spec.defaultValue;
        return true;
    }
    static bool abiParamsValue(const segue_plugin* p, uint32_t id, double* value) {
        const Plugin& s = self(p);
        const int index = s.indexOf(id);
        if (index < 0 || !value) return false;
        *value = s.m_params[size_t(index)]->mainValue.load(std::memory_order_relaxed);
        return true;
    }
    static bool abiValueToText(const segue_plugin* p, uint32_t id, double value, char* text, uint32_t size) {
        const Plugin& s = self(p);
        const int index = s.indexOf(id);
        if (index < 0 || !text) return false;
        return valueToText(s.m_params[size_t(index)]->spec, value, text, size);
    }
    static bool abiTextToValue(const segue_plugin* p, uint32_t id, const char* text, double* value) {
        const Plugin& s = self(p);
        const int index = s.indexOf(id);
        if (index < 0) return false;
        return textToValue(s.m_params[size_t(index)]->spec, text, value);
    }
    static void abiParamsFlush(const segue_plugin* p, const segue_input_events* in,
                               const segue_output_events*) {
        Plugin& s = self(p);
        if (!in) return;
        const uint32_t count = in->size(in);
        for (uint32_t i = 0; i < count; ++i) {
            const segue_event_header* e = in->get(in, i);
            if (!e || e->type != SEGUE_EVENT_PARAM_VALUE || e->size < sizeof(segue_event_param_value))
                continue;
            const auto* pv = reinterpret_cast<const segue_event_param_value*>(e);
            const int index = s.indexOf(pv->param_id);
            if (index >= 0) s.setFromMain(size_t(index), pv->value);
        }
    }
    // segue.midi-mappings/1
    static uint32_t abiMappingsCount(const segue_plugin* p) { return uint32_t(self(p).m_mappings.size()); }
    static bool abiMappingsGet(const segue_plugin* p, uint32_t index, segue_midi_mapping* mapping) {
        const Plugin& s = self(p);
        if (!mapping || index >= s.m_mappings.size()) return false;
        *mapping = s.m_mappings[index];
        return true;
    }
    // segue.latency/1, segue.tail/1
    static uint32_t abiLatency(const segue_plugin* p) { return self(p).latencyFrames(); }
    static uint32_t abiTail(const segue_plugin* p) { return self(p).tailFrames(); }
    static uint32_t abiSidechainChannels(const segue_plugin* p) { return self(p).m_sidechainChannels; }

    // segue.state/1: "SGST", format 1, plug-in id, the parameters (id, IEEE-754 bits) in declaration
    // order, then the plug-in's extra bytes. Little-endian.
    static void put32(std::string& out, uint32_t v) {
        for (int i = 0; i < 4; ++i)
            out.push_back(char((v >> (8 * i)) & 0xFF));
    }
    static void put64(std::string& out, uint64_t v) {
        for (int i = 0; i < 8; ++i)
            out.push_back(char((v >> (8 * i)) & 0xFF));
    }
    static bool get32(const std::string& in, size_t& at, uint32_t& v) {
        if (in.size() - at < 4 || at > in.size()) return false;
        v = 0;
        for (int i = 0; i < 4; ++i)
            v |= uint32_t(uint8_t(in[at + size_t(i)])) << (8 * i);
        at += 4;
        return true;
    }
    static bool get64(const std::string& in, size_t& at, uint64_t& v) {
        if (in.size() - at < 8 || at > in.size()) return false;
        v = 0;
        for (int i = 0; i < 8; ++i)
            v |= uint64_t(uint8_t(in[at + size_t(i)])) << (8 * i);
        at += 8;
        return true;
    }
    static bool abiStateSave(const segue_plugin* p, const segue_ostream* stream) {
        const Plugin& s = self(p);
        if (!stream || !stream->write) return false;
        try {
            std::string out = "SGST";
            put32(out, 1);
            const std::string id = s.m_plugin.desc ? s.m_plugin.desc->id : "";
            put32(out, uint32_t(id.size()));
            out += id;
            put32(out, uint32_t(s.m_params.size()));
            for (const auto& slot : s.m_params) {
                const double v = slot->mainValue.load(std::memory_order_relaxed);
                uint64_t bits;
                std::memcpy(&bits, &v, sizeof bits);
                put32(out, slot->spec.id);
                put64(out, bits);
            }
            std::string extra;
            s.saveExtra(extra);
            put32(out, uint32_t(extra.size()));
            out += extra;
            size_t written = 0;
            while (written < out.size()) {
                const int64_t n = stream->write(stream, out.data() + written, out.size() - written);
                if (n <= 0) return false;
                written += size_t(n);
            }
            return true;
        } catch (...) {
            return false;
        }
    }
    static bool abiStateLoad(const segue_plugin* p, const segue_istream* stream) {
        Plugin& s = self(p);
        if (!stream || !stream->read) return false;
        try {
            std::string in;
            char buffer[4096];
            for (;;) {
                const int64_t n = stream->read(stream, buffer, sizeof buffer);
                if (n < 0) return false;
                if (n == 0) break;
                in.append(buffer, size_t(n));
                if (in.size() > (size_t(64) << 20)) return false;
            }
            size_t at = 0;
            uint32_t format = 0, idSize = 0, count = 0, extraSize = 0;
            if (in.compare(0, 4, "SGST") != 0) return false;
            at = 4;
            if (!get32(in, at, format) || format != 1 || !get32(in, at, idSize) || idSize > in.size() - at)
                return false;
            const std::string id = in.substr(at, idSize);
            at += idSize;
            if (!s.m_plugin.desc || id != s.m_plugin.desc->id) return false;
            if (!get32(in, at, count) || count > s.m_params.size()) return false;
            std::vector<std::pair<int, double>> values;
            for (uint32_t i = 0; i < count; ++i) {
                uint32_t pid;
                uint64_t bits;
                if (!get32(in, at, pid) || !get64(in, at, bits)) return false;
                double v;
                std::memcpy(&v, &bits, sizeof v);
                const int index = s.indexOf(pid);
                if (index < 0 || !std::isfinite(v)) return false;
                values.emplace_back(index, v);
            }
            if (!get32(in, at, extraSize) || extraSize != in.size() - at) return false;
            if (!s.loadExtra(in.substr(at))) return false;
            for (const auto& [index, v] : values)
                s.setFromMain(size_t(index), v);
            return true;
        } catch (...) {
            return false;
        }
    }

    static const void* abiGetExtension(const segue_plugin* p, const char* id) {
        static const segue_plugin_audio_ports ports{&Plugin::abiPortsGet};
        static const segue_plugin_params params{&Plugin::abiParamsCount, &Plugin::abiParamsInfo,
                                                &Plugin::abiParamsValue, &Plugin::abiValueToText,
                                                &Plugin::abiTextToValue, &Plugin::abiParamsFlush};
        static const segue_plugin_midi_mappings mappings{&Plugin::abiMappingsCount, &Plugin::abiMappingsGet};
        static const segue_plugin_latency latency{&Plugin::abiLatency};
        static const segue_plugin_tail tail{&Plugin::abiTail};
        static const segue_plugin_state state{&Plugin::abiStateSave, &Plugin::abiStateLoad};
        static const segue_plugin_sidechain sidechain{&Plugin::abiSidechainChannels};
        if (!id) return nullptr;
        if (std::strcmp(id, SEGUE_EXT_AUDIO_PORTS) == 0) return &ports;
        if (std::strcmp(id, SEGUE_EXT_PARAMS) == 0) return &params;
        if (std::strcmp(id, SEGUE_EXT_MIDI_MAPPINGS) == 0)
            return self(p).m_mappings.empty() ? nullptr : &mappings;
        if (std::strcmp(id, SEGUE_EXT_LATENCY) == 0) return &latency;
        if (std::strcmp(id, SEGUE_EXT_TAIL) == 0) return &tail;
        if (std::strcmp(id, SEGUE_EXT_STATE) == 0) return &state;
        if (std::strcmp(id, SEGUE_EXT_SIDECHAIN) == 0)
            return self(p).m_sidechainChannels > 0 ? &sidechain : nullptr;
        return nullptr;
    }

    // Immutable after construction.
    segue_plugin m_plugin{};
    const segue_host* m_host;
    std::vector<std::unique_ptr<ParamSlot>> m_params;
    std::vector<int> m_indexById;
    std::vector<segue_midi_mapping> m_mappings;
    segue_audio_ports_info m_ports{2, 2, 0};
    uint32_t m_sidechainChannels = 0; // setSidechain
    int m_bypassIndex = -1;
    // Set in activate [main].
    double m_sampleRate = 48000.0;
    uint32_t m_maxFrames = 0;
    bool m_active = false;
    // Audio thread.
    const segue_output_events* m_outEvents = nullptr;
    uint64_t m_silentFramesBeforeBlock = 0; // frames of silent input (no event) before this block, exact
    bool m_asleep = false;
    bool m_faulted = false;
    bool m_offline = false; // SEGUE_PROCESS_OFFLINE of the current activation
};

} // namespace segue::sdk
