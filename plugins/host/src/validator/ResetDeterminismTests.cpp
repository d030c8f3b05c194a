// Validator tests "reset" and "determinism": a reset or re-activated instance renders like a fresh one;
// the same render on differently filled heaps and stacks.
//
// Threads: the test's child process.
#include "validator/RenderProcesses.h"
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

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
} // namespace segue::plugins::validator
