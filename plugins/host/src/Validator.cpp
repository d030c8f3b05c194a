// The plug-in validator: see segue/plugins/Validator.h for the tests. Each test runs in a forked child
// that loads the library itself (the parent never does), writes one line "P|F reason" to a pipe and
// exits; the parent enforces the timeout.
#include "segue/plugins/Validator.h"

#include "segue/core/Types.h"
#include "segue/plugins/Lv2Host.h"
#include "segue/plugins/PluginHost.h"
#include "segue_plugin/segue_plugin.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#ifdef __linux__
#include <sys/prctl.h>
#endif

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <sstream>

namespace segue::plugins {

namespace {

using Clock = std::chrono::steady_clock;

const std::vector<std::string> kTests{"load",    "scan-time", "unknown-ids", "descriptor", "params",
                                      "process", "reset",     "determinism", "midi",       "param-fuzz",
                                      "state",   "realtime",  "latency",     "tail",       "blocks"};

struct Failure {
    std::string reason;
};
[[noreturn]] void fail(const std::string& reason) {
    throw Failure{reason};
}

std::string fmt(double v, int digits = 4) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    return b;
}

std::string signalDescription(int sig) {
    const char* name = strsignal(sig);
    return "crashed: signal " + std::to_string(sig) + " (" + (name ? name : "?") + ")";
}

uint64_t fnv(const std::string& s, uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

// ---- the child's side: a small host around one instance -------------------------------------------

// Fills 64 KB of the stack below the caller's frame with `fill`: the frames of the caller's next call go
// there, so a local variable that call reads without having written it reads as that byte.
[[gnu::noinline]] void fillStack(uint8_t fill) {
    unsigned char below[64 * 1024];
    static void* (*volatile set)(void*, int, size_t) = &std::memset; // a call the compiler cannot drop
    set(below, fill, sizeof below);
}

union AnyEvent {
    segue_event_header header;
    segue_event_midi midi;
    segue_event_param_value param;
    segue_event_transport transport;
};

struct EventList {
    std::vector<AnyEvent> events;
    static uint32_t size(const segue_input_events* l) {
        return uint32_t(static_cast<EventList*>(l->ctx)->events.size());
    }
    static const segue_event_header* get(const segue_input_events* l, uint32_t i) {
        auto* e = static_cast<EventList*>(l->ctx);
        return i < e->events.size() ? &e->events[i].header : nullptr;
    }
    static bool push(const segue_output_events*, const segue_event_header*) { return true; }
    void midi(uint32_t frame, uint8_t a, uint8_t b, uint8_t c) {
        AnyEvent e{};
        e.midi.header = segue_event_header{uint32_t(sizeof(segue_event_midi)), frame, SEGUE_EVENT_MIDI, 0};
        e.midi.data[0] = a, e.midi.data[1] = b, e.midi.data[2] = c;
        events.push_back(e);
    }
    void param(uint32_t frame, uint32_t id, double value) {
        AnyEvent e{};
        e.param.header =
            segue_event_header{uint32_t(sizeof(segue_event_param_value)), frame, SEGUE_EVENT_PARAM_VALUE, 0};
        e.param.param_id = id;
        e.param.value = value;
        events.push_back(e);
    }
    void sort() {
        std::stable_sort(events.begin(), events.end(), [](const AnyEvent& a, const AnyEvent& b) {
            return a.header.frame < b.header.frame;
        });
    }
};

struct OutputCheck {
    bool finite = true, subnormal = false;
    float peak = 0.0f;
    void add(const float* y, uint32_t n) {
        for (uint32_t i = 0; i < n; ++i) {
            const float x = y[i];
            if (!std::isfinite(x))
                finite = false;
            else if (std::fpclassify(x) == FP_SUBNORMAL)
                subnormal = true;
            else
                peak = std::max(peak, std::fabs(x));
        }
    }
    void require(const std::string& where, float limit = 100.0f) const {
        if (!finite) fail(where + ": NaN or Inf output");
        if (subnormal) fail(where + ": subnormal output");
        if (peak > limit) fail(where + ": runaway output, peak " + fmt(20.0 * std::log10(peak)) + " dBFS");
    }
};

class Harness {
public:
    Harness(const std::string& path, const std::string& id) : Harness(openLibrary(path), id) {}
    Harness(std::shared_ptr<PluginLibrary> library, const std::string& id) {
        Result<std::unique_ptr<PluginInstance>> instance = PluginInstance::create(std::move(library), id);
        if (!instance) fail(instance.error().message);
        m_instance = std::move(*instance);
    }
    static std::shared_ptr<PluginLibrary> openLibrary(const std::string& path) {
        Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(path);
        if (!library) fail(library.error().message);
        return std::move(*library);
    }
    PluginInstance& instance() { return *m_instance; }
    const segue_plugin* plugin() { return m_instance->plugin(); }
    bool instrument() const { return m_instance->info().kind == PluginKind::Instrument; }

    // Offline: process() calls carry SEGUE_PROCESS_OFFLINE until the next activation.
    void activate(double rate, uint32_t maxFrames, RenderMode mode = RenderMode::RealTime) {
        if (m_stackFill) fillStack(*m_stackFill);
        if (Result<void> r = m_instance->activate(rate, 1, maxFrames); !r) fail(r.error().message);
        m_mode = mode;
        m_rate = rate;
        m_maxFrames = maxFrames;
        const size_t ins = size_t(m_instance->inputChannels()), outs = size_t(m_instance->outputChannels());
        m_in.assign(ins, std::vector<float>(maxFrames, 0.0f));
        m_out.assign(outs, std::vector<float>(maxFrames, 0.0f));
        m_inPtr.resize(std::max<size_t>(ins, 1));
        m_outPtr.resize(outs);
        for (size_t c = 0; c < ins; ++c)
            m_inPtr[c] = m_in[c].data();
        for (size_t c = 0; c < outs; ++c)
            m_outPtr[c] = m_out[c].data();
    }
    // The stack below activate() and process() filled with `fill` before each call (see fillStack).
    void fillStackBeforeCalls(uint8_t fill) { m_stackFill = fill; }
    double rate() const { return m_rate; }
    uint32_t maxFrames() const { return m_maxFrames; }
    std::vector<std::vector<float>>& in() { return m_in; }
    std::vector<std::vector<float>>& out() { return m_out; }

    // One process call of `frames`; the input buffers hold the input. Events must be sorted.
    segue_process_status process(uint32_t frames, EventList& events, bool silent, int64_t steadyFrame = -1) {
        const segue_input_events in{&events, &EventList::size, &EventList::get};
        const segue_output_events out{&events, &EventList::push};
        segue_process p{};
        p.steady_frame = steadyFrame;
        p.frames_count = frames;
        p.flags = (silent ? SEGUE_PROCESS_INPUT_SILENT : 0u) |
                  (m_mode == RenderMode::Offline ? SEGUE_PROCESS_OFFLINE : 0u);
        p.input_channels = uint32_t(m_in.size());
        p.inputs = m_in.empty() ? nullptr : m_inPtr.data();
        p.output_channels = uint32_t(m_out.size());
        p.outputs = m_outPtr.data();
        p.in_events = &in;
        p.out_events = &out;
        for (auto& ch : m_out)
            std::fill(ch.begin(), ch.begin() + frames, 1.0f); // stale data the plug-in must overwrite
        if (m_stackFill) fillStack(*m_stackFill);
        rt::t_watching = true;
        const segue_process_status status = plugin()->process(plugin(), &p);
        rt::t_watching = false;
        if (status == SEGUE_PROCESS_ERROR) fail("process() returned SEGUE_PROCESS_ERROR");
        return status;
    }

private:
    std::unique_ptr<PluginInstance> m_instance;
    RenderMode m_mode = RenderMode::RealTime;
    std::optional<uint8_t> m_stackFill;
    double m_rate = 48000.0;
    uint32_t m_maxFrames = 0;
    std::vector<std::vector<float>> m_in, m_out;
    std::vector<const float*> m_inPtr;
    std::vector<float*> m_outPtr;
};

enum class Signal { Silence, Noise, Impulses, Denormals };
const char* signalName(Signal s) {
    switch (s) {
    case Signal::Silence:
        return "silence";
    case Signal::Noise:
        return "noise";
    case Signal::Impulses:
        return "impulses";
    case Signal::Denormals:
        return "denormals";
    }
    return "?";
}

void fillInput(Harness& h, Signal s, uint32_t frames, std::mt19937_64& random) {
    std::uniform_real_distribution<float> noise(-0.5f, 0.5f);
    std::uniform_int_distribution<int> sparse(0, 999);
    for (auto& ch : h.in())
        for (uint32_t i = 0; i < frames; ++i) {
            switch (s) {
            case Signal::Silence:
                ch[i] = 0.0f;
                break;
            case Signal::Noise:
                ch[i] = noise(random);
                break;
            case Signal::Impulses:
                ch[i] = sparse(random) == 0 ? 1.0f : 0.0f;
                break;
            case Signal::Denormals:
                ch[i] = (sparse(random) & 1 ? 1.0f : -1.0f) * 1e-40f * float(1 + sparse(random));
                break;
            }
        }
}

// A block size in 1..max, log-uniform so that tiny blocks are common.
uint32_t randomBlock(std::mt19937_64& random, uint32_t maxFrames) {
    std::uniform_real_distribution<double> u(0.0, std::log2(double(maxFrames)));
    return std::clamp<uint32_t>(uint32_t(std::exp2(u(random))), 1, maxFrames);
}

void randomNotes(EventList& events, uint32_t frames, std::mt19937_64& random, int count) {
    std::uniform_int_distribution<int> note(36, 96), velocity(1, 127), frame(0, int(frames) - 1), onOff(0, 2);
    for (int i = 0; i < count; ++i) {
        const uint8_t n = uint8_t(note(random));
        events.midi(uint32_t(frame(random)), onOff(random) ? 0x90 : 0x80, n, uint8_t(velocity(random)));
    }
    events.sort();
}

struct Context {
    std::string path;
    std::string id;
    int strictness = 5;
    std::mt19937_64 random;
    std::string note; // a remark on a passing test
};

std::vector<double> ratesFor(int strictness) {
    if (strictness <= 3) return {44100.0, 48000.0};
    if (strictness <= 6) return {22050.0, 48000.0, 96000.0};
    return {22050.0, 44100.0, 48000.0, 88200.0, 96000.0, 192000.0};
}
double secondsPerRun(int strictness) {
    return 0.1 + 0.12 * strictness;
}

// ---- the tests --------------------------------------------------------------------------------------

void testDescriptor(Context& c) {
    Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(c.path);
    if (!library) fail(library.error().message);
    const segue_plugin_factory* f = (*library)->factory();
    const uint32_t count = f->get_plugin_count(f);
    std::vector<std::string> ids;
    for (uint32_t i = 0; i < count; ++i) {
        const segue_plugin_descriptor* d = f->get_plugin_descriptor(f, i);
        if (!d) fail("descriptor " + std::to_string(i) + " of " + std::to_string(count) + " is NULL");
        if (!d->id) fail("descriptor " + std::to_string(i) + " has no id");
        if (std::find(ids.begin(), ids.end(), d->id) != ids.end())
            fail(std::string("id '") + d->id + "' appears twice");
        ids.emplace_back(d->id);
    }
    const segue_plugin_descriptor* d = nullptr;
    for (uint32_t i = 0; i < count; ++i)
        if (c.id == f->get_plugin_descriptor(f, i)->id) d = f->get_plugin_descriptor(f, i);
    if (!d) fail("no descriptor with id '" + c.id + "'");
    if (!segue_version_is_compatible(d->abi))
        fail("descriptor ABI version " + std::to_string(d->abi.major) + "." + std::to_string(d->abi.minor));
    const std::string id = d->id;
    bool charsOk = !id.empty() && id.front() != '.' && id.back() != '.' &&
                   id.find('.') != std::string::npos && id.find("..") == std::string::npos;
    for (char ch : id)
        charsOk = charsOk && (std::isalnum((unsigned char)ch) || ch == '.' || ch == '-' || ch == '_');
    // LV2 plug-ins hosted through segue-lv2.so keep their URI: "lv2:<URI>" (no space or control character).
    if (id.rfind(lv2::kIdPrefix, 0) == 0)
        charsOk = id.size() > 4 &&
                  std::none_of(id.begin(), id.end(), [](char ch) { return (unsigned char)ch <= ' '; });
    if (!charsOk)
        fail("id '" + id + "' is not reverse-domain ([A-Za-z0-9._-], at least one dot, no empty part)");
    for (const char* field : {d->name, d->vendor, d->version})
        if (!field || !*field) fail("name, vendor and version must be non-empty strings");
    if (!d->description) fail("description is NULL (use \"\")");
    if (d->kind != SEGUE_PLUGIN_INSTRUMENT && d->kind != SEGUE_PLUGIN_EFFECT &&
        d->kind != SEGUE_PLUGIN_TRANSFORMER)
        fail("kind " + std::to_string(int(d->kind)) + " is none of instrument, effect, transformer");
    if (!d->features) fail("features is NULL (use an empty list)");
    for (const char* const* ft = d->features; *ft; ++ft)
        if (!**ft || std::strchr(*ft, ' '))
            fail(std::string("feature '") + *ft + "' is empty or has a space");
    Harness h(c.path, c.id);
    if (h.plugin()->desc != d) fail("plugin->desc is not the factory's descriptor");
    const PluginInstance& in = h.instance();
    if (d->kind == SEGUE_PLUGIN_INSTRUMENT && in.inputChannels() != 0)
        fail("an instrument declares " + std::to_string(in.inputChannels()) + " input channels (expected 0)");
    if (d->kind != SEGUE_PLUGIN_INSTRUMENT && in.inputChannels() == 0)
        fail("an effect declares no input channel");
    if (in.outputChannels() < 1) fail("no output channel");
}

void testParams(Context& c) {
    Harness h(c.path, c.id);
    PluginInstance& in = h.instance();
    const segue_plugin_params* ext = in.paramsExtension();
    if (!ext) {
        c.note = "no parameters";
        return;
    }
    if (!ext->count || !ext->get_info || !ext->get_value || !ext->value_to_text || !ext->text_to_value ||
        !ext->flush)
        fail("segue.params/1 has a NULL function");
    segue_param_info info{};
    if (ext->get_info(h.plugin(), ext->count(h.plugin()), &info)) fail("get_info(count) returned true");
    std::vector<uint32_t> ids;
    std::vector<std::string> names;
    for (const ParamDesc& p : in.params()) {
        const std::string where = "parameter " + std::to_string(p.id) + " '" + p.name + "'";
        if (p.name.empty()) fail("parameter " + std::to_string(p.id) + " has no name");
        if (std::find(ids.begin(), ids.end(), p.id) != ids.end()) fail(where + ": id used twice");
        if (std::find(names.begin(), names.end(), p.name) != names.end()) fail(where + ": name used twice");
        ids.push_back(p.id);
        names.push_back(p.name);
        if (!std::isfinite(p.minValue) || !std::isfinite(p.maxValue) || !std::isfinite(p.defaultValue))
            fail(where + ": non-finite range or default");
        if (!(p.minValue < p.maxValue))
            fail(where + ": min " + fmt(p.minValue) + " is not below max " + fmt(p.maxValue));
        if (p.defaultValue < p.minValue || p.defaultValue > p.maxValue)
            fail(where + ": default outside the range");
        if (p.stepped() && (p.minValue != std::floor(p.minValue) || p.maxValue != std::floor(p.maxValue) ||
                            p.defaultValue != std::floor(p.defaultValue)))
            fail(where + ": stepped, but its range or default is not whole");
        if ((p.flags & SEGUE_PARAM_BYPASS) && (p.minValue != 0.0 || p.maxValue != 1.0))
            fail(where + ": bypass must range 0..1");
        Result<double> value = in.paramValue(p.id);
        if (!value || *value != p.defaultValue) fail(where + ": get_value after create is not the default");
        // value -> text -> value at a spread of values
        std::vector<double> probes{p.minValue, p.maxValue, p.defaultValue};
        std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
        for (int i = 0; i < 5 + 2 * c.strictness; ++i)
            probes.push_back(p.stepped() ? std::round(u(c.random)) : u(c.random));
        std::vector<std::string> enumNames;
        for (double v : probes) {
            const std::string text = in.valueToText(p.id, v);
            if (text.empty()) fail(where + ": value_to_text(" + fmt(v) + ") gave nothing");
            Result<double> back = in.textToValue(p.id, text);
            if (!back) fail(where + ": text_to_value('" + text + "') failed");
            const double tolerance =
                p.stepped() ? 0.0 : 1e-3 * (std::fabs(v) + (p.maxValue - p.minValue) * 1e-3);
            if (!(std::fabs(*back - v) <= tolerance))
                fail(where + ": " + fmt(v, 9) + " -> '" + text + "' -> " + fmt(*back, 9));
        }
        if (p.isEnum()) {
            for (double v = p.minValue; v <= p.maxValue; v += 1.0) {
                const std::string name = in.valueToText(p.id, v);
                if (std::find(enumNames.begin(), enumNames.end(), name) != enumNames.end())
                    fail(where + ": enum value name '" + name + "' used twice");
                enumNames.push_back(name);
            }
        }
    }
    char small[1];
    if (!in.params().empty() &&
        ext->value_to_text(h.plugin(), in.params()[0].id, in.params()[0].defaultValue, small, 0))
        fail("value_to_text into a buffer of 0 bytes returned true");
    c.note = std::to_string(in.params().size()) + " parameters";
}

void testProcess(Context& c) {
    const uint32_t maxFrames = c.strictness >= 4 ? 8192 : 1024;
    for (double rate : ratesFor(c.strictness)) {
        Harness h(c.path, c.id);
        h.activate(rate, maxFrames);
        for (Signal s : {Signal::Silence, Signal::Noise, Signal::Impulses, Signal::Denormals}) {
            const int64_t total = int64_t(rate * secondsPerRun(c.strictness));
            OutputCheck check;
            for (int64_t done = 0; done < total;) {
                const uint32_t frames = randomBlock(c.random, maxFrames);
                fillInput(h, s, frames, c.random);
                EventList events;
                if (h.instrument()) randomNotes(events, frames, c.random, s == Signal::Silence ? 0 : 3);
                const bool silent = s == Signal::Silence;
                h.process(frames, events, silent, done);
                for (auto& ch : h.out())
                    check.add(ch.data(), frames);
                done += frames;
            }
            check.require(std::string(signalName(s)) + " at " + fmt(rate, 6) + " Hz");
        }
    }
}

// The block of runSequence.
constexpr uint32_t kSequenceFrames = 256;

// Runs `h` through the same seeded sequence of kSequenceFrames-frame blocks; returns the output (per block,
// channel 0 then 1 ...).
std::vector<float> runSequence(Harness& h, uint64_t seed, int blocks) {
    std::mt19937_64 random(seed);
    std::vector<float> out;
    for (int b = 0; b < blocks; ++b) {
        const uint32_t frames = kSequenceFrames;
        fillInput(h, Signal::Noise, frames, random);
        EventList events;
        if (h.instrument()) randomNotes(events, frames, random, 4);
        h.process(frames, events, false, int64_t(b) * frames);
        for (auto& ch : h.out())
            out.insert(out.end(), ch.begin(), ch.begin() + frames);
    }
    return out;
}

void compareRuns(const std::vector<float>& a, const std::vector<float>& b, const std::string& what,
                 bool exact) {
    double worst = 0.0;
    size_t at = 0;
    for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
        const double d = std::fabs(double(a[i]) - double(b[i]));
        if (!(d <= worst)) worst = d, at = i;
    }
    if (std::isnan(worst) || worst > (exact ? 0.0 : 1e-6))
        fail(what + " differs from a fresh instance by " + fmt(worst) + " at sample " + std::to_string(at));
}

void testReset(Context& c) {
    const int blocks = 20 + 4 * c.strictness;
    const bool exact = c.strictness >= 8;
    Harness a(c.path, c.id), fresh(c.path, c.id), fresh96(c.path, c.id);
    a.activate(48000.0, 512);
    fresh.activate(48000.0, 512);
    (void)runSequence(a, c.random(), blocks); // dirty state
    a.plugin()->reset(a.plugin());
    const uint64_t seed = c.random();
    compareRuns(runSequence(a, seed, blocks), runSequence(fresh, seed, blocks), "output after reset()",
                exact);
    a.instance().deactivate();
    a.activate(96000.0, 512);
    fresh96.activate(96000.0, 512);
    const uint64_t seed2 = c.random();
    compareRuns(runSequence(a, seed2, blocks), runSequence(fresh96, seed2, blocks),
                "output after re-activation at 96 kHz", exact);
}

// ---- determinism: the same render on differently filled heaps and stacks ----------------------------

// While it lives, memory the allocator hands out holds the byte `fill`, so what a plug-in reads without
// having written it reads as that byte (glibc; elsewhere it does nothing). M_PERTURB makes malloc fill
// what it returns with ~perturb and free fill what it takes back with perturb, but neither touches the
// chunks of the per-thread cache (tcache: requests up to 1032 bytes, 7 chunks per size), which are
// handed out again as they were freed, so refill() takes those chunks out, fills them and gives them
// back: they hold `fill` too, but for their first 16 bytes, where the cache keeps its own link and key
// (the same in every run: not caught there). Call it again after other code freed small blocks.
class HeapFill {
public:
    explicit HeapFill(uint8_t fill) : m_fill(fill) {
#ifdef __GLIBC__
        mallopt(M_PERTURB, int(m_fill ^ 0xFFu)); // malloc fills with perturb ^ 0xFF (a fill of 0xFF: off)
        // Larger blocks, 2 KB .. 80 KB (below the default mmap threshold of 128 KB), filled and freed, so
        // the bins hold the fill too (what realloc grows into in place). Once: releasing them trims the
        // heap, and growing it again costs page faults.
        void* blocks[10];
        size_t size = 2048;
        for (void*& p : blocks) {
            p = std::malloc(size);
            if (p) std::memset(p, m_fill, size);
            size = size * 3 / 2;
        }
        for (void* p : blocks)
            std::free(p);
#endif
        refill();
    }
    ~HeapFill() {
#ifdef __GLIBC__
        mallopt(M_PERTURB, 0);
#endif
    }
    HeapFill(const HeapFill&) = delete;
    HeapFill& operator=(const HeapFill&) = delete;

#ifdef __GLIBC__
    static constexpr bool kAvailable = true;
#else
    static constexpr bool kAvailable = false;
#endif

