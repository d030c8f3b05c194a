// PluginNode: a plug-in in the mixer graph, with fault containment. See PluginNode.h.
#include "segue/plugins/PluginNode.h"

#include "segue/core/Threading.h"
#include "segue_plugin/segue_plugin.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace segue::plugins {

const char* toString(FaultReason reason) noexcept {
    switch (reason) {
    case FaultReason::None:
        return "none";
    case FaultReason::NotFinite:
        return "NaN or Inf output";
    case FaultReason::Runaway:
        return "runaway output (above +40 dBFS)";
    case FaultReason::ProcessError:
        return "process() returned an error (or threw)";
    }
    return "?";
}

struct PluginNode::EventSlot {
    union {
        segue_event_header header;
        segue_event_midi midi;
        segue_event_param_value param;
        segue_event_transport transport;
    };
    EventSlot() : header{} {}
};

// The C callbacks of the event lists.
struct PluginNodeAbi {
    static uint32_t size(const segue_input_events* list) {
        return static_cast<const PluginNode*>(list->ctx)->m_eventCount;
    }
    static const segue_event_header* get(const segue_input_events* list, uint32_t index) {
        const auto* node = static_cast<const PluginNode*>(list->ctx);
        return index < node->m_eventCount ? &node->m_events[index].header : nullptr;
    }
    static bool push(const segue_output_events* list, const segue_event_header* event) {
        auto* node = static_cast<PluginNode*>(list->ctx);
        if (!event || event->type != SEGUE_EVENT_MIDI) return false;
        node->m_midiOut.fetch_add(1, std::memory_order_relaxed); // MIDI out is counted (no consumer yet)
        return true;
    }
};

PluginNode::PluginNode(std::unique_ptr<PluginInstance> instance)
    : m_instance(std::move(instance)), m_events(new EventSlot[size_t(kEventCapacity) + 1]) {
    m_instrument = m_instance->info().kind == PluginKind::Instrument;
    for (const MidiMapping& m : m_instance->declaredMidiMappings()) {
        if (m.cc < 0 || m.cc > 127 || !m_instance->findParam(m.paramId)) continue;
        for (int ch = 0; ch < 16; ++ch)
            if (m.channel < 0 || m.channel == ch) m_ccMap[size_t(ch * 128 + m.cc)] = int64_t(m.paramId) + 1;
    }
}

PluginNode::~PluginNode() = default;

Result<std::shared_ptr<PluginNode>> PluginNode::create(const std::string& id) {
    Result<std::unique_ptr<PluginInstance>> instance = PluginRegistry::global().instantiate(id);
    if (!instance) return std::move(instance).error();
    return std::make_shared<PluginNode>(std::move(*instance));
}

Result<void> PluginNode::setParameter(const std::string& name, double value) {
    const ParamDesc* p = m_instance->findParam(name);
    if (!p)
        return makeError(ErrorCode::NotFound,
                         "plug-in '" + m_instance->info().id + "' has no parameter '" + name + "'");
    m_pendingParams.emplace_back(p->id, value);
    return {};
}

Result<void> PluginNode::loadState(const std::string& bytes) {
    return m_instance->loadState(bytes);
}

Result<void> PluginNode::mapCc(int channel, int cc, const std::string& paramName) {
    const ParamDesc* p = m_instance->findParam(paramName);
    if (!p)
        return makeError(ErrorCode::NotFound,
                         "plug-in '" + m_instance->info().id + "' has no parameter '" + paramName + "'");
    if (cc < 0 || cc > 127 || channel < -1 || channel > 15)
        return makeError(ErrorCode::InvalidArgument, "a CC mapping needs cc 0..127 and channel -1..15");
    for (int ch = 0; ch < 16; ++ch)
        if (channel < 0 || channel == ch) m_ccMap[size_t(ch * 128 + cc)] = int64_t(p->id) + 1;
    return {};
}

ParameterInfo PluginNode::parameterInfo(int index) const {
    const auto& params = m_instance->params();
    if (index < 0 || size_t(index) >= params.size()) return {};
    const ParamDesc& p = params[size_t(index)];
    return ParameterInfo{p.id, p.name, p.unit, p.minValue, p.maxValue, p.defaultValue};
}

