// PluginLibrary, PluginInstance, PluginRegistry: loading, listing and creating plug-ins. [control].
#include "segue/plugins/PluginHost.h"

#include "segue/core/Threading.h"
#include "segue_plugin/segue_plugin.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

#ifndef SEGUE_PLUGIN_DEFAULT_DIRS
#define SEGUE_PLUGIN_DEFAULT_DIRS ""
#endif

namespace segue::plugins {

const char* toString(PluginKind kind) noexcept {
    switch (kind) {
    case PluginKind::Instrument:
        return "instrument";
    case PluginKind::Effect:
        return "effect";
    case PluginKind::Transformer:
        return "transformer";
    }
    return "unknown";
}

bool ParamDesc::stepped() const noexcept {
    return (flags & (SEGUE_PARAM_STEPPED | SEGUE_PARAM_ENUM | SEGUE_PARAM_BYPASS)) != 0;
}
bool ParamDesc::isEnum() const noexcept {
    return (flags & SEGUE_PARAM_ENUM) != 0;
}

// ---- PluginLibrary -------------------------------------------------------------------------------------

Result<std::shared_ptr<PluginLibrary>> PluginLibrary::open(const std::string& path) {
    dlerror();
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        return makeError(ErrorCode::FileUnreadable,
                         path + ": cannot load the plug-in library: " + (why ? why : "?"));
    }
    const auto* entry = static_cast<const segue_plugin_entry_t*>(dlsym(handle, SEGUE_PLUGIN_ENTRY_SYMBOL));
    const auto fail = [&](ErrorCode code,
                          const std::string& message) -> Result<std::shared_ptr<PluginLibrary>> {
        dlclose(handle);
        return makeError(code, path + ": " + message);
    };
    if (!entry)
        return fail(ErrorCode::UnsupportedFormat, "expected the symbol segue_plugin_entry, found none");
    if (!segue_version_is_compatible(entry->abi))
        return fail(ErrorCode::UnsupportedFormat,
                    "expected plug-in ABI " + std::to_string(SEGUE_PLUGIN_VERSION_MAJOR) + ".0 to " +
                        std::to_string(SEGUE_PLUGIN_VERSION_MAJOR) + "." +
                        std::to_string(SEGUE_PLUGIN_VERSION_MINOR) + ", found " +
                        std::to_string(entry->abi.major) + "." + std::to_string(entry->abi.minor));
    if (!entry->init || !entry->deinit || !entry->get_factory)
        return fail(ErrorCode::UnsupportedFormat, "segue_plugin_entry has a NULL function");
    if (!entry->init(path.c_str())) return fail(ErrorCode::Internal, "the library's init() failed");
    const auto* factory =
        static_cast<const segue_plugin_factory*>(entry->get_factory(SEGUE_PLUGIN_FACTORY_ID));
    if (!factory || !factory->get_plugin_count || !factory->get_plugin_descriptor ||
        !factory->create_plugin) {
        entry->deinit();
        return fail(ErrorCode::UnsupportedFormat,
                    "expected a factory for " SEGUE_PLUGIN_FACTORY_ID ", found none");
    }
    std::shared_ptr<PluginLibrary> library(new PluginLibrary());
    library->m_handle = handle;
    library->m_entry = entry;
    library->m_factory = factory;
    library->m_path = path;
    return library;
}

std::shared_ptr<PluginLibrary> PluginLibrary::fromFactory(const segue_plugin_factory* factory) {
    std::shared_ptr<PluginLibrary> library(new PluginLibrary());
    library->m_factory = factory;
    return library;
}

PluginLibrary::~PluginLibrary() {
    if (m_entry) static_cast<const segue_plugin_entry_t*>(m_entry)->deinit();
    if (m_handle) dlclose(m_handle);
}