    // Fills the per-thread cache again (some 15 us).
    void refill() const {
#ifdef __GLIBC__
        constexpr int kPerSize = 8; // one more than the cache holds
        void* chunks[kPerSize];
        for (size_t size = 16; size <= 1040; size += 16) { // one request per cache size class
            for (void*& p : chunks) {
                p = std::malloc(size);
                if (p) std::memset(p, m_fill, malloc_usable_size(p));
            }
            for (void* p : chunks)
                std::free(p);
        }
#endif
    }

private:
    uint8_t m_fill;
};

// One render of a parameter set, as a render process sends it back.
struct Render {
    std::string parameters; // "defaults", "all minimum", "all maximum", "random set 1" ...
    uint32_t channels = 0;
    std::vector<float> samples; // runSequence's layout
};

std::string encodeRenders(const std::vector<Render>& renders) {
    std::string out;
    const auto put = [&](const void* data, size_t size) { out.append(static_cast<const char*>(data), size); };
    for (const Render& r : renders) {
        const uint64_t nameSize = r.parameters.size(), count = r.samples.size();
        put(&nameSize, sizeof nameSize);
        put(r.parameters.data(), r.parameters.size());
        put(&r.channels, sizeof r.channels);
        put(&count, sizeof count);
        put(r.samples.data(), r.samples.size() * sizeof(float));
    }
    return out;
}

std::vector<Render> decodeRenders(const std::string& bytes) {
    std::vector<Render> renders;
    size_t at = 0;
    const auto get = [&](void* data, size_t size) {
        if (bytes.size() - at < size) fail("a render process sent a truncated result");
        std::memcpy(data, bytes.data() + at, size);
        at += size;
    };
    while (at < bytes.size()) {
        Render r;
        uint64_t nameSize = 0, count = 0;
        get(&nameSize, sizeof nameSize);
        if (nameSize > 256) fail("a render process sent a malformed result");
        r.parameters.resize(size_t(nameSize));
        get(r.parameters.data(), r.parameters.size());
        get(&r.channels, sizeof r.channels);
        get(&count, sizeof count);
        if (count > (bytes.size() - at) / sizeof(float)) fail("a render process sent a truncated result");
        r.samples.resize(size_t(count));
        get(r.samples.data(), r.samples.size() * sizeof(float));
        renders.push_back(std::move(r));
    }
    return renders;
}

struct DeterminismRun {
    uint64_t inputSeed = 0; // the input and the MIDI (runSequence)
    uint64_t paramSeed = 0; // the random parameter sets
    int randomSets = 1;
    int blocks = 16; // of runSequence; half as many for a parameter alone at an extreme
};

struct ParamSet {
    std::string name;
    std::vector<std::pair<uint32_t, double>> values; // the others at their defaults
    int blocks = 0;
};

// The defaults, all at minimum, all at maximum, each alone at its minimum and at its maximum (an extreme
// of one parameter may matter only while the others keep their defaults: mda JX10 reads memory it never
// wrote with Vibrato below 0.5, and only hears it while OSC Mix is above 0), then run.randomSets seeded
// random sets. Stepped parameters take whole values; bypass parameters stay at their default (off).
std::vector<ParamSet> parameterSets(const std::vector<ParamDesc>& all, const DeterminismRun& run) {
    std::vector<const ParamDesc*> params;
    for (const ParamDesc& p : all)
        if (!(p.flags & SEGUE_PARAM_BYPASS)) params.push_back(&p);
    std::vector<ParamSet> sets{{"defaults", {}, run.blocks}};
    if (params.empty()) return sets;
    // Whole values inside the range (a stepped range without one: its bounds, as the params test says).
    const auto whole = [](const ParamDesc& p) {
        return p.stepped() && std::ceil(p.minValue) <= std::floor(p.maxValue);
    };
    const auto low = [&](const ParamDesc& p) { return whole(p) ? std::ceil(p.minValue) : p.minValue; };
    const auto high = [&](const ParamDesc& p) { return whole(p) ? std::floor(p.maxValue) : p.maxValue; };
    ParamSet minimum{"all minimum", {}, run.blocks}, maximum{"all maximum", {}, run.blocks};
    for (const ParamDesc* p : params) {
        minimum.values.emplace_back(p->id, low(*p));
        maximum.values.emplace_back(p->id, high(*p));
    }
    sets.push_back(std::move(minimum));
    sets.push_back(std::move(maximum));
    if (params.size() > 1)
        for (const ParamDesc* p : params)
            for (const bool atMinimum : {true, false}) {
                const double v = atMinimum ? low(*p) : high(*p);
                if (v != p->defaultValue)
                    sets.push_back({"'" + p->name + "' at " + (atMinimum ? "minimum" : "maximum") +
                                        ", the others at their defaults",
                                    {{p->id, v}},
                                    std::max(4, run.blocks / 2)});
            }
    std::mt19937_64 random(run.paramSeed);
    for (int k = 1; k <= run.randomSets; ++k) {
        ParamSet set{"random set " + std::to_string(k), {}, run.blocks};
        for (const ParamDesc* p : params) {
            std::uniform_real_distribution<double> u(p->minValue, p->maxValue);
            const double v = u(random);
            set.values.emplace_back(p->id, whole(*p) ? std::clamp(std::round(v), low(*p), high(*p)) : v);
        }
        sets.push_back(std::move(set));
    }
    return sets;
}

// In a render process: the library opened, and a fresh instance made, activated and run offline
// (SEGUE_PROCESS_OFFLINE: an LV2 plug-in's worker runs inline) for each parameter set, on a heap filled
// with `fill` all along, and with the stack below activate() and each process() filled with it too.
std::vector<Render> renderParameterSets(const Context& c, uint8_t fill, const DeterminismRun& run) {
    HeapFill heap(fill);
    const std::shared_ptr<PluginLibrary> library = Harness::openLibrary(c.path);
    std::vector<ParamSet> sets;
    std::vector<Render> renders;
    for (size_t k = 0; k == 0 || k < sets.size(); ++k) {
        // Before each step: what was freed since (by the last instance, by the host) sits at the front of
        // the caches with the bytes it was last given, the same in every render process.
        if (k > 0) heap.refill();
        Harness h(library, c.id);
        if (k == 0) sets = parameterSets(h.instance().params(), run);
        h.instance().setParams(sets[k].values); // applied on activation
        h.fillStackBeforeCalls(fill);
        heap.refill();
        h.activate(48000.0, kSequenceFrames, RenderMode::Offline); // where Segue promises the same output
        heap.refill();
        Render r;
        r.parameters = sets[k].name;
        r.samples = runSequence(h, run.inputSeed, sets[k].blocks);
        r.channels = uint32_t(h.out().size());
        renders.push_back(std::move(r));
    }
    return renders;
}

// The render processes of the determinism test, children of the test's process. They are forked one
// after the other with nothing allocated in between, so each starts from the same copy of the test's
// process (the same heap layout, so the same addresses for the plug-in: only the fill differs). Killed
// with the test's process (a hang in one of them is the test's timeout) or when this object goes.
class RenderProcesses {
public:
    static constexpr size_t kMax = 4;
    RenderProcesses() = default;
    RenderProcesses(const RenderProcesses&) = delete;
    RenderProcesses& operator=(const RenderProcesses&) = delete;
    ~RenderProcesses() {
        for (size_t i = 0; i < m_count; ++i) {
            if (m_fds[i] >= 0) close(m_fds[i]);
            if (m_pids[i] > 0) {
                kill(m_pids[i], SIGKILL);
                waitpid(m_pids[i], nullptr, 0);
            }
        }
    }