Result<void> PluginNode::checkChannels(int busChannels) const {
    // Mono and stereo buses take any plug-in (the channel rules in process()); a bigger bus carries a
    // speaker layout whose channels must not be mixed up, so the plug-in must take exactly its channels.
    if (busChannels <= 2) return {};
    const PluginInfo& info = m_instance->info();
    const bool instrument = info.kind == PluginKind::Instrument;
    const int inputs = m_instance->inputChannels(), outputs = m_instance->outputChannels();
    if (outputs == busChannels && (instrument || inputs == busChannels)) return {};
    const std::string takes =
        instrument ? std::to_string(outputs) + " output channels"
                   : std::to_string(inputs) + " input and " + std::to_string(outputs) + " output channels";
    return makeError(ErrorCode::InvalidArgument,
                     "plug-in '" + info.id + "' (" + toString(info.kind) + ") takes " + takes +
                         ", the bus carries " + std::to_string(busChannels) +
                         " (on a bus of more than 2 channels a plug-in must take " +
                         "exactly the bus's channels, declared through segue.audio-ports/1)");
}

Result<void> PluginNode::prepare(const NodePrepare& prepare) {
    SEGUE_ASSERT_THREAD(ThreadRole::Control);
    if (prepare.sampleRate <= 0 || prepare.maxBlockFrames <= 0 || prepare.channels <= 0)
        return makeError(ErrorCode::InvalidArgument,
                         "plugin: prepare needs a positive rate, block size and channel count");
    if (Result<void> fits = checkChannels(prepare.channels); !fits) return fits;
    m_instance->setParams(m_pendingParams);
    m_pendingParams.clear();
    if (Result<void> r =
            m_instance->activate(double(prepare.sampleRate), 1, uint32_t(prepare.maxBlockFrames));
        !r)
        return r;
    m_sampleRate = double(prepare.sampleRate);
    m_maxFrames = prepare.maxBlockFrames;
    m_renderMode = prepare.renderMode;
    m_pluginInputs = m_instance->inputChannels();
    m_pluginOutputs = m_instance->outputChannels();
    m_outputStorage.assign(size_t(m_pluginOutputs) * size_t(m_maxFrames), 0.0f);
    m_outputs.resize(size_t(m_pluginOutputs));
    for (int c = 0; c < m_pluginOutputs; ++c)
        m_outputs[size_t(c)] = m_outputStorage.data() + size_t(c) * size_t(m_maxFrames);
    m_inputs.assign(size_t(std::max(m_pluginInputs, 1)), nullptr);
    m_sidechain.assign(size_t(m_instance->sidechainChannels()), nullptr);
    m_latencyFrames = int(m_instance->latencyFrames());
    m_bypassChannels = prepare.channels;
    m_bypassRing.assign(m_instrument ? 0 : size_t(m_latencyFrames) * size_t(prepare.channels), 0.0f);
    m_bypassPosition = 0;
    m_framesSinceInput = m_latencyFrames;
    m_nextEngineFrame = -1;
    const uint32_t tail = m_instance->tailFrames();
    m_tailFrames = tail == SEGUE_TAIL_INFINITE ? INT64_MAX : int64_t(tail);
    return {};
}

void PluginNode::reset() noexcept {
    if (m_instance->active() && m_instance->plugin()->reset)
        m_instance->plugin()->reset(m_instance->plugin());
}

ProcessStatus PluginNode::fault(const ProcessContext& context, FaultReason reason) noexcept {
    m_faultReason.store(reason, std::memory_order_release);
    m_faulted.store(true, std::memory_order_release);
    if (m_instrument)
        for (int c = 0; c < context.channels; ++c)
            std::fill(context.outputs[c], context.outputs[c] + context.frames, 0.0f);
    // An effect leaves its input in the buffers: bypassed, as if it were a delay of its latency.
    if (!m_instrument) (void)bypass(context);
    return ProcessStatus::Faulted;
}

void PluginNode::catchUpSilence(const ProcessContext& context) noexcept {
    const int64_t gap = m_nextEngineFrame < 0 ? 0 : context.engineFrame - m_nextEngineFrame;
    m_nextEngineFrame = context.engineFrame + context.frames;
    if (gap <= 0) return;
    const int64_t length = m_latencyFrames;
    for (int c = 0; c < m_bypassChannels; ++c) {
        float* ring = m_bypassRing.data() + size_t(c) * size_t(length);
        for (int64_t i = 0; i < std::min(gap, length); ++i)
            ring[(m_bypassPosition + i) % length] = 0.0f;
    }
    m_bypassPosition = (m_bypassPosition + gap) % length;
    m_framesSinceInput += gap;
}

