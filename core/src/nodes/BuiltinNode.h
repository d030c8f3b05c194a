#pragma once
// BuiltinNode: the shared frame of Segue's built-in effect nodes ("gain", "filter", "delay").
//
// Aims:
//   - Parameters are described by a static table (name, unit, range, default, integer or not), so that
//     createBuiltinNode and the scene parser validate names and ranges in one place.
//   - process() splits the block at the frame offsets of parameter events and hands the pieces to
//     processRange(); every node keeps per-sample state only, so the output never depends on how the
//     host splits blocks.
//
// Threads: setInitialParameter and prepare are [control] (before the node enters a plan); process,
// reset and the protected hooks are [audio]; parameterCount/parameterInfo/tailFrames are [any].

#include "segue/core/Node.h"
#include "segue/core/dsp/Svf.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::nodes {

struct BuiltinParameter {
    ParameterInfo info;
    bool integer = false; // the value must be a whole number (a mode switch)
};

// A linear ramp: deterministic per sample, reaches its target exactly after `frames` samples.
struct LinearRamp {
    double current = 0.0;
    double target = 0.0;
    double step = 0.0;
    int64_t remaining = 0;

    void jump(double value) noexcept {
        current = target = value;
        step = 0.0;
        remaining = 0;
    }
    void rampTo(double value, int64_t frames) noexcept {
        if (frames <= 0 || value == current) {
            jump(value);
            return;
        }
        target = value;
        step = (value - current) / double(frames);
        remaining = frames;
    }
    // The value of the next sample.
    double next() noexcept {
        if (remaining > 0) {
            --remaining;
            current = remaining == 0 ? target : current + step;
        }
        return current;
    }
    bool settled() const noexcept { return remaining == 0; }
};

// Below -300 dB recursive state is set to exactly 0 (segue/core/dsp/Svf.h).
using dsp::flushTiny;
using dsp::kStateFloor;

class BuiltinNode : public Node {
public:
    BuiltinNode(const BuiltinParameter* parameters, int count) noexcept;

    // [control] Before prepare: sets a parameter's starting value (clamped to its range, no smoothing).
    // Returns false for an unknown id.
    bool setInitialParameter(uint32_t id, double value);
    // [control] The starting value set above (or the default).
    double initialParameter(uint32_t id) const;

    // Splits the block at parameter events; final so every built-in node gets the same sample-accurate
    // behaviour.
    ProcessStatus process(const ProcessContext& context) noexcept final;

    int parameterCount() const noexcept override { return m_parameterCount; }
    ParameterInfo parameterInfo(int index) const override;

    // [any] The table of this node's parameters.
    const BuiltinParameter* parameterTable() const noexcept { return m_parameters; }

protected:
    // [audio] A parameter event, already clamped to the parameter's range; smooth it from here on.
    virtual void applyParameter(uint32_t id, double value) noexcept = 0;
    // [audio] Processes frames [begin, end) of the block; channels is min(context, prepared).
    virtual void processRange(const ProcessContext& context, int channels, int begin, int end) noexcept = 0;
    // [audio] True when the state is exactly zero and nothing is ramping: silent input gives silent output
    // from here on.
    virtual bool quiet() const noexcept = 0;
    // [audio] Prepared channel count.
    virtual int preparedChannels() const noexcept = 0;

    double clampParameter(uint32_t id, double value) const noexcept;
    // Immutable after construction.
    const BuiltinParameter* m_parameters;
    int m_parameterCount;
    // [control] before prepare; read by prepare.
    std::vector<double> m_initialValues;
};

} // namespace segue::nodes