    // Forks one process per fill; each writes "P" and body(fill), or "F" and why it failed.
    void start(const uint8_t* fills, size_t count, const std::function<std::string(uint8_t)>& body) {
        const pid_t parent = getpid();
        std::fflush(stdout);
        std::fflush(stderr);
        for (size_t i = 0; i < count && i < kMax; ++i) {
            int fds[2];
            if (pipe(fds) != 0) fail("pipe() failed");
            const pid_t pid = fork();
            if (pid < 0) {
                close(fds[0]);
                close(fds[1]);
                fail("fork() failed");
            }
            if (pid == 0) {
                close(fds[0]);
                for (size_t j = 0; j < m_count; ++j)
                    close(m_fds[j]);
#ifdef __linux__
                prctl(PR_SET_PDEATHSIG, SIGKILL);
                if (getppid() != parent) _exit(1);
#endif
                std::string line;
                try {
                    line = "P" + body(fills[i]);
                } catch (const Failure& f) {
                    line = "F" + f.reason;
                } catch (const std::exception& e) {
                    line = std::string("Fexception: ") + e.what();
                } catch (...) {
                    line = "Funknown exception";
                }
                size_t written = 0;
                while (written < line.size()) {
                    const ssize_t n = write(fds[1], line.data() + written, line.size() - written);
                    if (n < 0 && errno == EINTR) continue;
                    if (n <= 0) break;
                    written += size_t(n);
                }
                close(fds[1]);
                _exit(0);
            }
            close(fds[1]);
            m_pids[m_count] = pid;
            m_fds[m_count] = fds[0];
            ++m_count;
        }
    }

