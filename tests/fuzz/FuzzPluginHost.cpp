// Fuzz target: the plug-in host against a hostile plug-in. The plug-in is written here against the C ABI
// alone (segue_plugin/*.h) and everything it says comes from the input: how many plug-ins the factory
// lists, descriptors with missing fields, ids and names in any script or not UTF-8, unknown kinds,
// creation and init that fail, audio ports out of range, parameter tables whose names are not
// NUL-terminated, ranges that are reversed, empty, NaN or infinite, defaults outside them, duplicate ids,
// values and texts that are garbage, latencies and tails of any size, activation that fails.
//
// The host must never crash or hang: counts are capped, strings cut at their buffers, channel counts
// within 0..8 in and 1..8 out, every error message valid UTF-8, a failed state load reported.
#include "segue/core/MessageText.h"
#include "segue/plugins/PluginHost.h"

#include "segue_plugin/segue_plugin.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

#define check(condition)                                                                                     \
    do {                                                                                                     \
        if (!(condition)) {                                                                                  \
            std::fprintf(stderr, "%s:%d: %s\n", __FILE__, __LINE__, #condition);                             \
            __builtin_trap();                                                                                \
        }                                                                                                    \
    } while (0)

// The input, read as a stream of small values (0 past its end).
struct Bytes {
    const uint8_t* data = nullptr;
    size_t size = 0;
    size_t at = 0;
    uint8_t u8() { return at < size ? data[at++] : 0; }
    uint32_t u32() {
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i)
            v = v << 8 | u8();
        return v;
    }
    double number() {
        static const double kValues[] = {0.0, 1.0, -1.0, 0.5, 100.0, 1e300, -1e300, 1e-310};
        const uint8_t pick = u8();
        if (pick < 8) return kValues[pick];
        if (pick == 8) return std::numeric_limits<double>::quiet_NaN();
        if (pick == 9) return std::numeric_limits<double>::infinity();
        if (pick == 10) return -std::numeric_limits<double>::infinity();
        return double(int32_t(u32())) / 256.0;
    }
};

const char* const kTexts[] = {"org.segue.fuzz.a",
                              "org.segue.fuzz.b",
                              "",
                              "nodot",
                              "a..b",
                              "Fuzz 🎛 é",
                              "音量",
                              "שלום",
                              "caf\xE9",
                              "\xFF\xFE\xC3",
                              "org.segue.fuzz.a",
                              nullptr};
constexpr size_t kTextCount = sizeof kTexts / sizeof kTexts[0];

// What the plug-in answers, decided from the input before the host asks.
struct Script {
    uint32_t pluginCount = 1;
    segue_plugin_descriptor descriptors[3]{};
    const char* const* features = nullptr;
    bool nullDescriptor[3]{};
    bool createFails = false, initFails = false, activateFails = false, missingProcess = false;
    bool withParams = true, withPorts = true, withLatency = true, withTail = true, withMappings = true;
    segue_audio_ports_info ports{};
    bool portsFail = false;
    std::vector<segue_param_info> params;
    std::vector<bool> infoFails;
    uint32_t paramCount = 0; // what count() says (may exceed params.size())
    double value = 0.0;
    bool valueFails = false;
    std::string text;
    bool textFails = false, textUnterminated = false;
    uint32_t latency = 0, tail = 0;
    uint32_t mappingCount = 0;
};
Script g_script;

const char* const kFeaturesAny[] = {"test", "音", "caf\xE9", nullptr};
const char* const kFeaturesNone[] = {nullptr};

