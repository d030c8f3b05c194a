#pragma once
// "delay": a feedback delay. Parameters: 0 time_s (0.001 .. 2 s, rounded to whole frames), 1 feedback
// (0 .. 0.95), 2 mix (0 .. 1; output = (1 - mix) x dry + mix x delayed).
//
// The delay line holds 2 s at the prepared rate and is allocated in prepare(). A time change crossfades
// from the old tap to the new one over 20 ms (a change arriving during a crossfade starts when it ends);
// feedback and mix ramp linearly over 10 ms.
//
// Threads: see BuiltinNode.h.

#include "nodes/BuiltinNode.h"

#include <atomic>
#include <vector>

namespace segue::nodes {

class DelayNode final : public BuiltinNode {
public:
    enum ParameterId : uint32_t { kTimeSeconds = 0, kFeedback = 1, kMix = 2 };
    static constexpr double kMaxTimeSeconds = 2.0;
    static constexpr double kCrossfadeSeconds = 0.020;
    static constexpr double kRampSeconds = 0.010;

    DelayNode() noexcept;
    static const BuiltinParameter* parameters() noexcept;
    static int parameterTableSize() noexcept;

    Result<void> prepare(const NodePrepare& prepare) override;
    void reset() noexcept override;
    const char* typeName() const noexcept override { return "delay"; }
    // Frames until the repeats have decayed by 90 dB below the first one (feedback^n <= 10^-4.5).
    int64_t tailFrames() const noexcept override { return m_tailFrames.load(std::memory_order_relaxed); }

    // [any] The tail of a delay of `delayFrames` with `feedback`, as tailFrames() reports it.
    static int64_t tailFramesFor(int64_t delayFrames, double feedback) noexcept;

private:
    void applyParameter(uint32_t id, double value) noexcept override;
    void processRange(const ProcessContext& context, int channels, int begin, int end) noexcept override;
    bool quiet() const noexcept override;
    int preparedChannels() const noexcept override { return m_channels; }

    int64_t delayFramesFor(double timeSeconds) const noexcept;
    void startCrossfade(int64_t toFrames) noexcept;
    void updateTail() noexcept;

    // Immutable after prepare.
    int m_channels = 0;
    double m_sampleRate = 48000.0;
    int64_t m_lineFrames = 1; // ring length: max delay + 1
    int64_t m_maxDelayFrames = 1;
    int64_t m_crossfadeFrames = 1;
    int64_t m_rampFrames = 1;
    // Audio thread only (after prepare).
    std::vector<std::vector<float>> m_lines; // one ring per channel, allocated in prepare
    int64_t m_writeIndex = 0;
    int64_t m_tapFrames = 1;         // current delay
    int64_t m_nextTapFrames = -1;    // crossfade target, -1 = none
    int64_t m_pendingTapFrames = -1; // arrived during a crossfade
    int64_t m_crossfadePosition = 0;
    int64_t m_silentWrites = 0; // consecutive frames that wrote 0 to every line
    LinearRamp m_feedback;
    LinearRamp m_mix;
    // Written by the audio thread (and prepare), read by any thread.
    std::atomic<int64_t> m_tailFrames{0};
};

} // namespace segue::nodes