    // Waits for process i: what its body returned, or fail() with its reason.
    std::string result(size_t i) {
        std::string text;
        char buffer[65536];
        for (;;) {
            const ssize_t n = read(m_fds[i], buffer, sizeof buffer);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) break;
            text.append(buffer, size_t(n));
        }
        close(m_fds[i]);
        m_fds[i] = -1;
        int status = 0;
        while (waitpid(m_pids[i], &status, 0) < 0 && errno == EINTR) {
        }
        m_pids[i] = 0;
        if (WIFSIGNALED(status)) fail(signalDescription(WTERMSIG(status)));
        if (!text.empty() && text[0] == 'F') fail(text.substr(1));
        if (text.empty() || text[0] != 'P')
            fail("a render process exited with status " + std::to_string(WEXITSTATUS(status)) +
                 " and no result");
        return text.substr(1);
    }

private:
    pid_t m_pids[kMax] = {};
    int m_fds[kMax] = {-1, -1, -1, -1};
    size_t m_count = 0;
};

std::string hexByte(uint8_t b) {
    char text[8];
    std::snprintf(text, sizeof text, "0x%02x", unsigned(b));
    return text;
}

// Fails when `b` is not bit for bit `a`, saying where and by how much. `sameFill`: both rendered on memory
// filled alike, so what differs is not the memory.
void compareRenders(const std::vector<Render>& a, const std::vector<Render>& b, const std::string& heaps,
                    bool sameFill) {
    const std::string who = "two instances " + heaps;
    if (a.size() != b.size())
        fail(who + " rendered " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
             " parameter sets");
    for (size_t k = 0; k < a.size(); ++k) {
        const Render &x = a[k], &y = b[k];
        const std::string set = " (parameters: " + x.parameters + ")";
        if (x.parameters != y.parameters || x.channels != y.channels || x.samples.size() != y.samples.size())
            fail(who + " rendered different shapes" + set);
        if (x.samples.empty() ||
            std::memcmp(x.samples.data(), y.samples.data(), x.samples.size() * sizeof(float)) == 0)
            continue;
        // The largest difference (NaN against a number counts as the largest), else the first that differs
        // only in its bits (a signed zero, a NaN's payload).
        size_t at = x.samples.size(), first = x.samples.size();
        double worst = 0.0;
        bool worstNaN = false;
        for (size_t i = 0; i < x.samples.size(); ++i) {
            if (std::memcmp(&x.samples[i], &y.samples[i], sizeof(float)) == 0) continue;
            if (first == x.samples.size()) first = i;
            const double d = std::fabs(double(x.samples[i]) - double(y.samples[i]));
            if (std::isnan(d)) {
                if (!worstNaN && !(std::isnan(x.samples[i]) && std::isnan(y.samples[i])))
                    worstNaN = true, at = i;
            } else if (!worstNaN && d > worst) {
                worst = d, at = i;
            }
        }
        if (at == x.samples.size()) at = first;
        const size_t channels = std::max<size_t>(x.channels, 1), perBlock = kSequenceFrames * channels;
        const size_t channel = at % perBlock / kSequenceFrames;
        const size_t frame = at / perBlock * kSequenceFrames + at % kSequenceFrames;
        const std::string by = worstNaN
                                   ? "differ (NaN against " +
                                         fmt(std::isnan(x.samples[at]) ? y.samples[at] : x.samples[at]) + ")"
                               : worst > 0.0 ? "differ by " + fmt(worst)
                                             : "differ in their bits (" + fmt(x.samples[at], 9) +
                                                   " against " + fmt(y.samples[at], 9) + ")";
        const std::string where = who + " " + by + " at frame " + std::to_string(frame) + " of channel " +
                                  std::to_string(channel) + set;
        if (sameFill)
            fail(where +
                 ": the output depends on something other than the input, the MIDI and the parameters "
                 "(time, threads or a random source)");
        fail(where + ": the plug-in reads memory it never wrote");
    }
}

void testDeterminism(Context& c) {
    // The first fill twice (the same memory twice gives the same render, else the difference is not the
    // memory's), then bytes whose readings are far from 0 and from each other without being extreme (a
    // tiny or huge value may vanish in a sum or saturate as well as 0): 0x40404040 is 3.0f, 32.5 as a
    // double, a positive integer, 0xC0C0C0C0 is -6.0f, -8577.5, a negative integer.
    constexpr uint8_t kFills[RenderProcesses::kMax] = {0x00, 0x00, 0x40, 0xC0};
    const size_t runs = c.strictness >= 5 ? 4 : 3;
    const std::string memory = HeapFill::kAvailable ? "heaps and stacks" : "stacks";
    DeterminismRun run;
    run.inputSeed = c.random();
    run.paramSeed = c.random();
    run.randomSets = 1 + c.strictness / 3;
    run.blocks = 6 + c.strictness;
    const std::function<std::string(uint8_t)> body = [&](uint8_t fill) {
        return encodeRenders(renderParameterSets(c, fill, run));
    };
    RenderProcesses processes;
    processes.start(kFills, runs, body);
    std::vector<std::vector<Render>> renders;
    for (size_t i = 0; i < runs; ++i)
        renders.push_back(decodeRenders(processes.result(i)));
    for (size_t i = 1; i < runs; ++i) {
        const bool sameFill = kFills[i] == kFills[0];
        compareRenders(renders[0], renders[i],
                       sameFill ? "on " + memory + " filled alike (" + hexByte(kFills[0]) + ")"
                                : "on differently filled " + memory + " (" + hexByte(kFills[0]) + " and " +
                                      hexByte(kFills[i]) + ")",
                       sameFill);
    }
    c.note = std::to_string(renders[0].size()) + " parameter sets, bit-identical on " + memory +
             " filled with " + hexByte(kFills[0]) + " (twice)";
    for (size_t i = 2; i < runs; ++i)
        c.note += (i + 1 == runs ? " and " : ", ") + hexByte(kFills[i]);
    if (!HeapFill::kAvailable) c.note += " (filling the heap needs glibc)";
}

