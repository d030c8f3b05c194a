#pragma once
// PluginNode: a plug-in instance as a Node of the mixer graph (segue/core/Node.h).
//
// Aims:
//   - Effects and transformers are bus inserts: audio in, audio out. An instrument is an insert too: it
//     ignores its input and writes its output, so an instrument placed first in a bus's chain is the
//     bus's sound source; MIDI reaches it through Engine::sendMidi with exact frames.
//   - The node translates the engine's events (MIDI, parameter changes) into the ABI's time-sorted event
//     list, turns mapped MIDI CCs (declared by the plug-in, or learnt) into parameter changes, and adds a
//     transport event derived from the engine frame and the node's tempo.
//   - Fault containment: after each process() the output is checked for NaN, Inf and runaway values
//     (above +40 dBFS). A faulty plug-in (or one whose process returned SEGUE_PROCESS_ERROR, which is
//     what the C++ helper layer returns when an exception reaches the ABI) is bypassed from that block
//     on: an effect passes its input through untouched, an instrument is silent. The block's status is
//     ProcessStatus::Faulted (the engine reports it once), so the rest of the mix is bit-identical to a mix
//     without the plug-in.
//   - Channels: prepare() gets the bus's channel count. On a mono or stereo bus any plug-in plays (channel c
//     of the plug-in feeds channel c of the bus, a mono plug-in feeds both, a mono bus takes the mean of a
//     stereo plug-in's first two). On a bus of more channels (quad, 5.1, 7.1) the plug-in must declare
//     exactly the bus's channels (segue.audio-ports/1: an effect as input and output, an instrument as
//     output); prepare() refuses any other with an error that names the plug-in and both counts, so
//     Engine::setInserts and the scene refuse the chain. LV2 plug-ins are hosted through the same node.
//   - Render mode: prepare() keeps NodePrepare::renderMode; in an offline render every process() call
//     carries SEGUE_PROCESS_OFFLINE, so a plug-in may do its waiting work inside the call (the LV2 bridge
//     runs the worker there) and the render is the same on every run. prepare() activates the plug-in,
//     so the flag changes only across an activation, as the ABI promises.
//
// Threads: construction, the set* calls and prepare() are [control], before the node enters a plan;
// process() and reset() are [audio]; learnCc(), faulted() and the counters are [any].
// Ownership: the node owns its PluginInstance (and through it the library); it is destroyed on the
// control thread (engine rule), which deactivates and destroys the instance there.

#include "segue/core/Node.h"
#include "segue/plugins/PluginHost.h"

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

namespace segue::plugins {

enum class FaultReason : uint8_t { None, NotFinite, Runaway, ProcessError };
const char* toString(FaultReason reason) noexcept;

class PluginNode final : public Node {
public:
    // Output above this (linear, +40 dBFS) is a runaway.
    static constexpr float kRunawayLinear = 100.0f;
    static constexpr int kEventCapacity = 4096;

    explicit PluginNode(std::unique_ptr<PluginInstance> instance);
    ~PluginNode() override;
    // [control] Creates the plug-in `id` from the global registry.
    static Result<std::shared_ptr<PluginNode>> create(const std::string& id);

    // ---- [control], before prepare ----
    Result<void> setParameter(const std::string& name, double value);
    Result<void> loadState(const std::string& bytes);
    void setTempo(double tempoBpm) noexcept { m_tempoBpm = tempoBpm; }
    // Maps a CC to a parameter (channel -1 = every channel), on top of the plug-in's own mappings.
    Result<void> mapCc(int channel, int cc, const std::string& paramName);

