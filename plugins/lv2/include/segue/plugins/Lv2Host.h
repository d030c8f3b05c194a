#pragma once
// LV2 hosting through lilv: Debian's LV2 plug-ins as plug-ins of Segue's own C ABI.
//
// Aims:
//   - One bridge: every LV2 plug-in lilv finds (LV2_PATH honoured, else lilv's default folders) that Segue
//     can host becomes a segue_plugin with id "lv2:<plug-in URI>". The bridge is built twice: linked into
//     the program (this header, for `segue plugin list`, the report and the benchmark) and as the plug-in
//     library segue-lv2.so on the host's search path, so the registry, PluginNode (fault containment,
//     skipping), the scene's "plugin" insert type and `segue plugin validate` treat LV2 plug-ins exactly
//     like Segue plug-ins.
//   - Kinds: an instrument has an atom MIDI input and no audio input (or is an lv2:InstrumentPlugin; its
//     audio inputs are then fed silence); a MIDI-driven effect (Segue's "transformer") has audio in and
//     MIDI in; an effect has audio in. A plug-in with audio out but neither audio nor MIDI in (an
//     oscillator) is hosted as an instrument with the feature "generator".
//   - Control input ports are the parameters (id = port index, name = port symbol), with range, default,
//     unit, scale points (an enumeration whose points cover every step is a Segue enum), logarithmic,
//     toggled and integer. A control output port with lv2:reportsLatency is the latency.
//   - Host features: urid:map, urid:unmap, options:options (sample rate, min/max/nominal block length,
//     sequence size), buf-size:boundedBlockLength, worker:schedule (responses are delivered on the
//     audio thread after run(), then end_run; in a real-time render work runs on a worker thread of the
//     instance, requests and responses going through lock-free single-producer/single-consumer rings; in
//     an offline render, SEGUE_PROCESS_OFFLINE, work runs inside schedule_work on the calling thread and
//     is answered after that same run(), so the render does not depend on thread timing), log:log
//     (dropped on the audio thread), state:mapPath and state:freePath for state:interface. A plug-in that
//     requires anything else (for example buf-size:fixedBlockLength) is listed with the reason and never
//     instantiated.
//   - Blocks are split at parameter changes, so automation lands on the exact frame; MIDI goes into the
//     atom sequence with exact frame times.
//   - Latency: a control output with lv2:reportsLatency (or designation lv2:latency) is read after one
//     silent block run at activation and reported as the node's latencyFrames(), exact to the frame.
//     Aligning parallel paths by it is the mixer graph's job (segue/core has no delay compensation yet).
//   - State is text ("segue-lv2-state 1"): the control inputs' values and the plug-in's state:interface
//     properties, closed by a checksum (garbage and truncated states are rejected).
//
// Threads: everything here is [control] unless marked. The scan is process-wide and done once.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct segue_plugin_factory;

namespace segue::plugins::lv2 {

inline constexpr const char* kIdPrefix = "lv2:";
// The bridge module's file name (found on the plug-in host's search path).
inline constexpr const char* kModuleName = "segue-lv2.so";
// When set, the bridge lists only this plug-in (its URI, with or without "lv2:") and checks in init()
// that the plug-in's binary loads with RTLD_NOW: how the validator tests one LV2 plug-in.
inline constexpr const char* kOnlyEnv = "SEGUE_LV2_ONLY";

enum class Lv2Kind : uint8_t { Instrument, Effect, MidiEffect };
const char* toString(Lv2Kind kind) noexcept;

struct Lv2ScalePoint {
    double value = 0.0;
    std::string label;
};

struct Lv2Param {
    uint32_t portIndex = 0;
    std::string symbol; // the Segue parameter name
    std::string name;   // lv2:name
    std::string unit;   // "Hz", "dB", "ms", "%", ... (units:symbol), or ""
    double minValue = 0.0, maxValue = 1.0, defaultValue = 0.0;
    bool integer = false, toggled = false, enumeration = false, logarithmic = false, automatable = true;
    bool enumComplete = false; // an enumeration with a named point on every whole value of the range
    std::vector<Lv2ScalePoint> scalePoints;
};

struct Lv2PortCounts {
    int audioIn = 0, audioOut = 0, controlIn = 0, controlOut = 0, cvIn = 0, cvOut = 0, atomIn = 0,
        atomOut = 0;
    bool midiIn = false;
};

struct Lv2PluginInfo {
    std::string uri;
    std::string id; // "lv2:" + uri
    std::string name, author, className, bundlePath, binaryPath;
    Lv2Kind kind = Lv2Kind::Effect;
    bool generator = false;
    Lv2PortCounts ports;
    std::vector<Lv2Param> params;
    int latencyPort = -1; // the control output reporting latency, -1 = none
    std::vector<std::string> requiredFeatures, optionalFeatures, extensions;
    bool hasState = false, hasWorker = false;
    bool supported = true;
    std::string unsupportedReason; // why Segue refuses it
};

// [control] Every LV2 plug-in lilv finds, supported or not, sorted by URI. Scanned once per process.
const std::vector<Lv2PluginInfo>& scanPlugins();
// [control] By URI or "lv2:" id; nullptr when not installed.
const Lv2PluginInfo* findPlugin(const std::string& uriOrId);
// [any] The host features the bridge provides (URIs).
const std::vector<std::string>& supportedFeatures();
// [control] The bridge's factory in this program (the same one segue-lv2.so exports).
const segue_plugin_factory* bridgeFactory();
// [control] dlopen(RTLD_NOW | RTLD_LOCAL) of the plug-in's binary and lv2_descriptor lookup, then dlclose.
// Empty when it loads, else why not. Run it in a child process for untrusted binaries.
std::string checkBinaryLoads(const Lv2PluginInfo& info);

// A plug-in run directly through lilv with the bridge's features and nothing of Segue around it: the
// baseline of `segue bench lv2`. [control] to create; run() is [audio].
class DirectRunner {
public:
    static std::unique_ptr<DirectRunner> create(const std::string& uriOrId, double sampleRate,
                                                uint32_t blockFrames, std::string& error);
    ~DirectRunner();
    // One block of `blockFrames` with its inputs and outputs already connected to internal buffers.
    void run() noexcept;
    float* input(int channel) noexcept;
    const float* output(int channel) const noexcept;
    int inputCount() const noexcept;
    int outputCount() const noexcept;

private:
    DirectRunner() = default;
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace segue::plugins::lv2