void PluginNode::recordInput(const ProcessContext& context) noexcept {
    if (m_bypassRing.empty()) return;
    catchUpSilence(context);
    const int64_t length = m_latencyFrames;
    const int channels = std::min(context.channels, m_bypassChannels);
    for (int c = 0; c < channels; ++c) {
        float* ring = m_bypassRing.data() + size_t(c) * size_t(length);
        const float* x = context.inputs[c];
        for (int i = 0; i < context.frames; ++i)
            ring[(m_bypassPosition + i) % length] = x[i];
    }
    m_bypassPosition = (m_bypassPosition + context.frames) % length;
    m_framesSinceInput = context.inputSilent ? m_framesSinceInput + context.frames : 0;
}

ProcessStatus PluginNode::bypass(const ProcessContext& context) noexcept {
    if (m_bypassRing.empty()) return context.inputSilent ? ProcessStatus::Sleep : ProcessStatus::Continue;
    catchUpSilence(context);
    if (context.inputSilent && m_framesSinceInput >= m_latencyFrames) return ProcessStatus::Sleep;
    const int64_t length = m_latencyFrames;
    const int channels = std::min(context.channels, m_bypassChannels);
    for (int c = 0; c < channels; ++c) {
        float* ring = m_bypassRing.data() + size_t(c) * size_t(length);
        const float* x = context.inputs[c];
        float* y = context.outputs[c];
        for (int i = 0; i < context.frames; ++i) {
            float& cell = ring[(m_bypassPosition + i) % length];
            const float in = context.inputSilent ? 0.0f : x[i];
            y[i] = cell;
            cell = in;
        }
    }
    m_bypassPosition = (m_bypassPosition + context.frames) % length;
    m_framesSinceInput = context.inputSilent ? m_framesSinceInput + context.frames : 0;
    return ProcessStatus::Continue;
}