void testMidi(Context& c) {
    Harness h(c.path, c.id);
    h.activate(48000.0, 1024);
    std::uniform_int_distribution<int> byte(0, 255), data(0, 127), kind(0, 11), frameOf(0, 1023), ch(0, 15);
    OutputCheck check;
    const int blocks = 40 + 20 * c.strictness;
    for (int b = 0; b < blocks; ++b) {
        const uint32_t frames = randomBlock(c.random, 1024);
        std::uniform_int_distribution<int> frameIn(0, int(frames) - 1);
        fillInput(h, Signal::Noise, frames, c.random);
        EventList events;
        for (int e = 0; e < 8; ++e) {
            const uint32_t f = uint32_t(frameIn(c.random));
            const uint8_t chan = uint8_t(ch(c.random));
            switch (kind(c.random)) {
            case 0:
                events.midi(f, 0x80 | chan, uint8_t(data(c.random)), 0);
                break; // note-off, maybe without note-on
            case 1:
            case 2:
                events.midi(f, 0x90 | chan, uint8_t(data(c.random)), uint8_t(data(c.random)));
                break; // note-on (velocity 0 = off)
            case 3:
                events.midi(f, 0x90 | chan, 60, 100);
                events.midi(f, 0x90 | chan, 60, 100);
                break; // the same note twice
            case 4:
                events.midi(f, 0xB0 | chan, 64, uint8_t(data(c.random) >= 64 ? 127 : 0));
                break; // sustain
            case 5:
                events.midi(f, 0xB0 | chan, uint8_t(data(c.random)), uint8_t(data(c.random)));
                break;
            case 6:
                events.midi(f, 0xE0 | chan, uint8_t(data(c.random)), uint8_t(byte(c.random) & 1 ? 127 : 0));
                break;
            case 7:
                events.midi(f, 0xC0 | chan, uint8_t(data(c.random)), 0);
                break;
            case 8:
                events.midi(f, 0xA0 | chan, uint8_t(data(c.random)), uint8_t(data(c.random)));
                break;
            case 9:
                events.midi(f, 0xD0 | chan, uint8_t(data(c.random)), 0);
                break;
            case 10:
                events.midi(f, uint8_t(byte(c.random)), uint8_t(byte(c.random)), uint8_t(byte(c.random)));
                break; // garbage
            default:
                events.midi(f, 0xB0 | chan, 123, 0);
                break; // all notes off
            }
        }
        events.sort();
        h.process(frames, events, false);
        for (auto& o : h.out())
            check.add(o.data(), frames);
    }
    check.require("random MIDI");
    // All sound off on every channel, then silence: an instrument must fall silent at once.
    EventList off;
    for (int chan = 0; chan < 16; ++chan) {
        off.midi(0, uint8_t(0xB0 | chan), 64, 0);
        off.midi(0, uint8_t(0xB0 | chan), 123, 0);
        off.midi(0, uint8_t(0xB0 | chan), 120, 0);
    }
    fillInput(h, Signal::Silence, 1024, c.random);
    h.process(1024, off, true);
    if (h.instrument()) {
        EventList none;
        for (int b = 0; b < 4; ++b)
            h.process(1024, none, true);
        float peak = 0.0f;
        for (auto& o : h.out())
            for (uint32_t i = 0; i < 1024; ++i)
                peak = std::max(peak, std::fabs(o[i]));
        if (peak > 1e-5f)
            fail("still sounding (peak " + fmt(20 * std::log10(peak)) +
                 " dBFS) 85 ms after all sound off (CC 120)");
    }
}

void testParamFuzz(Context& c) {
    Harness h(c.path, c.id);
    std::vector<ParamDesc> params;
    for (const ParamDesc& p : h.instance().params())
        if (p.flags & SEGUE_PARAM_AUTOMATABLE) params.push_back(p);
    if (params.empty()) {
        c.note = "no automatable parameter";
        return;
    }
    h.activate(48000.0, 2048);
    std::uniform_int_distribution<size_t> pick(0, params.size() - 1);
    std::uniform_real_distribution<double> unit(-0.1, 1.1);
    OutputCheck check;
    const int blocks = 10 + 10 * c.strictness;
    for (int b = 0; b < blocks; ++b) {
        const uint32_t frames = randomBlock(c.random, 2048);
        fillInput(h, Signal::Noise, frames, c.random);
        EventList events;
        for (uint32_t f = 0; f < frames; ++f) { // a change on every frame, values beyond the range included
            const ParamDesc& p = params[pick(c.random)];
            events.param(f, p.id, p.minValue + unit(c.random) * (p.maxValue - p.minValue));
        }
        if (h.instrument()) {
            EventList notes;
            randomNotes(notes, frames, c.random, 4);
            events.events.insert(events.events.end(), notes.events.begin(), notes.events.end());
            events.sort();
        }
        h.process(frames, events, false);
        for (auto& o : h.out())
            check.add(o.data(), frames);
    }
    check.require("parameters changed on every frame",
                  1e4f); // +80 dBFS: extreme settings may be loud, not unbounded
    c.note = std::to_string(params.size()) + " parameters";
}

void testState(Context& c) {
    Harness a(c.path, c.id), b(c.path, c.id);
    Result<std::string> s1 = a.instance().saveState();
    if (!s1) fail(s1.error().message);
    if (s1->empty()) {
        c.note = "no state";
        return;
    }
    if (Result<void> r = b.instance().loadState(*s1); !r)
        fail("loading its own default state: " + r.error().message);
    Result<std::string> s2 = b.instance().saveState();
    if (!s2 || *s2 != *s1) fail("save, load, save of the defaults gives other bytes");
    // Random values.
    std::vector<std::pair<uint32_t, double>> values;
    for (const ParamDesc& p : a.instance().params()) {
        std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
        values.emplace_back(p.id, p.stepped() ? std::round(u(c.random)) : u(c.random));
    }
    a.instance().setParams(values);
    a.activate(48000.0, 512); // flushed values are applied on activation
    Result<std::string> s3 = a.instance().saveState();
    Harness d(c.path, c.id);
    if (!s3 || !d.instance().loadState(*s3)) fail("loading a state with random parameter values failed");
    Result<std::string> s4 = d.instance().saveState();
    if (!s4 || *s4 != *s3) fail("save, load, save with random parameter values gives other bytes");
    for (const auto& [id, v] : values) {
        Result<double> got = d.instance().paramValue(id);
        Result<double> want = a.instance().paramValue(id);
        if (!got || !want || *got != *want)
            fail("parameter " + std::to_string(id) + " did not survive the state");
    }
    // Garbage: nothing of it may be accepted, and the instance keeps working.
    Harness g(c.path, c.id);
    std::vector<std::string> garbage{"", std::string(1, '\0'), "garbage", std::string(7, '\xff')};
    std::uniform_int_distribution<int> byte(0, 255);
    for (int i = 0; i < 4 + c.strictness; ++i) {
        std::string r(size_t(1 + byte(c.random) * (1 + i * 8)), '\0');
        for (char& ch : r)
            ch = char(byte(c.random));
        garbage.push_back(r);
    }
    const size_t cuts = c.strictness >= 8 ? s3->size() : std::min<size_t>(s3->size(), 16);
    for (size_t i = 0; i < cuts; ++i)
        garbage.push_back(s3->substr(0, c.strictness >= 8 ? i : i * s3->size() / cuts));
    for (const std::string& bytes : garbage)
        if (g.instance().loadState(bytes))
            fail("accepted a garbage state of " + std::to_string(bytes.size()) + " bytes");
    g.activate(48000.0, 512);
    OutputCheck check;
    for (int i = 0; i < 8; ++i) {
        fillInput(g, Signal::Noise, 512, c.random);
        EventList events;
        if (g.instrument()) randomNotes(events, 512, c.random, 3);
        g.process(512, events, false);
        for (auto& o : g.out())
            check.add(o.data(), 512);
    }
    check.require("after garbage states");
    // Loading while active reaches the audio thread.
    if (!g.instance().loadState(*s3)) fail("loading a valid state while active failed");
    c.note = std::to_string(s3->size()) + " bytes";
}

void testRealtime(Context& c) {
    if (!rt::g_interposed.load()) {
        c.note = "not checked: this program does not interpose malloc";
        return;
    }
    Harness h(c.path, c.id);
    h.activate(48000.0, 4096);
    std::vector<ParamDesc> params = h.instance().params();
    const long allocations = rt::g_allocations.load(), locks = rt::g_locks.load();
    for (int b = 0; b < 20 + 10 * c.strictness; ++b) {
        const uint32_t frames = randomBlock(c.random, 4096);
        fillInput(h, b % 3 == 2 ? Signal::Silence : Signal::Noise, frames, c.random);
        EventList events;
        events.events.reserve(64);
        randomNotes(events, frames, c.random, 4);
        for (int i = 0; i < 4 && !params.empty(); ++i) {
            const ParamDesc& p = params[size_t(c.random() % params.size())];
            std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
            events.param(uint32_t(c.random() % frames), p.id, u(c.random));
        }
        events.sort();
        h.process(frames, events, b % 3 == 2);
    }
    const long a = rt::g_allocations.load() - allocations, l = rt::g_locks.load() - locks;
    if (a > 0 || l > 0)
        fail(std::to_string(a) + " allocations and " + std::to_string(l) + " lock calls inside process()");
}