std::vector<PluginInfo> PluginLibrary::describe() const {
    std::vector<PluginInfo> out;
    const uint32_t count = m_factory->get_plugin_count(m_factory);
    for (uint32_t i = 0; i < count && i < 4096; ++i) {
        const segue_plugin_descriptor* d = m_factory->get_plugin_descriptor(m_factory, i);
        if (!d || !d->id) continue;
        PluginInfo info;
        info.id = d->id;
        info.name = d->name ? d->name : "";
        info.vendor = d->vendor ? d->vendor : "";
        info.version = d->version ? d->version : "";
        info.description = d->description ? d->description : "";
        // Read as the integer it is: a plug-in (C) may store any value, and loading a C++ enum outside its
        // range is undefined (found by the plugin-host fuzz target). Unknown kinds are effects.
        static_assert(sizeof(segue_plugin_kind) == sizeof(int));
        int kind = 0;
        std::memcpy(&kind, &d->kind, sizeof kind);
        info.kind = kind == SEGUE_PLUGIN_INSTRUMENT    ? PluginKind::Instrument
                    : kind == SEGUE_PLUGIN_TRANSFORMER ? PluginKind::Transformer
                                                       : PluginKind::Effect;
        for (const char* const* f = d->features; f && *f; ++f)
            info.features.emplace_back(*f);
        info.path = m_path;
        out.push_back(std::move(info));
    }
    return out;
}

// ---- the segue_host given to instances -----------------------------------------------------------------

namespace {

struct HostData {
    HostRequests* requests;
    std::string pluginId;
};

bool hostIsMainThread(const segue_host*) {
    const ThreadRole role = currentThreadRole();
    return role == ThreadRole::Control || (role == ThreadRole::Unknown && !insideRender());
}
bool hostIsAudioThread(const segue_host*) {
    return currentThreadRole() == ThreadRole::Audio || insideRender();
}
void hostLog(const segue_host* host, segue_log_severity severity, const char* message) {
    const auto* data = static_cast<const HostData*>(host->host_data);
    if (hostIsAudioThread(host)) { // never block the audio thread with console I/O
        data->requests->droppedLogMessages.fetch_add(1, std::memory_order_relaxed);
        return;
    }
    static const char* names[] = {"debug", "info", "warning", "error", "misbehaving"};
    const int s = std::clamp(int(severity), 0, 4);
    std::fprintf(stderr, "plug-in %s: %s: %s\n", data->pluginId.c_str(), names[s], message ? message : "");
}
const segue_host_log kHostLog{&hostLog};
const segue_host_thread_check kHostThreadCheck{&hostIsMainThread, &hostIsAudioThread};

const void* hostGetExtension(const segue_host*, const char* id) {
    if (!id) return nullptr;
    if (std::strcmp(id, SEGUE_EXT_LOG) == 0) return &kHostLog;
    if (std::strcmp(id, SEGUE_EXT_THREAD_CHECK) == 0) return &kHostThreadCheck;
    return nullptr;
}
void hostRequestRestart(const segue_host* host) {
    static_cast<const HostData*>(host->host_data)->requests->restart.store(true, std::memory_order_release);
}
void hostRequestProcess(const segue_host* host) {
    static_cast<const HostData*>(host->host_data)->requests->process.store(true, std::memory_order_release);
}

// Streams over a std::string.
struct ReadCursor {
    const std::string* bytes;
    size_t at;
};
int64_t readString(const segue_istream* stream, void* buffer, uint64_t size) {
    auto* c = static_cast<ReadCursor*>(stream->ctx);
    const size_t n = std::min<size_t>(size_t(size), c->bytes->size() - c->at);
    std::memcpy(buffer, c->bytes->data() + c->at, n);
    c->at += n;
    return int64_t(n);
}
int64_t writeString(const segue_ostream* stream, const void* buffer, uint64_t size) {
    static_cast<std::string*>(stream->ctx)->append(static_cast<const char*>(buffer), size_t(size));
    return int64_t(size);
}

// Parameter events for flush.
struct FlushList {
    std::vector<segue_event_param_value> events;
};
uint32_t flushSize(const segue_input_events* list) {
    return uint32_t(static_cast<FlushList*>(list->ctx)->events.size());
}
const segue_event_header* flushGet(const segue_input_events* list, uint32_t index) {
    auto* l = static_cast<FlushList*>(list->ctx);
    return index < l->events.size() ? &l->events[index].header : nullptr;
}
bool flushPush(const segue_output_events*, const segue_event_header*) {
    return false;
}

} // namespace

// ---- PluginInstance ------------------------------------------------------------------------------------