ProcessStatus PluginNode::process(const ProcessContext& context) noexcept {
    const int frames = context.frames;
    if (m_faulted.load(std::memory_order_relaxed) || !m_instance->active() || frames > m_maxFrames) {
        if (m_instrument) {
            for (int c = 0; c < context.channels; ++c)
                std::fill(context.outputs[c], context.outputs[c] + frames, 0.0f);
            return ProcessStatus::Sleep;
        }
        return bypass(context);
    }

    // Events: the transport first, then the engine's events in their order, mapped CCs as parameters.
    m_eventCount = 0;
    {
        segue_event_transport& t = m_events[m_eventCount++].transport;
        t = segue_event_transport{};
        t.header = segue_event_header{uint32_t(sizeof t), 0, SEGUE_EVENT_TRANSPORT, 0};
        t.flags = SEGUE_TRANSPORT_PLAYING;
        t.tempo_bpm = m_tempoBpm;
        // From the frame clock, never accumulated. 4/4.
        t.song_position_beats = double(context.engineFrame) * m_tempoBpm / (60.0 * m_sampleRate);
        t.bar_index = int64_t(std::floor(t.song_position_beats / 4.0));
        t.bar_start_beats = double(t.bar_index) * 4.0;
        t.time_signature_numerator = 4;
        t.time_signature_denominator = 4;
    }
    const int64_t learn = m_learnParam.load(std::memory_order_acquire);
    for (int i = 0; i < context.eventCount; ++i) {
        if (m_eventCount >= uint32_t(kEventCapacity) + 1) {
            m_droppedEvents.fetch_add(context.eventCount - i, std::memory_order_relaxed);
            break;
        }
        const NodeEvent& e = context.events[i];
        const uint32_t frame = uint32_t(std::clamp(e.frameOffset, 0, frames - 1));
        EventSlot& slot = m_events[m_eventCount];
        if (e.type == NodeEventType::Parameter) {
            slot.param = segue_event_param_value{};
            slot.param.header =
                segue_event_header{uint32_t(sizeof slot.param), frame, SEGUE_EVENT_PARAM_VALUE, 0};
            slot.param.param_id = e.parameterId;
            slot.param.value = e.value;
            ++m_eventCount;
            continue;
        }
        const uint8_t status = e.midi[0];
        if ((status & 0xF0) == 0xB0 && e.midi[1] < 120) {
            const size_t key = size_t((status & 0x0F) * 128 + (e.midi[1] & 0x7F));
            if (learn >= 0) {
                int64_t expected = learn;
                if (m_learnParam.compare_exchange_strong(expected, -1, std::memory_order_acq_rel))
                    for (int ch = 0; ch < 16; ++ch)
                        m_ccMap[size_t(ch * 128 + (e.midi[1] & 0x7F))] = learn + 1;
            }
            if (const int64_t mapped = m_ccMap[key]; mapped > 0) {
                const ParamDesc* p = m_instance->findParam(uint32_t(mapped - 1));
                if (p) {
                    double value =
                        p->minValue + (double(e.midi[2] & 0x7F) / 127.0) * (p->maxValue - p->minValue);
                    if (p->stepped()) value = std::round(value);
                    slot.param = segue_event_param_value{};
                    slot.param.header =
                        segue_event_header{uint32_t(sizeof slot.param), frame, SEGUE_EVENT_PARAM_VALUE, 0};
                    slot.param.param_id = p->id;
                    slot.param.value = value;
                    ++m_eventCount;
                    continue;
                }
            }
        }
        slot.midi = segue_event_midi{};
        slot.midi.header = segue_event_header{uint32_t(sizeof slot.midi), frame, SEGUE_EVENT_MIDI, 0};
        std::memcpy(slot.midi.data, e.midi, 3);
        ++m_eventCount;
    }

    for (int c = 0; c < m_pluginInputs; ++c)
        m_inputs[size_t(c)] = context.inputs[std::min(c, context.channels - 1)];
    const segue_input_events in{this, &PluginNodeAbi::size, &PluginNodeAbi::get};
    const segue_output_events out{this, &PluginNodeAbi::push};
    segue_process p{};
    p.steady_frame = context.engineFrame;
    p.frames_count = uint32_t(frames);
    p.flags = (context.inputSilent ? SEGUE_PROCESS_INPUT_SILENT : 0u) |
              (m_renderMode == RenderMode::Offline ? SEGUE_PROCESS_OFFLINE : 0u);
    p.input_channels = uint32_t(m_pluginInputs);
    p.inputs = m_pluginInputs > 0 ? m_inputs.data() : nullptr;
    p.output_channels = uint32_t(m_pluginOutputs);
    p.outputs = m_outputs.data();
    p.in_events = &in;
    p.out_events = &out;
    if (context.sidechain != nullptr && !m_sidechain.empty()) {
        // ABI 1.1: the engine's sidechain channel c feeds the plug-in's c (a mono bus feeds every one).
        for (size_t c = 0; c < m_sidechain.size(); ++c)
            m_sidechain[c] = context.sidechain[std::min<int>(int(c), context.channels - 1)];
        p.flags |= SEGUE_PROCESS_SIDECHAIN | (context.sidechainSilent ? SEGUE_PROCESS_SIDECHAIN_SILENT : 0u);
        p.sidechain_channels = uint32_t(m_sidechain.size());
        p.sidechain = m_sidechain.data();
    }
    const segue_plugin* plugin = m_instance->plugin();
    const segue_process_status status = plugin->process(plugin, &p);
    if (status != SEGUE_PROCESS_CONTINUE && status != SEGUE_PROCESS_SLEEP)
        return fault(context, FaultReason::ProcessError);

    // The check: every sample finite and at most +40 dBFS (the comparison is false for NaN).
    for (int c = 0; c < m_pluginOutputs; ++c) {
        const float* y = m_outputs[size_t(c)];
        for (int i = 0; i < frames; ++i) {
            if (!(std::fabs(y[i]) <= kRunawayLinear))
                return fault(context, std::isfinite(y[i]) ? FaultReason::Runaway : FaultReason::NotFinite);
        }
    }
    recordInput(context); // before the output overwrites the bus's input in place
    // Channels: the plug-in's channel c feeds the bus's channel c; a mono plug-in feeds every channel,
    // and a mono bus takes the mean of a stereo plug-in's first two.
    if (context.channels == 1 && m_pluginOutputs >= 2) {
        const float* l = m_outputs[0];
        const float* r = m_outputs[1];
        for (int i = 0; i < frames; ++i)
            context.outputs[0][i] = 0.5f * (l[i] + r[i]);
    } else {
        for (int c = 0; c < context.channels; ++c) {
            const float* y = m_outputs[size_t(std::min(c, m_pluginOutputs - 1))];
            std::copy(y, y + frames, context.outputs[c]);
        }
    }
    return status == SEGUE_PROCESS_SLEEP ? ProcessStatus::Sleep : ProcessStatus::Continue;
}

} // namespace segue::plugins
