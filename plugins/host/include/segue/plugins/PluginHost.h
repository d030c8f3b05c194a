#pragma once
// The plug-in host: finds plug-in libraries, loads them, lists their plug-ins and creates instances.
//
// Aims:
//   - Built-in plug-ins (plugins/builtin) are linked into the host and listed first; libraries are found
//     on the search path: SEGUE_PLUGIN_PATH (':'-separated folders) and then the default folder (the
//     build's plug-in folder, then the installed one). A library is a *.so exporting segue_plugin_entry
//     (segue_plugin/entry.h), loaded with dlopen(RTLD_NOW | RTLD_LOCAL) so a missing symbol fails at load,
//     not in the middle of a render.
//   - An id found twice is taken from the first place (built-ins, then path order); the others are
//     listed as shadowed.
//   - PluginInstance wraps one segue_plugin with RAII and keeps its library loaded.
//
// Threads: everything here is [control] (the ABI's [main]) unless marked. Libraries are unloaded when the
// last PluginLibrary reference (held by the registry and by every instance) goes away.

#include "segue/core/Error.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

struct segue_plugin;
struct segue_plugin_factory;
struct segue_host;
struct segue_plugin_params;
struct segue_plugin_state;
struct segue_plugin_latency;
struct segue_plugin_tail;
struct segue_plugin_midi_mappings;

namespace segue::plugins {

enum class PluginKind : uint8_t { Instrument, Effect, Transformer };
const char* toString(PluginKind kind) noexcept;

struct PluginInfo {
    std::string id;
    std::string name;
    std::string vendor;
    std::string version;
    std::string description;
    PluginKind kind = PluginKind::Effect;
    std::vector<std::string> features;
    std::string path; // the library; empty for a built-in
};

struct ParamDesc {
    uint32_t id = 0;
    uint32_t flags = 0; // segue_param_flags
    std::string name;
    std::string unit;
    double minValue = 0.0, maxValue = 1.0, defaultValue = 0.0;
    bool stepped() const noexcept;
    bool isEnum() const noexcept;
};

struct MidiMapping {
    int channel = -1; // -1 = every channel
    int cc = 0;
    uint32_t paramId = 0;
};

// One library (or the built-ins' factory) with its entry initialised.
class PluginLibrary {
public:
    // [control] dlopen(RTLD_NOW | RTLD_LOCAL), checks the entry's ABI version, calls init.
    static Result<std::shared_ptr<PluginLibrary>> open(const std::string& path);
    // [control] A factory linked into this program.
    static std::shared_ptr<PluginLibrary> fromFactory(const segue_plugin_factory* factory);
    ~PluginLibrary(); // deinit, then dlclose
    PluginLibrary(const PluginLibrary&) = delete;
    PluginLibrary& operator=(const PluginLibrary&) = delete;

    const segue_plugin_factory* factory() const noexcept { return m_factory; }
    const std::string& path() const noexcept { return m_path; }
    // The descriptors, as data.
    std::vector<PluginInfo> describe() const;

private:
    PluginLibrary() = default;
    void* m_handle = nullptr;
    const void* m_entry = nullptr;
    const segue_plugin_factory* m_factory = nullptr;
    std::string m_path;
};

// What the host gives an instance (the segue_host behind it) and what the instance asked for.
struct HostRequests {
    std::atomic<bool> restart{false};
    std::atomic<bool> process{false};
    std::atomic<int64_t> droppedLogMessages{0}; // log calls from the audio thread
};

class PluginInstance {
public:
    // [control] Creates and inits plug-in `id` of `library`.
    static Result<std::unique_ptr<PluginInstance>> create(std::shared_ptr<PluginLibrary> library,
                                                          const std::string& id);
    ~PluginInstance(); // deactivates if active, then destroys
    PluginInstance(const PluginInstance&) = delete;
    PluginInstance& operator=(const PluginInstance&) = delete;