void testLatency(Context& c) {
    Harness h(c.path, c.id);
    if (h.instrument()) {
        c.note = "not applicable (instrument)";
        return;
    }
    h.activate(48000.0, 64);
    const uint32_t declared = h.instance().latencyFrames();
    const int64_t total = int64_t(declared) + 4096;
    std::vector<float> y;
    for (int64_t done = 0; done < total; done += 64) {
        for (auto& ch : h.in())
            std::fill(ch.begin(), ch.end(), 0.0f);
        if (done == 0)
            for (auto& ch : h.in())
                ch[0] = 0.5f;
        EventList none;
        h.process(64, none, done != 0);
        y.insert(y.end(), h.out()[0].begin(), h.out()[0].begin() + 64);
    }
    float peak = 0.0f;
    for (float v : y)
        peak = std::max(peak, std::isfinite(v) ? std::fabs(v) : 1e30f);
    if (!(peak > 0.0f) || peak >= 1e30f)
        fail(peak >= 1e30f ? "NaN or Inf in the impulse response" : "no output for an impulse");
    size_t measured = 0;
    while (measured < y.size() && std::fabs(y[measured]) <= 1e-3f * peak)
        ++measured;
    if (measured != declared)
        fail("declared latency " + std::to_string(declared) + " frames, measured impulse delay " +
             std::to_string(measured));
    c.note = std::to_string(declared) + " frames";
}

void testTail(Context& c) {
    Harness h(c.path, c.id);
    const double rate = 48000.0;
    h.activate(rate, 512);
    uint32_t tail = h.instance().tailFrames();
    if (tail == SEGUE_TAIL_INFINITE) {
        c.note = "infinite tail declared";
        return;
    }
    // Half a second of signal (noise, or notes for an instrument), then silence.
    for (int b = 0; b < int(rate / 2 / 512); ++b) {
        fillInput(h, Signal::Noise, 512, c.random);
        EventList events;
        if (h.instrument() && b == 0)
            for (int n = 0; n < 4; ++n)
                events.midi(0, 0x90, uint8_t(48 + 5 * n), 100);
        h.process(512, events, false);
    }
    tail = h.instance().tailFrames();
    EventList release;
    if (h.instrument()) { // instruments: the release after all notes off counts as the tail (10 s at most)
        release.midi(0, 0xB0, 123, 0);
        tail = std::max<uint32_t>(tail, uint32_t(10 * rate));
    }
    int64_t silentFrames = 0, sleptAt = -1;
    float latePeak = 0.0f;
    const int64_t limit = int64_t(tail) + 4 * 512;
    while (silentFrames < limit) {
        fillInput(h, Signal::Silence, 512, c.random);
        EventList none;
        const segue_process_status s = h.process(512, silentFrames == 0 ? release : none, true);
        for (auto& o : h.out())
            for (int i = 0; i < 512; ++i)
                if (silentFrames + i >= int64_t(tail)) latePeak = std::max(latePeak, std::fabs(o[size_t(i)]));
        silentFrames += 512;
        if (s == SEGUE_PROCESS_SLEEP) {
            sleptAt = silentFrames;
            break;
        }
    }
    if (latePeak > 1e-5f)
        fail("output at " + fmt(20 * std::log10(latePeak)) + " dBFS after the declared tail of " +
             std::to_string(tail) + " frames");
    if (sleptAt < 0)
        fail("did not return SEGUE_PROCESS_SLEEP within the tail (" + std::to_string(tail) +
             " frames) + 4 blocks");
    c.note = "tail " + std::to_string(tail) + " frames, asleep after " + std::to_string(sleptAt);
}

// ---- blocks: the same render whatever the split of frames into blocks -------------------------------

// The material of the blocks test: bursts of signal (noise for an effect, notes for an instrument) that
// each start after a silence long enough for the declared tail to pass (the plug-in goes to sleep), with
// seeded parameter changes inside the bursts; frames and events are absolute.
struct BlockMaterial {
    int64_t frames = 0;
    std::vector<std::vector<float>> input; // per input channel
    std::vector<AnyEvent> events;          // sorted by frame
    std::vector<int64_t> onsets;           // the first frame of each burst
};

BlockMaterial blockMaterial(Harness& h, int bursts, int64_t gapFrames, std::mt19937_64& random) {
    BlockMaterial m;
    const int64_t burstFrames = int64_t(0.3 * h.rate());
    m.frames = int64_t(bursts) * (burstFrames + gapFrames);
    m.input.assign(h.in().size(), std::vector<float>(size_t(m.frames), 0.0f));
    std::vector<const ParamDesc*> params;
    for (const ParamDesc& p : h.instance().params())
        if ((p.flags & SEGUE_PARAM_AUTOMATABLE) && !(p.flags & SEGUE_PARAM_BYPASS)) params.push_back(&p);
    EventList events;
    std::uniform_real_distribution<float> noise(-1.0f, 1.0f), level(0.05f, 0.6f);
    std::uniform_int_distribution<int64_t> inBurst(0, burstFrames - 1);
    std::uniform_int_distribution<int> note(36, 84), velocity(40, 127);
    for (int b = 0; b < bursts; ++b) {
        const int64_t start = int64_t(b) * (burstFrames + gapFrames);
        m.onsets.push_back(start);
        const float gain = level(random); // each burst at its own level: the compressor's gain moves
        for (auto& ch : m.input)
            for (int64_t i = 0; i < burstFrames; ++i)
                ch[size_t(start + i)] = gain * noise(random);
        if (h.instrument()) {
            // Three notes at the onset and two inside the burst, all released before its end.
            std::vector<uint8_t> notes;
            for (int n = 0; n < 5; ++n) {
                const uint8_t key = uint8_t(note(random));
                const int64_t at = n < 3 ? start + n : start + inBurst(random) / 2;
                events.midi(uint32_t(at), 0x90, key, uint8_t(velocity(random)));
                notes.push_back(key);
            }
            for (uint8_t key : notes)
                events.midi(uint32_t(start + burstFrames * 3 / 4 + inBurst(random) / 5), 0x80, key, 0);
        }
        // A parameter changed at a seeded frame of the burst's first half and set back to its default in
        // the second, before the notes end: the silence that follows has the declared tail (not one that
        // a long release or decay set on the way would have).
        for (int k = 0; k < 2 && !params.empty(); ++k) {
            const ParamDesc& p = *params[size_t(random() % params.size())];
            std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
            const double value = p.stepped() ? std::round(u(random)) : u(random);
            events.param(uint32_t(start + inBurst(random) / 2), p.id, value);
            events.param(uint32_t(start + burstFrames / 2 + inBurst(random) / 4), p.id, p.defaultValue);
        }
    }
    events.sort();
    m.events = std::move(events.events);
    return m;
}

// How a render splits its frames into blocks (1 .. 512 frames each).
struct BlockPattern {
    std::string name;                      // completes "blocks of ...": "512", "37", ...
    std::function<uint32_t(int64_t)> next; // the size of the block starting at a frame
};

// One render of the material through a fresh instance, split by `pattern`, the way the engine runs an
// insert: the input-silent flag exactly when the block's input is all zeros, and after
// SEGUE_PROCESS_SLEEP no call while the input stays silent and no event comes (the output is silence).
struct BlockRender {
    std::vector<std::vector<float>> output; // per output channel
    int sleeps = 0;                         // the times the plug-in went to sleep
};

BlockRender renderBlocks(const std::shared_ptr<PluginLibrary>& library, const std::string& id,
                         const BlockMaterial& m, const BlockPattern& pattern) {
    constexpr uint32_t kMaxFrames = 512;
    Harness h(library, id);
    h.activate(48000.0, kMaxFrames, RenderMode::Offline);
    BlockRender r;
    r.output.assign(h.out().size(), std::vector<float>(size_t(m.frames), 0.0f));
    bool asleep = false;
    size_t nextEvent = 0;
    EventList events;
    events.events.reserve(64);
    for (int64_t position = 0; position < m.frames;) {
        const uint32_t frames = uint32_t(std::min<int64_t>(
            std::clamp<uint32_t>(pattern.next(position), 1, kMaxFrames), m.frames - position));
        events.events.clear();
        for (; nextEvent < m.events.size() && m.events[nextEvent].header.frame < position + frames;
             ++nextEvent) {
            AnyEvent e = m.events[nextEvent];
            e.header.frame = uint32_t(int64_t(e.header.frame) - position);
            events.events.push_back(e);
        }
        bool silent = true;
        for (size_t c = 0; c < m.input.size(); ++c) {
            const float* from = m.input[c].data() + position;
            std::copy(from, from + frames, h.in()[c].begin());
            silent = silent && std::all_of(from, from + frames, [](float x) { return x == 0.0f; });
        }
        if (!(asleep && silent && events.events.empty())) {
            const segue_process_status status = h.process(frames, events, silent, position);
            if (status == SEGUE_PROCESS_SLEEP && !asleep) ++r.sleeps;
            asleep = status == SEGUE_PROCESS_SLEEP;
            for (size_t c = 0; c < r.output.size(); ++c)
                std::copy(h.out()[c].begin(), h.out()[c].begin() + frames, r.output[c].begin() + position);
        } // else: skipped, the output stays silent
        position += frames;
    }
    return r;
}

// The largest difference between two renders (NaN against a number is the largest; bits that differ
// without a difference, a signed zero, count as a difference of 0 at that frame).
struct BlockDifference {
    double worst = 0.0;
    bool differs = false, nan = false;
    int64_t frame = 0;
    size_t channel = 0;
};