Result<std::unique_ptr<PluginInstance>> PluginInstance::create(std::shared_ptr<PluginLibrary> library,
                                                               const std::string& id) {
    std::unique_ptr<PluginInstance> instance(new PluginInstance());
    instance->m_requests = std::make_unique<HostRequests>();
    auto data = std::make_unique<HostData>(HostData{instance->m_requests.get(), id});
    instance->m_host = std::make_unique<segue_host>();
    segue_host& host = *instance->m_host;
    host.abi = SEGUE_PLUGIN_VERSION_INIT;
    host.host_data = data.release();
    host.name = "Segue";
    host.vendor = "Segue";
    host.version = "0.1.0";
    host.get_extension = &hostGetExtension;
    host.request_restart = &hostRequestRestart;
    host.request_process = &hostRequestProcess;
    const segue_plugin_factory* factory = library->factory();
    const segue_plugin* plugin = factory->create_plugin(factory, &host, id.c_str());
    if (!plugin) {
        delete static_cast<HostData*>(host.host_data);
        return makeError(ErrorCode::NotFound, "plug-in '" + id + "': the library does not create it");
    }
    if (!plugin->init || !plugin->destroy || !plugin->activate || !plugin->process ||
        !plugin->get_extension || !plugin->init(plugin)) {
        if (plugin->destroy) plugin->destroy(plugin);
        delete static_cast<HostData*>(host.host_data);
        return makeError(ErrorCode::Internal, "plug-in '" + id + "': init failed");
    }
    instance->m_plugin = plugin;
    instance->m_library = std::move(library);
    for (const PluginInfo& info : instance->m_library->describe())
        if (info.id == id) instance->m_info = info;
    const auto ext = [&](const char* name) { return plugin->get_extension(plugin, name); };
    instance->m_paramsExt = static_cast<const segue_plugin_params*>(ext(SEGUE_EXT_PARAMS));
    instance->m_stateExt = static_cast<const segue_plugin_state*>(ext(SEGUE_EXT_STATE));
    instance->m_latencyExt = static_cast<const segue_plugin_latency*>(ext(SEGUE_EXT_LATENCY));
    instance->m_tailExt = static_cast<const segue_plugin_tail*>(ext(SEGUE_EXT_TAIL));
    instance->m_mappingsExt = static_cast<const segue_plugin_midi_mappings*>(ext(SEGUE_EXT_MIDI_MAPPINGS));
    const bool instrument = instance->m_info.kind == PluginKind::Instrument;
    if (const auto* sidechain = static_cast<const segue_plugin_sidechain*>(ext(SEGUE_EXT_SIDECHAIN));
        sidechain && sidechain->channels && !instrument)
        instance->m_sidechainChannels = int(std::min<uint32_t>(sidechain->channels(plugin), 8));
    instance->m_inputChannels = instrument ? 0 : 2;
    instance->m_outputChannels = 2;
    if (const auto* ports = static_cast<const segue_plugin_audio_ports*>(ext(SEGUE_EXT_AUDIO_PORTS))) {
        segue_audio_ports_info info{};
        if (ports->get && ports->get(plugin, &info)) {
            instance->m_inputChannels = int(std::min<uint32_t>(info.input_channels, 8));
            instance->m_outputChannels = int(std::clamp<uint32_t>(info.output_channels, 1, 8));
            instance->m_inPlace = (info.flags & SEGUE_AUDIO_PORTS_IN_PLACE) != 0;
        }
    }
    if (const segue_plugin_params* params = instance->m_paramsExt) {
        const uint32_t count = params->count ? params->count(plugin) : 0;
        for (uint32_t i = 0; i < count && i < 65536; ++i) {
            segue_param_info info{};
            if (!params->get_info || !params->get_info(plugin, i, &info)) continue;
            info.name[SEGUE_NAME_SIZE - 1] = '\0';
            info.unit[SEGUE_UNIT_SIZE - 1] = '\0';
            instance->m_params.push_back(ParamDesc{info.id, info.flags, info.name, info.unit, info.min_value,
                                                   info.max_value, info.default_value});
        }
    }
    return instance;
}

PluginInstance::~PluginInstance() {
    if (!m_plugin) return;
    deactivate();
    m_plugin->destroy(m_plugin);
    delete static_cast<HostData*>(m_host->host_data);
}

const ParamDesc* PluginInstance::findParam(const std::string& name) const noexcept {
    for (const ParamDesc& p : m_params)
        if (p.name == name) return &p;
    return nullptr;
}
const ParamDesc* PluginInstance::findParam(uint32_t id) const noexcept {
    for (const ParamDesc& p : m_params)
        if (p.id == id) return &p;
    return nullptr;
}