void readScript(Bytes& in) {
    Script s;
    s.pluginCount = in.u8() % 4;
    for (auto& d : s.descriptors) {
        d.abi = SEGUE_PLUGIN_VERSION_INIT;
        d.id = kTexts[in.u8() % kTextCount];
        d.name = kTexts[in.u8() % kTextCount];
        d.vendor = kTexts[in.u8() % kTextCount];
        d.version = kTexts[in.u8() % kTextCount];
        d.description = kTexts[in.u8() % kTextCount];
        const int kind = in.u8() % 5; // 0 and 4 are not kinds: stored as a C plug-in would store them
        std::memcpy(&d.kind, &kind, sizeof kind);
        const uint8_t f = in.u8() % 3;
        d.features = f == 0 ? nullptr : f == 1 ? kFeaturesNone : kFeaturesAny;
    }
    for (bool& n : s.nullDescriptor)
        n = in.u8() % 8 == 0;
    const uint8_t flags = in.u8();
    s.createFails = flags & 1;
    s.initFails = flags & 2;
    s.activateFails = flags & 4;
    s.missingProcess = (flags & 0x18) == 0x18;
    const uint8_t ext = in.u8();
    s.withParams = !(ext & 1);
    s.withPorts = !(ext & 2);
    s.withLatency = !(ext & 4);
    s.withTail = !(ext & 8);
    s.withMappings = !(ext & 16);
    s.ports =
        segue_audio_ports_info{in.u32() % 3 == 0 ? in.u32() : in.u8() % 10u, in.u8() % 10u, in.u8() % 2u};
    s.portsFail = in.u8() % 8 == 0;
    const uint8_t count = in.u8() % 12;
    for (uint8_t i = 0; i < count; ++i) {
        segue_param_info p{};
        p.id = in.u8() % 6;
        p.flags = in.u8() % 16;
        const uint8_t nameKind = in.u8() % 4;
        if (nameKind == 0) {
            std::memset(p.name, 'x', sizeof p.name); // not NUL-terminated
        } else if (const char* text = kTexts[in.u8() % kTextCount]) {
            std::snprintf(p.name, sizeof p.name, "%s%s", text, nameKind == 2 ? "_hz" : "");
        }
        std::snprintf(p.unit, sizeof p.unit, "%s", nameKind == 3 ? "dB" : "\xE9");
        p.min_value = in.number();
        p.max_value = in.number();
        p.default_value = in.number();
        s.params.push_back(p);
        s.infoFails.push_back(in.u8() % 8 == 0);
    }
    s.paramCount = in.u8() % 8 == 0 ? in.u32() : uint32_t(s.params.size());
    s.value = in.number();
    s.valueFails = in.u8() % 4 == 0;
    s.text = kTexts[in.u8() % (kTextCount - 1)];
    s.textFails = in.u8() % 4 == 0;
    s.textUnterminated = in.u8() % 4 == 0;
    s.latency = in.u8() % 4 == 0 ? in.u32() : in.u8();
    s.tail = in.u8() % 4 == 0 ? in.u32() : in.u8();
    s.mappingCount = in.u8() % 4 == 0 ? in.u32() : in.u8() % 4u;
    g_script = std::move(s);
}

// ---- the plug-in ---------------------------------------------------------------------------------------

uint32_t paramsCount(const segue_plugin*) {
    return g_script.paramCount;
}
bool paramsInfo(const segue_plugin*, uint32_t index, segue_param_info* info) {
    if (index >= g_script.params.size() || g_script.infoFails[index]) return false;
    *info = g_script.params[index];
    return true;
}
bool paramsValue(const segue_plugin*, uint32_t, double* value) {
    if (g_script.valueFails) return false;
    *value = g_script.value;
    return true;
}
bool paramsToText(const segue_plugin*, uint32_t, double, char* text, uint32_t size) {
    if (g_script.textFails || size == 0) return false;
    if (g_script.textUnterminated) {
        std::memset(text, 'y', size);
        return true;
    }
    std::snprintf(text, size, "%s", g_script.text.c_str());
    return true;
}
bool paramsFromText(const segue_plugin*, uint32_t, const char*, double* value) {
    *value = g_script.value;
    return !g_script.valueFails;
}
void paramsFlush(const segue_plugin*, const segue_input_events* in, const segue_output_events*) {
    for (uint32_t i = 0; in && in->size && i < in->size(in); ++i)
        (void)in->get(in, i);
}
const segue_plugin_params kParams{&paramsCount,  &paramsInfo,     &paramsValue,
                                  &paramsToText, &paramsFromText, &paramsFlush};

bool portsGet(const segue_plugin*, segue_audio_ports_info* info) {
    *info = g_script.ports;
    return !g_script.portsFail;
}
const segue_plugin_audio_ports kPorts{&portsGet};
uint32_t latencyGet(const segue_plugin*) {
    return g_script.latency;
}
const segue_plugin_latency kLatency{&latencyGet};
uint32_t tailGet(const segue_plugin*) {
    return g_script.tail;
}
const segue_plugin_tail kTail{&tailGet};
uint32_t mappingsCount(const segue_plugin*) {
    return g_script.mappingCount;
}
bool mappingsGet(const segue_plugin*, uint32_t index, segue_midi_mapping* m) {
    m->channel = int32_t(index % 20) - 2;
    m->cc = int32_t(index * 37 % 300) - 20;
    m->param_id = index;
    return true;
}
const segue_plugin_midi_mappings kMappings{&mappingsCount, &mappingsGet};

