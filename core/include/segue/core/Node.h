#pragma once
// Node: the unit of processing inside a bus's insert chain (effects now; instruments and MIDI-driven
// "transformers" through the plug-in host later). A node receives planar float audio and one time-sorted
// list of events (MIDI 1.0 and parameter changes) with frame offsets inside the block.
//
// Ownership: nodes are created on the control thread, prepared there (allocation allowed), then shared by
// the render plans that contain them. Once a plan holding a node is published, process() and reset() run
// on the audio thread only; the node is destroyed on the control thread when the last plan holding it is
// retired.

#include "segue/core/Error.h"
#include "segue/core/Types.h"

#include <cstdint>
#include <string>

namespace segue {

enum class NodeEventType : uint8_t { Midi, Parameter };

struct NodeEvent {
    int32_t frameOffset = 0; // inside the block, 0 <= frameOffset < frames
    NodeEventType type = NodeEventType::Parameter;
    uint8_t midi[3] = {0, 0, 0}; // status, data1, data2 (type == Midi)
    uint32_t parameterId = 0;    // type == Parameter
    double value = 0.0;          // plain (not normalised) parameter value
};

struct NodePrepare {
    int sampleRate = 48000;
    int maxBlockFrames = 512;
    int channels = 2;
    // Offline: the engine renders faster than real time (to a file) and is not on a real-time thread,
    // so a node may do work inside process() that would otherwise wait for another thread (a plug-in's
    // worker runs synchronously): the render is then the same on every run.
    RenderMode renderMode = RenderMode::RealTime;
};

struct ProcessContext {
    const float* const* inputs = nullptr; // channels pointers, frames each
    float* const* outputs = nullptr;      // may alias inputs (every built-in node processes in place)
    int channels = 0;
    int frames = 0;
    const NodeEvent* events = nullptr; // sorted by frameOffset
    int eventCount = 0;
    int64_t engineFrame = 0;  // engine frame of the block's first sample
    bool inputSilent = false; // every input sample is exactly 0
    // The sidechain input (Engine::setInsertSidechain): `channels` pointers, frames each, already delayed
    // to line up with `inputs`; null when the insert has none connected.
    const float* const* sidechain = nullptr;
    bool sidechainSilent = true; // every sidechain sample is exactly 0 (or none is connected)
};

enum class ProcessStatus : uint8_t {
    Continue, // keep calling
    Sleep,    // output is silent and the tail has ended: the host may skip the node until input returns
    Faulted,  // this block the node found itself faulty (a plug-in's NaN, Inf, runaway output or exception)
              // and wrote a safe output instead (its input for an effect, silence for an instrument). The
              // engine reports it once (EngineEventType::PluginFault, EngineStats::faultyNodes) and keeps
              // calling it like Continue; the node stays bypassed from then on.
};

struct ParameterInfo {
    uint32_t id = 0;
    std::string name;
    std::string unit;
    double minValue = 0.0, maxValue = 1.0, defaultValue = 0.0;
};

class Node {
public:
    virtual ~Node() = default;
    // [control] Allocation allowed. Called before the node enters a plan, again if the config changes.
    virtual Result<void> prepare(const NodePrepare& prepare) = 0;
    // [audio]
    virtual ProcessStatus process(const ProcessContext& context) noexcept = 0;
    // [audio] Clears state (delay lines, filter memories) without allocating.
    virtual void reset() noexcept = 0;
    // [any] Immutable after prepare.
    virtual const char* typeName() const noexcept = 0;
    virtual int latencyFrames() const noexcept { return 0; }
    virtual int64_t tailFrames() const noexcept { return 0; }
    // How many sidechain channels the node reads (0: it takes no sidechain). Immutable after prepare.
    virtual int sidechainChannels() const noexcept { return 0; }
    virtual int parameterCount() const noexcept { return 0; }
    virtual ParameterInfo parameterInfo(int index) const {
        (void)index;
        return {};
    }
};

} // namespace segue