    // ---- [any] ----
    // The next CC this node receives (any channel) is mapped to `paramId`, and is not passed on.
    void learnCc(uint32_t paramId) noexcept {
        m_learnParam.store(int64_t(paramId), std::memory_order_release);
    }
    bool learning() const noexcept { return m_learnParam.load(std::memory_order_acquire) >= 0; }
    bool faulted() const noexcept { return m_faulted.load(std::memory_order_acquire); }
    FaultReason faultReason() const noexcept { return m_faultReason.load(std::memory_order_acquire); }
    int64_t droppedEvents() const noexcept { return m_droppedEvents.load(std::memory_order_relaxed); }
    int64_t midiOutEvents() const noexcept { return m_midiOut.load(std::memory_order_relaxed); }
    bool restartRequested() const noexcept { return m_instance->requests().restart.load(); }

    // [control] The instance (state save, parameter text). Not while the node renders.
    PluginInstance& instance() noexcept { return *m_instance; }

    // ---- Node ----
    Result<void> prepare(const NodePrepare& prepare) override;
    ProcessStatus process(const ProcessContext& context) noexcept override;
    void reset() noexcept override;
    const char* typeName() const noexcept override { return "plugin"; }
    int latencyFrames() const noexcept override { return m_latencyFrames; }
    int64_t tailFrames() const noexcept override { return m_tailFrames; }
    int sidechainChannels() const noexcept override { return m_instance->sidechainChannels(); }
    int parameterCount() const noexcept override { return int(m_instance->params().size()); }
    ParameterInfo parameterInfo(int index) const override;

private:
    // [control] Whether the plug-in's channel counts fit a bus of `busChannels` (prepare() refuses it if
    // not).
    Result<void> checkChannels(int busChannels) const;
    ProcessStatus fault(const ProcessContext& context, FaultReason reason) noexcept;
    // A bypassed effect with latency still delays by its latency: the engine compensated every other path
    // for it, so the rest of the mix stays sample-aligned (and bit-identical) after a fault.
    ProcessStatus bypass(const ProcessContext& context) noexcept;
    // Keeps the last m_latencyFrames input frames, so a bypass continues the signal seamlessly.
    void recordInput(const ProcessContext& context) noexcept;
    // Blocks the engine skipped (a sleeping insert on silent input) were silence: the ring forgets them.
    void catchUpSilence(const ProcessContext& context) noexcept;

    // Immutable after prepare.
    std::unique_ptr<PluginInstance> m_instance;
    bool m_instrument = false;
    int m_pluginInputs = 0, m_pluginOutputs = 0;
    double m_sampleRate = 48000.0;
    int m_maxFrames = 0;
    RenderMode m_renderMode = RenderMode::RealTime;
    int m_latencyFrames = 0;
    int64_t m_tailFrames = 0;
    double m_tempoBpm = 120.0;
    std::vector<float> m_outputStorage;
    std::vector<float*> m_outputs;
    std::vector<const float*> m_sidechain; // the plug-in's sidechain channels, pointing into the engine's
    std::vector<const float*> m_inputs;
    struct EventSlot;                                         // one event of any ABI type
    std::unique_ptr<EventSlot[]> m_events;                    // kEventCapacity + 1 (the transport)
    std::vector<std::pair<uint32_t, double>> m_pendingParams; // [control] initial values, flushed in prepare
    // Audio thread (CC map also written by learn on the audio thread).
    std::array<int64_t, 16 * 128> m_ccMap{}; // (channel, cc) -> param id + 1, 0 = not mapped
    uint32_t m_eventCount = 0;
    std::vector<float> m_bypassRing; // channels * m_latencyFrames, planar
    int m_bypassChannels = 0;
    int64_t m_bypassPosition = 0;
    int64_t m_framesSinceInput = 0; // the ring holds signal while this is below m_latencyFrames
    int64_t m_nextEngineFrame = -1; // the frame after the last block this node saw
    // Shared.
    std::atomic<int64_t> m_learnParam{-1};
    std::atomic<bool> m_faulted{false};
    std::atomic<FaultReason> m_faultReason{FaultReason::None};
    std::atomic<int64_t> m_droppedEvents{0};
    std::atomic<int64_t> m_midiOut{0};

    friend struct PluginNodeAbi;
};

} // namespace segue::plugins