BlockDifference compareBlockRenders(const BlockRender& a, const BlockRender& b) {
    BlockDifference d;
    for (size_t c = 0; c < a.output.size(); ++c)
        for (size_t i = 0; i < a.output[c].size(); ++i) {
            const float x = a.output[c][i], y = b.output[c][i];
            if (std::memcmp(&x, &y, sizeof x) == 0) continue;
            if (!d.differs) d.differs = true, d.frame = int64_t(i), d.channel = c;
            const double diff = std::fabs(double(x) - double(y));
            if (std::isnan(diff)) {
                if (!d.nan && !(std::isnan(x) && std::isnan(y)))
                    d.nan = true, d.frame = int64_t(i), d.channel = c;
            } else if (!d.nan && diff > d.worst) {
                d.worst = diff, d.frame = int64_t(i), d.channel = c;
            }
        }
    return d;
}

void testBlocks(Context& c) {
    constexpr double kRate = 48000.0;
    const std::shared_ptr<PluginLibrary> library = Harness::openLibrary(c.path);
    Harness probe(library, c.id);
    probe.activate(kRate, 512, RenderMode::Offline);
    const uint32_t tail = probe.instance().tailFrames();
    // Silences: the tail (plus a second of release for an instrument) and a second more, at most 2 .. 6 s
    // (strictness 1 .. 10). An infinite tail never sleeps: the cap.
    const double capSeconds = 1.6 + 0.44 * c.strictness;
    const double tailSeconds =
        tail == SEGUE_TAIL_INFINITE ? capSeconds : double(tail) / kRate + (probe.instrument() ? 1.0 : 0.0);
    const int64_t gapFrames = int64_t(std::min(tailSeconds + 1.0, capSeconds) * kRate);
    const int bursts = 3 + c.strictness / 5;
    const BlockMaterial material = blockMaterial(probe, bursts, gapFrames, c.random);

    std::vector<BlockPattern> patterns;
    patterns.push_back({"512", [](int64_t) { return 512u; }});
    patterns.push_back({"37", [](int64_t) { return 37u; }});
    std::mt19937_64 sizes(c.random());
    patterns.push_back({"random sizes 1..512", [&sizes](int64_t) { return randomBlock(sizes, 512); }});
    // Single frames from 0.2 s before the second onset (the plug-in asleep, then woken inside a block of
    // one frame) to 0.2 s after it.
    const int64_t second = material.onsets.size() > 1 ? material.onsets[1] : 0;
    const int64_t singleFrom = std::max<int64_t>(0, second - int64_t(0.2 * kRate)),
                  singleTo = second + int64_t(0.2 * kRate);
    patterns.push_back({"1 around the second onset and 512 elsewhere", [=](int64_t at) -> uint32_t {
                            if (at < singleFrom) return uint32_t(std::min<int64_t>(512, singleFrom - at));
                            return at < singleTo ? 1u : 512u;
                        }});

    const bool exact = c.strictness >= 8;
    const double tolerance = exact ? 0.0 : 1e-5;
    // Each pattern renders in a process forked from this one, all from the same state (as in the
    // determinism test): an instance made after another would find other memory, and a plug-in that
    // reads memory it never wrote would fail here for that, not for the split.
    static_assert(RenderProcesses::kMax >= 4);
    const uint8_t indices[RenderProcesses::kMax] = {0, 1, 2, 3};
    RenderProcesses processes;
    processes.start(indices, patterns.size(), [&](uint8_t k) {
        const BlockRender r = renderBlocks(library, c.id, material, patterns[k]);
        Render flat{std::to_string(r.sleeps), uint32_t(r.output.size()), {}};
        for (const std::vector<float>& channel : r.output)
            flat.samples.insert(flat.samples.end(), channel.begin(), channel.end());
        return encodeRenders({flat});
    });
    const auto collect = [&](size_t k) {
        const std::vector<Render> flat = decodeRenders(processes.result(k));
        if (flat.size() != 1 || flat[0].channels == 0) fail("a render process sent no render");
        BlockRender r;
        r.sleeps = std::stoi(flat[0].parameters);
        const size_t frames = flat[0].samples.size() / flat[0].channels;
        for (uint32_t ch = 0; ch < flat[0].channels; ++ch)
            r.output.emplace_back(flat[0].samples.begin() + long(ch * frames),
                                  flat[0].samples.begin() + long((ch + 1) * frames));
        return r;
    };
    const BlockRender reference = collect(0);
    double worst = 0.0;
    for (size_t k = 1; k < patterns.size(); ++k) {
        const BlockRender render = collect(k);
        const BlockDifference d = compareBlockRenders(render, reference);
        const std::string which = "blocks of " + patterns[k].name + " and of " + patterns[0].name;
        const std::string where =
            " at frame " + std::to_string(d.frame) + " of channel " + std::to_string(d.channel);
        const std::string why = ": the output depends on how frames are split into blocks (a sleep or reset "
                                "at a block boundary, or a block-rate control update)";
        if (d.nan) fail(which + " differ (NaN against a number)" + where + why);
        if (d.differs && (exact || d.worst > tolerance))
            fail(which +
                 (d.worst > 0.0 ? " differ by " + fmt(d.worst) : std::string(" differ in their bits")) +
                 where + why);
        worst = std::max(worst, d.worst);
    }
    std::string names;
    for (size_t k = 0; k < patterns.size(); ++k)
        names += (k == 0 ? "" : k + 1 == patterns.size() ? " and " : ", ") + patterns[k].name;
    c.note = "blocks of " + names + ": " + std::to_string(bursts) + " bursts over " +
             fmt(double(material.frames) / kRate, 3) + " s, asleep " + std::to_string(reference.sleeps) +
             " times; " + (worst == 0.0 ? std::string("bit-identical") : "worst difference " + fmt(worst));
}

// The raw entry of a library, for the tests that call it directly.
const segue_plugin_entry_t* rawEntry(const std::string& path) {
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        fail(std::string("dlopen(RTLD_NOW): ") + (why ? why : "?"));
    }
    const auto* entry = static_cast<const segue_plugin_entry_t*>(dlsym(handle, SEGUE_PLUGIN_ENTRY_SYMBOL));
    if (!entry) fail("no symbol segue_plugin_entry");
    return entry; // the child exits soon: never closed
}

void testUnknownIds(Context& c) {
    const segue_plugin_entry_t* entry = rawEntry(c.path);
    if (!segue_version_is_compatible(entry->abi) || !entry->init(c.path.c_str())) fail("entry init failed");
    if (entry->get_factory("segue.no-such-factory/1")) fail("get_factory of an unknown id is not NULL");
    if (entry->get_factory("segue.plugin-factory/999"))
        fail("get_factory of an unknown revision is not NULL");
    const auto* f = static_cast<const segue_plugin_factory*>(entry->get_factory(SEGUE_PLUGIN_FACTORY_ID));
    if (!f) fail("no plug-in factory");
    const uint32_t count = f->get_plugin_count(f);
    if (f->get_plugin_descriptor(f, count)) fail("get_plugin_descriptor(count) is not NULL");
    if (f->get_plugin_descriptor(f, count + 1000)) fail("get_plugin_descriptor(count + 1000) is not NULL");
    segue_host host{};
    host.abi = SEGUE_PLUGIN_VERSION_INIT;
    host.name = host.vendor = host.version = "validator";
    host.get_extension = [](const segue_host*, const char*) -> const void* { return nullptr; };
    host.request_restart = [](const segue_host*) {};
    host.request_process = [](const segue_host*) {};
    if (f->create_plugin(f, &host, "org.segue.validator.no-such-plugin"))
        fail("create_plugin of an unknown id is not NULL");
    if (f->create_plugin(f, &host, "")) fail("create_plugin of \"\" is not NULL");
    for (uint32_t i = 0; i < count; ++i) {
        const segue_plugin_descriptor* d = f->get_plugin_descriptor(f, i);
        const segue_plugin* p = d ? f->create_plugin(f, &host, d->id) : nullptr;
        if (!p) fail(std::string("create_plugin of its own id '") + (d ? d->id : "?") + "' gave NULL");
        if (!p->init(p)) fail("init failed");
        for (const char* id : {"segue.no-such-extension/1", "segue.params/999", "", "segue.params"})
            if (p->get_extension(p, id)) fail(std::string("get_extension(\"") + id + "\") is not NULL");
        p->destroy(p);
    }
    entry->deinit();
}

