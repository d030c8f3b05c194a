#include "nodes/DelayNode.h"

#include <algorithm>
#include <cmath>
#include <iterator>

namespace segue::nodes {

namespace {
const BuiltinParameter kDelayParameters[] = {
    {ParameterInfo{.id = DelayNode::kTimeSeconds,
                   .name = "time_s",
                   .unit = "s",
                   .minValue = 0.001,
                   .maxValue = DelayNode::kMaxTimeSeconds,
                   .defaultValue = 0.25},
     false},
    {ParameterInfo{.id = DelayNode::kFeedback,
                   .name = "feedback",
                   .unit = "",
                   .minValue = 0.0,
                   .maxValue = 0.95,
                   .defaultValue = 0.3},
     false},
    {ParameterInfo{.id = DelayNode::kMix,
                   .name = "mix",
                   .unit = "",
                   .minValue = 0.0,
                   .maxValue = 1.0,
                   .defaultValue = 0.5},
     false},
};
} // namespace

DelayNode::DelayNode() noexcept : BuiltinNode(kDelayParameters, parameterTableSize()) {}

const BuiltinParameter* DelayNode::parameters() noexcept {
    return kDelayParameters;
}
int DelayNode::parameterTableSize() noexcept {
    return int(std::size(kDelayParameters));
}

int64_t DelayNode::tailFramesFor(int64_t delayFrames, double feedback) noexcept {
    if (feedback <= 0.0) return delayFrames;
    const int64_t repeats = int64_t(std::ceil(-4.5 / std::log10(feedback)));
    return delayFrames * (repeats + 1);
}

int64_t DelayNode::delayFramesFor(double timeSeconds) const noexcept {
    return std::clamp<int64_t>(std::llround(timeSeconds * m_sampleRate), 1, m_maxDelayFrames);
}

Result<void> DelayNode::prepare(const NodePrepare& prepare) {
    if (prepare.sampleRate <= 0 || prepare.channels <= 0)
        return makeError(ErrorCode::InvalidArgument,
                         "delay: prepare needs a positive sample rate and channel count");
    m_channels = prepare.channels;
    m_sampleRate = double(prepare.sampleRate);
    m_maxDelayFrames = std::max<int64_t>(1, std::llround(kMaxTimeSeconds * m_sampleRate));
    m_lineFrames = m_maxDelayFrames + 1;
    m_crossfadeFrames = std::max<int64_t>(1, std::llround(kCrossfadeSeconds * m_sampleRate));
    m_rampFrames = std::max<int64_t>(1, std::llround(kRampSeconds * m_sampleRate));
    m_lines.assign(size_t(m_channels), std::vector<float>(size_t(m_lineFrames), 0.0f));
    m_writeIndex = 0;
    m_tapFrames = delayFramesFor(m_initialValues[kTimeSeconds]);
    m_nextTapFrames = -1;
    m_pendingTapFrames = -1;
    m_crossfadePosition = 0;
    m_silentWrites = m_lineFrames;
    m_feedback.jump(m_initialValues[kFeedback]);
    m_mix.jump(m_initialValues[kMix]);
    updateTail();
    return {};
}

void DelayNode::reset() noexcept {
    for (std::vector<float>& line : m_lines)
        std::fill(line.begin(), line.end(), 0.0f);
    m_writeIndex = 0;
    if (m_pendingTapFrames >= 0)
        m_tapFrames = m_pendingTapFrames;
    else if (m_nextTapFrames >= 0)
        m_tapFrames = m_nextTapFrames;
    m_nextTapFrames = -1;
    m_pendingTapFrames = -1;
    m_crossfadePosition = 0;
    m_silentWrites = m_lineFrames;
    m_feedback.jump(m_feedback.target);
    m_mix.jump(m_mix.target);
    updateTail();
}

void DelayNode::updateTail() noexcept {
    int64_t frames = m_tapFrames;
    frames = std::max(frames, m_nextTapFrames);
    frames = std::max(frames, m_pendingTapFrames);
    m_tailFrames.store(tailFramesFor(frames, std::max(m_feedback.target, m_feedback.current)),
                       std::memory_order_relaxed);
}

void DelayNode::startCrossfade(int64_t toFrames) noexcept {
    if (m_nextTapFrames >= 0) { // busy: the newest request waits for the running crossfade
        m_pendingTapFrames = toFrames;
        return;
    }
    if (toFrames == m_tapFrames) return;
    m_nextTapFrames = toFrames;
    m_crossfadePosition = 0;
}

void DelayNode::applyParameter(uint32_t id, double value) noexcept {
    switch (id) {
    case kTimeSeconds:
        startCrossfade(delayFramesFor(value));
        break;
    case kFeedback:
        m_feedback.rampTo(value, m_rampFrames);
        break;
    case kMix:
        m_mix.rampTo(value, m_rampFrames);
        break;
    default:
        break;
    }
    updateTail();
}

bool DelayNode::quiet() const noexcept {
    return m_silentWrites >= m_lineFrames && m_nextTapFrames < 0 && m_feedback.settled() && m_mix.settled();
}

void DelayNode::processRange(const ProcessContext& context, int channels, int begin, int end) noexcept {
    for (int i = begin; i < end; ++i) {
        const double feedback = m_feedback.next();
        const double mix = m_mix.next();
        const int64_t readA = (m_writeIndex - m_tapFrames + m_lineFrames) % m_lineFrames;
        int64_t readB = -1;
        double fade = 0.0;
        if (m_nextTapFrames >= 0) {
            readB = (m_writeIndex - m_nextTapFrames + m_lineFrames) % m_lineFrames;
            ++m_crossfadePosition;
            fade = double(m_crossfadePosition) / double(m_crossfadeFrames);
        }
        bool silent = true;
        for (int c = 0; c < channels; ++c) {
            float* line = m_lines[size_t(c)].data();
            double delayed = double(line[readA]);
            if (readB >= 0) delayed += (double(line[readB]) - delayed) * fade;
            const double dry = double(context.inputs[c][i]);
            const float written = float(flushTiny(dry + feedback * delayed));
            line[m_writeIndex] = written;
            silent = silent && written == 0.0f;
            context.outputs[c][i] = float((1.0 - mix) * dry + mix * delayed);
        }
        m_silentWrites = silent ? std::min(m_silentWrites + 1, m_lineFrames) : 0;
        m_writeIndex = m_writeIndex + 1 == m_lineFrames ? 0 : m_writeIndex + 1;
        if (m_nextTapFrames >= 0 && m_crossfadePosition >= m_crossfadeFrames) {
            m_tapFrames = m_nextTapFrames;
            m_nextTapFrames = -1;
            if (m_pendingTapFrames >= 0) {
                const int64_t pending = m_pendingTapFrames;
                m_pendingTapFrames = -1;
                startCrossfade(pending);
            }
            updateTail();
        }
    }
}

} // namespace segue::nodes