    const segue_plugin* plugin() const noexcept { return m_plugin; }
    const PluginInfo& info() const noexcept { return m_info; }
    // Declared (or default) channel counts.
    int inputChannels() const noexcept { return m_inputChannels; }
    int outputChannels() const noexcept { return m_outputChannels; }
    bool inPlace() const noexcept { return m_inPlace; }
    // segue.sidechain/1 (ABI 1.1): the sidechain's channel count, 0 without one (every 1.0 plug-in).
    int sidechainChannels() const noexcept { return m_sidechainChannels; }
    const std::vector<ParamDesc>& params() const noexcept { return m_params; }
    const ParamDesc* findParam(const std::string& name) const noexcept;
    const ParamDesc* findParam(uint32_t id) const noexcept;
    std::vector<MidiMapping> declaredMidiMappings() const;

    // [control] inactive -> active. Allocation happens in the plug-in here.
    Result<void> activate(double sampleRate, uint32_t minFrames, uint32_t maxFrames);
    void deactivate();
    bool active() const noexcept { return m_active; }
    // [control] The latency and tail the plug-in reports (0 without the extension).
    uint32_t latencyFrames() const;
    uint32_t tailFrames() const; // UINT32_MAX = infinite
    // [control] Sets parameters through segue.params/1 flush (applied before the next process).
    void setParams(const std::vector<std::pair<uint32_t, double>>& values);
    Result<double> paramValue(uint32_t id) const;
    std::string valueToText(uint32_t id, double value) const;
    Result<double> textToValue(uint32_t id, const std::string& text) const;
    // [control] segue.state/1. Without the extension: an empty state, and loading anything fails.
    Result<std::string> saveState() const;
    Result<void> loadState(const std::string& bytes);

    HostRequests& requests() noexcept { return *m_requests; }
    const segue_plugin_params* paramsExtension() const noexcept { return m_paramsExt; }

private:
    PluginInstance() = default;
    std::shared_ptr<PluginLibrary> m_library;
    std::unique_ptr<segue_host> m_host;
    std::unique_ptr<HostRequests> m_requests;
    const segue_plugin* m_plugin = nullptr;
    PluginInfo m_info;
    const segue_plugin_params* m_paramsExt = nullptr;
    const segue_plugin_state* m_stateExt = nullptr;
    const segue_plugin_latency* m_latencyExt = nullptr;
    const segue_plugin_tail* m_tailExt = nullptr;
    const segue_plugin_midi_mappings* m_mappingsExt = nullptr;
    int m_inputChannels = 2;
    int m_sidechainChannels = 0;
    int m_outputChannels = 2;
    bool m_inPlace = false;
    bool m_active = false;
    std::vector<ParamDesc> m_params;
};

struct ScanProblem {
    std::string path;
    std::string message;
};

class PluginRegistry {
public:
    // [any] The process-wide registry: built-ins at once, libraries scanned on first need. Its functions
    // may be called from several control threads (two engines, each with its own game thread): they
    // serialise on one lock. The references and pointers they return stay valid until the next scan().
    static PluginRegistry& global();
    // [any] SEGUE_PLUGIN_PATH's folders, then the default folders.
    static std::vector<std::string> searchPaths();

    // [control] Scans the search path (again).
    void scan();
    // [control] Every plug-in (scans the path the first time).
    const std::vector<PluginInfo>& plugins();
    const std::vector<PluginInfo>& shadowed();
    const std::vector<ScanProblem>& problems();
    // [control] By id: built-ins first, then the path (scanned only when the id is not a built-in).
    const PluginInfo* find(const std::string& id);
    Result<std::unique_ptr<PluginInstance>> instantiate(const std::string& id);
    // [control] The parameters of a plug-in (from one instance made the first time, then cached).
    Result<std::vector<ParamDesc>> parameters(const std::string& id);

private:
    PluginRegistry();
    struct Entry {
        PluginInfo info;
        std::shared_ptr<PluginLibrary> library;
    };
    void addLibrary(const std::shared_ptr<PluginLibrary>& library);
    std::vector<Entry> m_entries;
    std::vector<PluginInfo> m_infos;
    std::vector<PluginInfo> m_shadowed;
    std::vector<ScanProblem> m_problems;
    std::vector<std::pair<std::string, std::vector<ParamDesc>>> m_paramCache;
    size_t m_builtinCount = 0;
    bool m_scanned = false;
    std::recursive_mutex m_mutex; // every member above; find() scans, instantiate() finds
};

// The built-in plug-ins' factories (plugins/builtin), linked into segue::plugins.
std::vector<const segue_plugin_factory*> builtinFactories();

} // namespace segue::plugins