std::vector<MidiMapping> PluginInstance::declaredMidiMappings() const {
    std::vector<MidiMapping> out;
    if (!m_mappingsExt || !m_mappingsExt->count || !m_mappingsExt->get) return out;
    const uint32_t count = m_mappingsExt->count(m_plugin);
    for (uint32_t i = 0; i < count && i < 16 * 128; ++i) {
        segue_midi_mapping m{};
        if (m_mappingsExt->get(m_plugin, i, &m)) out.push_back(MidiMapping{m.channel, m.cc, m.param_id});
    }
    return out;
}

Result<void> PluginInstance::activate(double sampleRate, uint32_t minFrames, uint32_t maxFrames) {
    if (m_active) deactivate();
    if (!m_plugin->activate(m_plugin, sampleRate, minFrames, maxFrames))
        return makeError(ErrorCode::Internal, "plug-in '" + m_info.id + "': activate(" +
                                                  std::to_string(int(sampleRate)) + " Hz, " +
                                                  std::to_string(minFrames) + ".." +
                                                  std::to_string(maxFrames) + " frames) failed");
    m_active = true;
    return {};
}

void PluginInstance::deactivate() {
    if (!m_active) return;
    if (m_plugin->deactivate) m_plugin->deactivate(m_plugin);
    m_active = false;
}

uint32_t PluginInstance::latencyFrames() const {
    return m_latencyExt && m_latencyExt->get && m_active ? m_latencyExt->get(m_plugin) : 0;
}
uint32_t PluginInstance::tailFrames() const {
    return m_tailExt && m_tailExt->get && m_active ? m_tailExt->get(m_plugin) : 0;
}

void PluginInstance::setParams(const std::vector<std::pair<uint32_t, double>>& values) {
    if (!m_paramsExt || !m_paramsExt->flush || values.empty()) return;
    FlushList list;
    for (const auto& [id, value] : values) {
        segue_event_param_value e{};
        e.header = segue_event_header{uint32_t(sizeof e), 0, SEGUE_EVENT_PARAM_VALUE, 0};
        e.param_id = id;
        e.value = value;
        list.events.push_back(e);
    }
    const segue_input_events in{&list, &flushSize, &flushGet};
    const segue_output_events out{nullptr, &flushPush};
    m_paramsExt->flush(m_plugin, &in, &out);
}

Result<double> PluginInstance::paramValue(uint32_t id) const {
    double value = 0.0;
    if (!m_paramsExt || !m_paramsExt->get_value || !m_paramsExt->get_value(m_plugin, id, &value))
        return makeError(ErrorCode::NotFound,
                         "plug-in '" + m_info.id + "': no parameter " + std::to_string(id));
    return value;
}

std::string PluginInstance::valueToText(uint32_t id, double value) const {
    char text[256] = {0};
    if (!m_paramsExt || !m_paramsExt->value_to_text ||
        !m_paramsExt->value_to_text(m_plugin, id, value, text, sizeof text))
        return {};
    text[sizeof text - 1] = '\0';
    return text;
}

Result<double> PluginInstance::textToValue(uint32_t id, const std::string& text) const {
    double value = 0.0;
    if (!m_paramsExt || !m_paramsExt->text_to_value ||
        !m_paramsExt->text_to_value(m_plugin, id, text.c_str(), &value))
        return makeError(ErrorCode::InvalidArgument,
                         "plug-in '" + m_info.id + "': cannot read '" + text + "'");
    return value;
}

Result<std::string> PluginInstance::saveState() const {
    std::string bytes;
    if (!m_stateExt || !m_stateExt->save) return bytes;
    const segue_ostream stream{&bytes, &writeString};
    if (!m_stateExt->save(m_plugin, &stream))
        return makeError(ErrorCode::Internal, "plug-in '" + m_info.id + "': saving its state failed");
    return bytes;
}

Result<void> PluginInstance::loadState(const std::string& bytes) {
    if (!m_stateExt || !m_stateExt->load)
        return makeError(ErrorCode::InvalidArgument, "plug-in '" + m_info.id + "' has no state to load");
    ReadCursor cursor{&bytes, 0};
    const segue_istream stream{&cursor, &readString};
    if (!m_stateExt->load(m_plugin, &stream))
        return makeError(ErrorCode::InvalidArgument, "plug-in '" + m_info.id + "' rejected the state (" +
                                                         std::to_string(bytes.size()) + " bytes)");
    return {};
}

