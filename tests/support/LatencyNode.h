#pragma once
// A test node with latency: a pure delay of `frames` that reports latencyFrames() == frames, like a
// lookahead limiter or a linear-phase filter whose output is late by exactly its declared latency.

#include "segue/core/Node.h"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace segue::test {

class LatencyNode final : public Node {
public:
    explicit LatencyNode(int frames) : m_frames(frames) {}
    Result<void> prepare(const NodePrepare& prepare) override {
        m_channels = prepare.channels;
        m_ring.assign(size_t(std::max(m_frames, 1)) * size_t(m_channels), 0.0f);
        m_position = 0;
        return {};
    }
    ProcessStatus process(const ProcessContext& context) noexcept override {
        if (m_frames == 0) return ProcessStatus::Continue;
        for (int k = 0; k < context.frames; ++k) {
            for (int c = 0; c < context.channels; ++c) {
                float& slot = m_ring[size_t(m_position) * size_t(m_channels) + size_t(c)];
                const float in = context.inputs[c][k];
                context.outputs[c][k] = slot;
                slot = in;
            }
            m_position = (m_position + 1) % m_frames;
        }
        return ProcessStatus::Continue;
    }
    void reset() noexcept override { std::fill(m_ring.begin(), m_ring.end(), 0.0f); }
    const char* typeName() const noexcept override { return "test-latency"; }
    int latencyFrames() const noexcept override { return m_frames; }

private:
    int m_frames;
    int m_channels = 2;
    std::vector<float> m_ring; // interleaved, m_frames frames
    int m_position = 0;
};

} // namespace segue::test
