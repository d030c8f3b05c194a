#pragma once
// "filter": a 2-pole state-variable filter in the topology-preserving (trapezoidal, zero-delay-feedback)
// form described by Zavalishin ("The Art of VA Filter Design") and Simper (Cytomic technical papers).
// Unlike a direct-form biquad, its state stays meaningful when the coefficients change every sample, so
// it stays bounded under audio-rate cutoff modulation.
//
// Parameters: 0 mode (0 lowpass, 1 highpass, 2 bandpass with 0 dB at the centre), 1 cutoff_hz (20 .. 20000,
// clamped to 0.48 x the sample rate), 2 q (0.5 .. 20). Cutoff changes ramp linearly in log-frequency over 10
// ms, q changes ramp over the same time (in 1/q); mode changes switch at once.
//
// Threads: see BuiltinNode.h.

#include "nodes/BuiltinNode.h"
#include "segue/core/dsp/Svf.h"

#include <atomic>
#include <vector>

namespace segue::nodes {

// The filter's inner step lives in segue/core/dsp/Svf.h (shared with the plug-ins); tests drive it with
// arbitrary per-sample coefficients.
using dsp::SvfCoefficients;
using dsp::SvfState;

class FilterNode final : public BuiltinNode {
public:
    enum ParameterId : uint32_t { kMode = 0, kCutoffHz = 1, kQ = 2 };
    enum Mode : int { kLowpass = 0, kHighpass = 1, kBandpass = 2 };
    static constexpr double kSmoothingSeconds = 0.010;
    static constexpr double kMaxCutoffFraction = 0.48; // of the sample rate

    FilterNode() noexcept;
    static const BuiltinParameter* parameters() noexcept;
    static int parameterTableSize() noexcept;

    Result<void> prepare(const NodePrepare& prepare) override;
    void reset() noexcept override;
    const char* typeName() const noexcept override { return "filter"; }
    // Frames for the impulse response to fall 90 dB below its peak at the current cutoff and q.
    int64_t tailFrames() const noexcept override { return m_tailFrames.load(std::memory_order_relaxed); }

private:
    void applyParameter(uint32_t id, double value) noexcept override;
    void processRange(const ProcessContext& context, int channels, int begin, int end) noexcept override;
    bool quiet() const noexcept override;
    int preparedChannels() const noexcept override { return m_channels; }

    double log2Cutoff(double cutoffHz) const noexcept;
    void updateCoefficients() noexcept;
    void updateTail() noexcept;

    // Immutable after prepare.
    int m_channels = 0;
    double m_sampleRate = 48000.0;
    int64_t m_smoothingFrames = 1;
    // Audio thread only (after prepare).
    int m_mode = kLowpass;
    LinearRamp m_log2CutoffHz;
    LinearRamp m_k;
    SvfCoefficients m_coefficients;
    std::vector<SvfState> m_state; // one per channel, sized in prepare
    // Written by the audio thread (and prepare), read by any thread.
    std::atomic<int64_t> m_tailFrames{0};
};

} // namespace segue::nodes
