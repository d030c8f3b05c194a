#include "nodes/BuiltinNode.h"

#include <algorithm>
#include <cmath>

namespace segue::nodes {

BuiltinNode::BuiltinNode(const BuiltinParameter* parameters, int count) noexcept
    : m_parameters(parameters), m_parameterCount(count) {
    m_initialValues.reserve(size_t(count));
    for (int i = 0; i < count; ++i)
        m_initialValues.push_back(parameters[i].info.defaultValue);
}

bool BuiltinNode::setInitialParameter(uint32_t id, double value) {
    if (id >= uint32_t(m_parameterCount)) return false;
    m_initialValues[id] = clampParameter(id, value);
    return true;
}

double BuiltinNode::initialParameter(uint32_t id) const {
    return id < uint32_t(m_parameterCount) ? m_initialValues[id] : 0.0;
}

ParameterInfo BuiltinNode::parameterInfo(int index) const {
    if (index < 0 || index >= m_parameterCount) return {};
    return m_parameters[index].info;
}

double BuiltinNode::clampParameter(uint32_t id, double value) const noexcept {
    const BuiltinParameter& p = m_parameters[id];
    if (!std::isfinite(value)) return p.info.defaultValue;
    value = std::clamp(value, p.info.minValue, p.info.maxValue);
    if (p.integer) value = std::round(value);
    return value;
}

ProcessStatus BuiltinNode::process(const ProcessContext& context) noexcept {
    const int frames = context.frames;
    const int channels = std::min(context.channels, preparedChannels());
    // Channels beyond the prepared count pass through untouched.
    for (int c = channels; c < context.channels; ++c) {
        if (context.outputs[c] != context.inputs[c])
            std::copy(context.inputs[c], context.inputs[c] + frames, context.outputs[c]);
    }

    int eventIndex = 0;
    int position = 0;
    while (position < frames) {
        while (eventIndex < context.eventCount && context.events[eventIndex].frameOffset <= position) {
            const NodeEvent& event = context.events[eventIndex++];
            if (event.type == NodeEventType::Parameter && event.parameterId < uint32_t(m_parameterCount) &&
                std::isfinite(event.value))
                applyParameter(event.parameterId, clampParameter(event.parameterId, event.value));
        }
        int end = frames;
        if (eventIndex < context.eventCount)
            end = std::clamp(context.events[eventIndex].frameOffset, position + 1, frames);
        processRange(context, channels, position, end);
        position = end;
    }
    // Events past the end of the block (a host error) still take effect, at the block's end.
    for (; eventIndex < context.eventCount; ++eventIndex) {
        const NodeEvent& event = context.events[eventIndex];
        if (event.type == NodeEventType::Parameter && event.parameterId < uint32_t(m_parameterCount) &&
            std::isfinite(event.value))
            applyParameter(event.parameterId, clampParameter(event.parameterId, event.value));
    }
    return (context.inputSilent && quiet()) ? ProcessStatus::Sleep : ProcessStatus::Continue;
}

} // namespace segue::nodes