// ---- PluginRegistry ------------------------------------------------------------------------------------

PluginRegistry& PluginRegistry::global() {
    static PluginRegistry registry;
    return registry;
}

PluginRegistry::PluginRegistry() {
    for (const segue_plugin_factory* factory : builtinFactories())
        addLibrary(PluginLibrary::fromFactory(factory));
    m_builtinCount = m_entries.size();
}

std::vector<std::string> PluginRegistry::searchPaths() {
    std::vector<std::string> paths;
    const auto split = [&](const std::string& list) {
        size_t start = 0;
        while (start <= list.size()) {
            const size_t end = std::min(list.find(':', start), list.size());
            if (end > start) paths.push_back(list.substr(start, end - start));
            start = end + 1;
        }
    };
    if (const char* env = std::getenv("SEGUE_PLUGIN_PATH")) split(env);
    split(SEGUE_PLUGIN_DEFAULT_DIRS);
    return paths;
}

void PluginRegistry::addLibrary(const std::shared_ptr<PluginLibrary>& library) {
    for (PluginInfo& info : library->describe()) {
        const bool taken = std::any_of(m_entries.begin(), m_entries.end(),
                                       [&](const Entry& e) { return e.info.id == info.id; });
        if (taken) {
            m_shadowed.push_back(std::move(info));
            continue;
        }
        m_infos.push_back(info);
        m_entries.push_back(Entry{std::move(info), library});
    }
}

void PluginRegistry::scan() {
    std::lock_guard lock(m_mutex);
    m_entries.resize(m_builtinCount);
    m_infos.resize(m_builtinCount);
    m_shadowed.clear();
    m_problems.clear();
    namespace fs = std::filesystem;
    for (const std::string& folder : searchPaths()) {
        std::error_code ec;
        if (!fs::is_directory(folder, ec)) continue;
        std::vector<std::string> files;
        for (const auto& item : fs::directory_iterator(folder, ec))
            if (item.path().extension() == ".so") files.push_back(item.path().string());
        std::sort(files.begin(), files.end()); // a stable order whatever the file system says
        for (const std::string& file : files) {
            Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(file);
            if (!library) {
                m_problems.push_back(ScanProblem{file, library.error().message});
                continue;
            }
            addLibrary(*library);
        }
    }
    m_scanned = true;
}

const std::vector<PluginInfo>& PluginRegistry::plugins() {
    std::lock_guard lock(m_mutex);
    if (!m_scanned) scan();
    return m_infos;
}
const std::vector<PluginInfo>& PluginRegistry::shadowed() {
    std::lock_guard lock(m_mutex);
    if (!m_scanned) scan();
    return m_shadowed;
}
const std::vector<ScanProblem>& PluginRegistry::problems() {
    std::lock_guard lock(m_mutex);
    if (!m_scanned) scan();
    return m_problems;
}

const PluginInfo* PluginRegistry::find(const std::string& id) {
    std::lock_guard lock(m_mutex);
    for (int pass = 0; pass < 2; ++pass) {
        for (const Entry& e : m_entries)
            if (e.info.id == id) return &e.info;
        if (m_scanned) break;
        scan();
    }
    return nullptr;
}

Result<std::unique_ptr<PluginInstance>> PluginRegistry::instantiate(const std::string& id) {
    std::lock_guard lock(m_mutex);
    if (!find(id)) return makeError(ErrorCode::NotFound, "no plug-in with id '" + id + "'");
    for (const Entry& e : m_entries)
        if (e.info.id == id) return PluginInstance::create(e.library, id);
    return makeError(ErrorCode::NotFound, "no plug-in with id '" + id + "'");
}

Result<std::vector<ParamDesc>> PluginRegistry::parameters(const std::string& id) {
    std::lock_guard lock(m_mutex);
    for (const auto& [cached, params] : m_paramCache)
        if (cached == id) return params;
    Result<std::unique_ptr<PluginInstance>> instance = instantiate(id);
    if (!instance) return std::move(instance).error();
    m_paramCache.emplace_back(id, (*instance)->params());
    return (*instance)->params();
}

} // namespace segue::plugins
