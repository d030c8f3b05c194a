#pragma once
// The validator's child side: what every test uses. A test runs in a forked child (ChildProcess.h) and
// fails by throwing Failure (fail()); Harness is a small host around one instance; the input signals,
// block sizes and notes are drawn from the test's seeded random generator (Context).
//
// Threads: the child process's one thread; internal to segue_plugins.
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

namespace segue::plugins::validator {

using Clock = std::chrono::steady_clock;

struct Failure {
    std::string reason;
};
[[noreturn]] inline void fail(const std::string& reason) {
    throw Failure{reason};
}

inline std::string fmt(double v, int digits = 4) {
    char b[64];
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    return b;
}

inline std::string signalDescription(int sig) {
    const char* name = strsignal(sig);
    return "crashed: signal " + std::to_string(sig) + " (" + (name ? name : "?") + ")";
}

inline uint64_t fnv(const std::string& s, uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

// ---- the child's side: a small host around one instance -------------------------------------------

// Fills 64 KB of the stack below the caller's frame with `fill`: the frames of the caller's next call go
// there, so a local variable that call reads without having written it reads as that byte.
[[gnu::noinline]] inline void fillStack(uint8_t fill) {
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
inline const char* signalName(Signal s) {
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

inline void fillInput(Harness& h, Signal s, uint32_t frames, std::mt19937_64& random) {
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
inline uint32_t randomBlock(std::mt19937_64& random, uint32_t maxFrames) {
    std::uniform_real_distribution<double> u(0.0, std::log2(double(maxFrames)));
    return std::clamp<uint32_t>(uint32_t(std::exp2(u(random))), 1, maxFrames);
}

inline void randomNotes(EventList& events, uint32_t frames, std::mt19937_64& random, int count) {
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

inline std::vector<double> ratesFor(int strictness) {
    if (strictness <= 3) return {44100.0, 48000.0};
    if (strictness <= 6) return {22050.0, 48000.0, 96000.0};
    return {22050.0, 44100.0, 48000.0, 88200.0, 96000.0, 192000.0};
}
inline double secondsPerRun(int strictness) {
    return 0.1 + 0.12 * strictness;
}

// The block of runSequence.
constexpr uint32_t kSequenceFrames = 256;

// Runs `h` through the same seeded sequence of kSequenceFrames-frame blocks; returns the output (per block,
// channel 0 then 1 ...).
inline std::vector<float> runSequence(Harness& h, uint64_t seed, int blocks) {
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
} // namespace segue::plugins::validator
