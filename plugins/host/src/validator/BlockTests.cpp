// Validator test "blocks": the same render whatever the split of frames into blocks.
//
// Threads: the test's child process.
#include "validator/RenderProcesses.h"
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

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
} // namespace segue::plugins::validator
