#include "nodes/GainNode.h"

#include "segue/core/Types.h"

#include <cmath>

namespace segue::nodes {

namespace {
const BuiltinParameter kGainParameters[] = {
    {ParameterInfo{.id = GainNode::kGainDb,
                   .name = "gain_db",
                   .unit = "dB",
                   .minValue = -144.0,
                   .maxValue = 24.0,
                   .defaultValue = 0.0},
     false},
};
} // namespace

GainNode::GainNode() noexcept : BuiltinNode(kGainParameters, parameterTableSize()) {}

const BuiltinParameter* GainNode::parameters() noexcept {
    return kGainParameters;
}
int GainNode::parameterTableSize() noexcept {
    return int(std::size(kGainParameters));
}

double GainNode::gainLinear(double gainDb) noexcept {
    return gainDb <= -144.0 ? 0.0 : dbToLinear(gainDb);
}

Result<void> GainNode::prepare(const NodePrepare& prepare) {
    if (prepare.sampleRate <= 0 || prepare.channels <= 0)
        return makeError(ErrorCode::InvalidArgument,
                         "gain: prepare needs a positive sample rate and channel count");
    m_channels = prepare.channels;
    m_rampFrames = std::max<int64_t>(1, std::llround(kRampSeconds * prepare.sampleRate));
    m_gain.jump(gainLinear(m_initialValues[kGainDb]));
    return {};
}

void GainNode::reset() noexcept {
    m_gain.jump(m_gain.target);
}

void GainNode::applyParameter(uint32_t id, double value) noexcept {
    if (id == kGainDb) m_gain.rampTo(gainLinear(value), m_rampFrames);
}

void GainNode::processRange(const ProcessContext& context, int channels, int begin, int end) noexcept {
    for (int i = begin; i < end; ++i) {
        const double gain = m_gain.next();
        for (int c = 0; c < channels; ++c)
            context.outputs[c][i] = float(double(context.inputs[c][i]) * gain);
    }
}

} // namespace segue::nodes