bool pluginInit(const segue_plugin*) {
    return !g_script.initFails;
}
void pluginDestroy(const segue_plugin* plugin) {
    delete plugin;
}
bool pluginActivate(const segue_plugin*, double, uint32_t, uint32_t) {
    return !g_script.activateFails;
}
void pluginDeactivate(const segue_plugin*) {}
void pluginReset(const segue_plugin*) {}
segue_process_status pluginProcess(const segue_plugin*, const segue_process*) {
    return SEGUE_PROCESS_CONTINUE;
}
const void* pluginExtension(const segue_plugin*, const char* id) {
    if (!id) return nullptr;
    if (g_script.withParams && std::strcmp(id, SEGUE_EXT_PARAMS) == 0) return &kParams;
    if (g_script.withPorts && std::strcmp(id, SEGUE_EXT_AUDIO_PORTS) == 0) return &kPorts;
    if (g_script.withLatency && std::strcmp(id, SEGUE_EXT_LATENCY) == 0) return &kLatency;
    if (g_script.withTail && std::strcmp(id, SEGUE_EXT_TAIL) == 0) return &kTail;
    if (g_script.withMappings && std::strcmp(id, SEGUE_EXT_MIDI_MAPPINGS) == 0) return &kMappings;
    return nullptr;
}

uint32_t factoryCount(const segue_plugin_factory*) {
    return g_script.pluginCount;
}
const segue_plugin_descriptor* factoryDescriptor(const segue_plugin_factory*, uint32_t index) {
    if (index >= 3 || g_script.nullDescriptor[index]) return nullptr;
    return &g_script.descriptors[index];
}
const segue_plugin* factoryCreate(const segue_plugin_factory*, const segue_host*, const char* id) {
    if (g_script.createFails || !id) return nullptr;
    const segue_plugin_descriptor* desc = &g_script.descriptors[0];
    for (const auto& d : g_script.descriptors)
        if (d.id && std::strcmp(d.id, id) == 0) desc = &d;
    return new segue_plugin{desc,
                            nullptr,
                            &pluginInit,
                            &pluginDestroy,
                            &pluginActivate,
                            &pluginDeactivate,
                            &pluginReset,
                            g_script.missingProcess ? nullptr : &pluginProcess,
                            &pluginExtension};
}
const segue_plugin_factory kFactory{&factoryCount, &factoryDescriptor, &factoryCreate};

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Bytes in{data, size};
    readScript(in);
    auto library = segue::plugins::PluginLibrary::fromFactory(&kFactory);
    for (const segue::plugins::PluginInfo& info : library->describe()) {
        auto created = segue::plugins::PluginInstance::create(library, info.id);
        if (!created) {
            check(segue::isValidUtf8(created.error().message));
            check(!created.error().message.empty());
            continue;
        }
        segue::plugins::PluginInstance& plugin = **created;
        check(plugin.inputChannels() >= 0 && plugin.inputChannels() <= 8);
        check(plugin.outputChannels() >= 1 && plugin.outputChannels() <= 8);
        // Parameters are listed as the plug-in declares them (the validator's descriptor test reports
        // reversed or non-finite ranges); names and units are NUL-free C strings of at most 63 and 15 bytes.
        check(plugin.params().size() <= 65536);
        for (const segue::plugins::ParamDesc& p : plugin.params()) {
            check(p.name.size() < SEGUE_NAME_SIZE && p.unit.size() < SEGUE_UNIT_SIZE);
            check(plugin.findParam(p.id) != nullptr);
            (void)plugin.findParam(p.name);
            (void)plugin.valueToText(p.id, p.defaultValue);
            (void)plugin.textToValue(p.id, "0.5");
            if (auto v = plugin.paramValue(p.id); !v) check(segue::isValidUtf8(v.error().message));
        }
        (void)plugin.declaredMidiMappings();
        auto activated = plugin.activate(48000.0, 1, 256);
        if (!activated) {
            check(segue::isValidUtf8(activated.error().message));
            continue;
        }
        std::vector<std::pair<uint32_t, double>> values;
        for (const segue::plugins::ParamDesc& p : plugin.params())
            values.emplace_back(p.id, in.number());
        plugin.setParams(values);
        (void)plugin.latencyFrames();
        (void)plugin.tailFrames();
        auto state = plugin.saveState();
        auto loaded = plugin.loadState("x");
        check(!loaded);
        check(segue::isValidUtf8(loaded.error().message));
        (void)state;
        plugin.deactivate();
    }
    return 0;
}