void testScanTime(Context& c) {
    const auto start = Clock::now();
    {
        Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(c.path);
        if (!library) fail(library.error().message);
        (void)(*library)->describe();
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const double limit = c.strictness >= 8 ? 100.0 : 250.0;
    if (ms > limit) fail("load, list and unload took " + fmt(ms) + " ms (limit " + fmt(limit) + " ms)");
    c.note = fmt(ms, 3) + " ms";
}

using TestFunction = void (*)(Context&);
const std::map<std::string, TestFunction>& testFunctions() {
    static const std::map<std::string, TestFunction> functions{{"scan-time", &testScanTime},
                                                               {"unknown-ids", &testUnknownIds},
                                                               {"descriptor", &testDescriptor},
                                                               {"params", &testParams},
                                                               {"process", &testProcess},
                                                               {"reset", &testReset},
                                                               {"determinism", &testDeterminism},
                                                               {"midi", &testMidi},
                                                               {"param-fuzz", &testParamFuzz},
                                                               {"state", &testState},
                                                               {"realtime", &testRealtime},
                                                               {"latency", &testLatency},
                                                               {"tail", &testTail},
                                                               {"blocks", &testBlocks}};
    return functions;
}

// ---- the parent's side ------------------------------------------------------------------------------

// Runs `body` in a child; its result line comes back through a pipe. `body` returns "P note" or "F why".
TestResult runInChild(const std::string& plugin, const std::string& test, double timeoutSeconds,
                      const std::function<std::string()>& body) {
    TestResult result;
    result.plugin = plugin;
    result.test = test;
    int fds[2];
    if (pipe(fds) != 0) {
        result.reason = "pipe() failed";
        return result;
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const auto start = Clock::now();
    const pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        result.reason = "fork() failed";
        return result;
    }
    if (pid == 0) {
        close(fds[0]);
        // The default action for the crash signals: a handler of the program running the validator (a test
        // framework's, a crash reporter's) must not turn the plug-in's crash into an ordinary exit.
        for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS})
            ::signal(sig, SIG_DFL);
        std::string line;
        try {
            line = body();
        } catch (const Failure& f) {
            line = "F " + f.reason;
        } catch (const std::exception& e) {
            line = std::string("F exception: ") + e.what();
        } catch (...) {
            line = "F unknown exception";
        }
        line += "\n";
        ssize_t written = 0;
        while (written < ssize_t(line.size())) {
            const ssize_t n = write(fds[1], line.data() + written, line.size() - size_t(written));
            if (n <= 0) break;
            written += n;
        }
        close(fds[1]);
        _exit(0);
    }
    close(fds[1]);
    std::string text;
    bool timedOut = false;
    for (;;) {
        const double left = timeoutSeconds - std::chrono::duration<double>(Clock::now() - start).count();
        if (left <= 0.0) {
            timedOut = true;
            break;
        }
        pollfd p{fds[0], POLLIN, 0};
        const int ready = poll(&p, 1, int(std::min(left, 1.0) * 1000.0) + 1);
        if (ready < 0 && errno == EINTR) continue;
        if (ready <= 0) continue;
        char buffer[4096];
        const ssize_t n = read(fds[0], buffer, sizeof buffer);
        if (n <= 0) break;
        text.append(buffer, size_t(n));
    }
    close(fds[0]);
    int status = 0;
    if (timedOut) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        result.reason = "timed out after " + fmt(timeoutSeconds) + " s";
    } else {
        waitpid(pid, &status, 0);
        if (WIFSIGNALED(status))
            result.reason = signalDescription(WTERMSIG(status));
        else if (text.size() >= 2 && text[0] == 'P')
            result.passed = true, result.reason = text.substr(2);
        else if (text.size() >= 2 && text[0] == 'F')
            result.reason = text.substr(2);
        else
            result.reason = "the test process exited with status " + std::to_string(WEXITSTATUS(status)) +
                            " and no result";
    }
    while (!result.reason.empty() && result.reason.back() == '\n')
        result.reason.pop_back();
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
}

std::string findProbe(const ValidateOptions& options) {
    namespace fs = std::filesystem;
    if (!options.probeExecutable.empty()) return options.probeExecutable;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path probe = self.parent_path() / "segue-plugin-probe";
        if (fs::exists(probe, ec)) return probe.string();
    }
#ifdef SEGUE_PLUGIN_PROBE_PATH
    if (fs::exists(SEGUE_PLUGIN_PROBE_PATH, ec)) return SEGUE_PLUGIN_PROBE_PATH;
#endif
    return {};
}

// `load`: the probe program dlopens the library in a process of its own (exec: nothing else loaded).
TestResult runLoad(const ValidateOptions& options, const std::string& label) {
    const std::string probe = findProbe(options);
    if (probe.empty()) {
        TestResult r = runInChild(label, "load", options.timeoutSeconds, [&] {
            (void)rawEntry(options.path);
            return std::string("P in a forked child (segue-plugin-probe not found)");
        });
        return r;
    }
    return runInChild(label, "load", options.timeoutSeconds, [&]() -> std::string {
        int fds[2];
        if (pipe(fds) != 0) return "F pipe() failed";
        const pid_t pid = fork();
        if (pid == 0) {
            dup2(fds[1], STDOUT_FILENO);
            dup2(fds[1], STDERR_FILENO);
            close(fds[0]);
            execl(probe.c_str(), probe.c_str(), options.path.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        close(fds[1]);
        std::string out;
        char buffer[1024];
        ssize_t n;
        while ((n = read(fds[0], buffer, sizeof buffer)) > 0)
            out.append(buffer, size_t(n));
        close(fds[0]);
        int status = 0;
        waitpid(pid, &status, 0);
        while (!out.empty() && (out.back() == '\n' || out.back() == '\r'))
            out.pop_back();
        if (WIFSIGNALED(status)) return "F " + signalDescription(WTERMSIG(status)) + " while loading";
        if (WEXITSTATUS(status) != 0) return "F " + (out.empty() ? "the probe failed" : out);
        return "P " + out;
    });
}

} // namespace

const std::vector<std::string>& validatorTests() {
    return kTests;
}

// An LV2 plug-in ("lv2:<URI>"): the battery runs on the bridge library segue-lv2.so with SEGUE_LV2_ONLY set,
// so each child loads the bridge, which lists that plug-in alone (and its `load` test dlopens the plug-in's
// binary with RTLD_NOW in the probe's clean process).
static Result<ValidateReport> validateLv2(const ValidateOptions& options) {
    ValidateOptions bridged = options;
    bridged.id = options.path;
    bridged.path.clear();
    std::error_code ec;
    for (const std::string& folder : PluginRegistry::searchPaths())
        if (bridged.path.empty() && std::filesystem::is_regular_file(folder + "/" + lv2::kModuleName, ec))
            bridged.path = folder + "/" + lv2::kModuleName;
    if (bridged.path.empty())
        return makeError(ErrorCode::FileNotFound, options.path + ": the LV2 bridge " + lv2::kModuleName +
                                                      " is not on the plug-in search path");
    const char* previous = std::getenv(lv2::kOnlyEnv);
    const std::string saved = previous ? previous : "";
    setenv(lv2::kOnlyEnv, options.path.c_str(), 1);
    Result<ValidateReport> report = validatePlugins(bridged);
    if (previous)
        setenv(lv2::kOnlyEnv, saved.c_str(), 1);
    else
        unsetenv(lv2::kOnlyEnv);
    if (report)
        for (TestResult& r : report->results)
            r.plugin = options.path;
    return report;
}

Result<ValidateReport> validatePlugins(const ValidateOptions& options) {
    if (options.path.rfind(lv2::kIdPrefix, 0) == 0) return validateLv2(options);
    if (options.strictness < 1 || options.strictness > 10)
        return makeError(ErrorCode::InvalidArgument,
                         "--strictness: expected 1..10, found " + std::to_string(options.strictness));
    for (const std::string& t : options.only)
        if (std::find(kTests.begin(), kTests.end(), t) == kTests.end())
            return makeError(ErrorCode::InvalidArgument, "unknown test '" + t + "'");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options.path, ec))
        return makeError(ErrorCode::FileNotFound,
                         options.path + ": expected a plug-in library (a file), found none");
    const auto wanted = [&](const std::string& t) {
        return options.only.empty() ||
               std::find(options.only.begin(), options.only.end(), t) != options.only.end();
    };
    const std::string label = std::filesystem::path(options.path).filename().string();
    ValidateReport report;
    if (wanted("load")) {
        report.results.push_back(runLoad(options, label));
        if (!report.results.back().passed) return report; // nothing else can run
    }
    const auto contextFor = [&](const std::string& id, const std::string& test) {
        Context c;
        c.path = options.path;
        c.id = id;
        c.strictness = options.strictness;
        c.random.seed(fnv(id + "/" + test, fnv(std::to_string(options.seed))));
        return c;
    };
    const auto run = [&](const std::string& plugin, const std::string& id, const std::string& test) {
        report.results.push_back(runInChild(plugin, test, options.timeoutSeconds, [&]() -> std::string {
            Context c = contextFor(id, test);
            testFunctions().at(test)(c);
            return "P " + c.note;
        }));
    };
    for (const char* test : {"scan-time", "unknown-ids"})
        if (wanted(test)) run(label, "", test);
    // The ids, listed by a child (the parent never loads the library).
    std::vector<std::string> ids;
    TestResult listing = runInChild(label, "list", options.timeoutSeconds, [&]() -> std::string {
        Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(options.path);
        if (!library) fail(library.error().message);
        std::string line = "P";
        for (const PluginInfo& info : (*library)->describe())
            line += " " + info.id;
        return line;
    });
    if (!listing.passed) {
        report.results.push_back(listing);
        return report;
    }
    std::istringstream words(listing.reason);
    for (std::string id; words >> id;)
        if (options.id.empty() || id == options.id) ids.push_back(id);
    if (ids.empty()) {
        TestResult r;
        r.plugin = label;
        r.test = "descriptor";
        r.reason =
            options.id.empty() ? "the library lists no plug-in" : "no plug-in with id '" + options.id + "'";
        report.results.push_back(r);
        return report;
    }
    for (const std::string& id : ids)
        for (const std::string& test : kTests) {
            if (test == "load" || test == "scan-time" || test == "unknown-ids" || !wanted(test)) continue;
            run(id, id, test);
        }
    return report;
}

} // namespace segue::plugins
