#include "nodes/FilterNode.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numbers>

namespace segue::nodes {

namespace {
const BuiltinParameter kFilterParameters[] = {
    {ParameterInfo{.id = FilterNode::kMode,
                   .name = "mode",
                   .unit = "",
                   .minValue = 0.0,
                   .maxValue = 2.0,
                   .defaultValue = 0.0},
     true},
    {ParameterInfo{.id = FilterNode::kCutoffHz,
                   .name = "cutoff_hz",
                   .unit = "Hz",
                   .minValue = 20.0,
                   .maxValue = 20000.0,
                   .defaultValue = 1000.0},
     false},
    {ParameterInfo{.id = FilterNode::kQ,
                   .name = "q",
                   .unit = "",
                   .minValue = 0.5,
                   .maxValue = 20.0,
                   .defaultValue = 0.7071067811865476},
     false},
};
} // namespace

FilterNode::FilterNode() noexcept : BuiltinNode(kFilterParameters, parameterTableSize()) {}

const BuiltinParameter* FilterNode::parameters() noexcept {
    return kFilterParameters;
}
int FilterNode::parameterTableSize() noexcept {
    return int(std::size(kFilterParameters));
}

double FilterNode::log2Cutoff(double cutoffHz) const noexcept {
    return std::log2(std::min(cutoffHz, kMaxCutoffFraction * m_sampleRate));
}

Result<void> FilterNode::prepare(const NodePrepare& prepare) {
    if (prepare.sampleRate <= 0 || prepare.channels <= 0)
        return makeError(ErrorCode::InvalidArgument,
                         "filter: prepare needs a positive sample rate and channel count");
    m_channels = prepare.channels;
    m_sampleRate = double(prepare.sampleRate);
    m_smoothingFrames = std::max<int64_t>(1, std::llround(kSmoothingSeconds * m_sampleRate));
    m_state.assign(size_t(m_channels), SvfState{});
    m_mode = int(m_initialValues[kMode]);
    m_log2CutoffHz.jump(log2Cutoff(m_initialValues[kCutoffHz]));
    m_k.jump(1.0 / m_initialValues[kQ]);
    updateCoefficients();
    updateTail();
    return {};
}

void FilterNode::reset() noexcept {
    for (SvfState& s : m_state)
        s = SvfState{};
    m_log2CutoffHz.jump(m_log2CutoffHz.target);
    m_k.jump(m_k.target);
    updateCoefficients();
}

void FilterNode::updateCoefficients() noexcept {
    const double cutoffHz = std::exp2(m_log2CutoffHz.current);
    const double g = std::tan(std::numbers::pi * cutoffHz / m_sampleRate);
    m_coefficients = SvfCoefficients::make(g, m_k.current);
}

void FilterNode::updateTail() noexcept {
    // A 2-pole section with q >= 0.5 decays with time constant 2q / (2 pi fc). The envelope starts above
    // the response's peak (and near q 0.5 carries a factor t), so count 120 dB of envelope decay for 90 dB
    // below the peak: ln(10^6) time constants.
    const double cutoffHz = std::exp2(m_log2CutoffHz.target);
    const double q = 1.0 / m_k.target;
    const double seconds = std::log(1e6) * 2.0 * q / (2.0 * std::numbers::pi * cutoffHz);
    m_tailFrames.store(int64_t(std::ceil(seconds * m_sampleRate)) + 1, std::memory_order_relaxed);
}

void FilterNode::applyParameter(uint32_t id, double value) noexcept {
    switch (id) {
    case kMode:
        m_mode = int(value);
        break;
    case kCutoffHz:
        m_log2CutoffHz.rampTo(log2Cutoff(value), m_smoothingFrames);
        updateTail();
        break;
    case kQ:
        m_k.rampTo(1.0 / value, m_smoothingFrames);
        updateTail();
        break;
    default:
        break;
    }
}

bool FilterNode::quiet() const noexcept {
    if (!m_log2CutoffHz.settled() || !m_k.settled()) return false;
    for (const SvfState& s : m_state)
        if (!s.zero()) return false;
    return true;
}

void FilterNode::processRange(const ProcessContext& context, int channels, int begin, int end) noexcept {
    for (int i = begin; i < end; ++i) {
        if (!m_log2CutoffHz.settled() || !m_k.settled()) {
            m_log2CutoffHz.next();
            m_k.next();
            updateCoefficients();
        }
        for (int c = 0; c < channels; ++c) {
            const SvfState::Outputs y = m_state[size_t(c)].step(m_coefficients, double(context.inputs[c][i]));
            const double out =
                m_mode == kLowpass ? y.low : (m_mode == kHighpass ? y.high : m_coefficients.k * y.band);
            context.outputs[c][i] = float(out);
        }
    }
}

} // namespace segue::nodes
