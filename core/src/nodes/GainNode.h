#pragma once
// "gain": a smoothed gain stage. Parameter 0, gain_db (-144 .. +24 dB; -144 is silence). Changes ramp
// linearly (in linear gain) over 5 ms from the sample they arrive at.
//
// Threads: see BuiltinNode.h.

#include "nodes/BuiltinNode.h"

namespace segue::nodes {

class GainNode final : public BuiltinNode {
public:
    enum ParameterId : uint32_t { kGainDb = 0 };
    static constexpr double kRampSeconds = 0.005;

    GainNode() noexcept;
    static const BuiltinParameter* parameters() noexcept;
    static int parameterTableSize() noexcept;

    Result<void> prepare(const NodePrepare& prepare) override;
    void reset() noexcept override;
    const char* typeName() const noexcept override { return "gain"; }

    // [any] The linear gain of a gain_db value (exactly 0 at -144 dB).
    static double gainLinear(double gainDb) noexcept;

private:
    void applyParameter(uint32_t id, double value) noexcept override;
    void processRange(const ProcessContext& context, int channels, int begin, int end) noexcept override;
    bool quiet() const noexcept override { return m_gain.settled(); }
    int preparedChannels() const noexcept override { return m_channels; }

    // Immutable after prepare.
    int m_channels = 0;
    int64_t m_rampFrames = 1;
    // Audio thread only (after prepare).
    LinearRamp m_gain;
};

} // namespace segue::nodes
