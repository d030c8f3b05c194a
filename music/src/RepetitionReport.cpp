// The repetition report: hours of music simulated without audio, then statistics of every container.
#include "segue/music/RepetitionReport.h"

#include "segue/core/AudioFile.h"
#include "segue/music/MusicEngine.h"
#include "segue/music/MusicScene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

namespace segue::music {

namespace {

// Expected number of repeated n-grams (n-grams minus distinct ones) among `count` n-grams drawn
// independently with item probabilities `p`.
double expectedRepeats(const std::vector<double>& p, int n, int64_t count) {
    if (count <= 0) return 0.0;
    const size_t k = p.size();
    if (std::pow(double(k), n) > 2e6) return -1.0;
    double distinct = 0.0;
    std::vector<size_t> index(size_t(n), 0);
    for (;;) {
        double prob = 1.0;
        for (size_t i : index)
            prob *= p[i];
        if (prob > 0) distinct += 1.0 - std::exp(double(count) * std::log1p(-std::min(prob, 1.0 - 1e-16)));
        size_t d = 0;
        while (d < index.size() && ++index[d] == k)
            index[d++] = 0;
        if (d == index.size()) break;
    }
    return double(count) - distinct;
}

int64_t repeats(const std::vector<int>& seq, int n) {
    if (int64_t(seq.size()) < n) return 0;
    std::set<std::vector<int>> seen;
    int64_t total = 0;
    for (size_t i = 0; i + size_t(n) <= seq.size(); ++i) {
        seen.insert(std::vector<int>(seq.begin() + long(i), seq.begin() + long(i) + n));
        ++total;
    }
    return total - int64_t(seen.size());
}

} // namespace

Result<RepetitionReport> simulateRepetition(const SceneDesc& scene, const ReportOptions& options) {
    registerSceneExtensions();
    auto parsed = parseScore(scene);
    if (!parsed) return parsed.error();
    auto score = std::make_shared<const Score>(std::move(*parsed));
    std::vector<ScriptAction> script = score->script;
    double duration = score->scriptDurationSeconds;
    if (!options.eventsPath.empty()) {
        auto loaded = loadEventScript(options.eventsPath, *score, scene.sampleRate, &duration);
        if (!loaded) return loaded.error();
        script = std::move(*loaded);
    }
    std::map<std::string, MusicSound> sounds;
    uint32_t handle = 1;
    for (const SceneSound& s : scene.sounds) {
        auto info = probeAudioFile(s.path);
        if (!info)
            return makeError(info.error().code,
                             scene.path + ": /sounds: " + s.id + ": " + info.error().message);
        sounds[s.id] = MusicSound{SoundHandle{handle++}, info->sampleRate, info->frames};
    }
    std::map<std::string, BusHandle> buses{{"master", BusHandle{1}}};
    for (const SceneBus& b : scene.buses)
        buses.emplace(b.id, BusHandle{uint32_t(buses.size() + 1)});
    RecordingMusicOutput output(false);
    const uint64_t seed = options.seedGiven ? options.seed : scene.seed;
    auto created = MusicEngine::create(
        score, MusicEngineConfig{.sampleRate = scene.sampleRate, .seed = seed, .beatEvents = false}, sounds,
        buses, output);
    if (!created) return created.error();
    MusicEngine& engine = **created;
    engine.recordPicks(true);

    const int rate = scene.sampleRate;
    int64_t lastFrame = 0;
    for (const auto& a : script)
        lastFrame = std::max(lastFrame, a.frame);
    const int64_t period =
        duration > 0 ? int64_t(std::llround(duration * rate)) : lastFrame + int64_t(30) * rate;
    const int64_t total = int64_t(std::llround(options.hours * 3600.0 * rate));
    const auto wallStart = std::chrono::steady_clock::now();
    engine.setScript(script);
    for (int64_t start = 0; start < total; start += period) {
        if (start > 0 && !script.empty()) {
            // The script again: seconds from the period's start, bar:beat from the bars played so far.
            const int64_t bars = engine.musicBars();
            std::vector<ScriptAction> shifted;
            for (ScriptAction a : script) {
                if (a.frame >= 0)
                    a.frame += start;
                else
                    a.bar += bars;
                shifted.push_back(a);
            }
            engine.setScript(shifted);
        }
        for (int64_t f = start; f < std::min(total, start + period);) {
            f = std::min({total, start + period, f + int64_t(rate) * 60});
            engine.advance(f);
            engine.takeEvents();
        }
    }
    RepetitionReport report;
    report.scene = scene.path;
    report.seed = seed;
    report.simulatedSeconds = double(total) / rate;
    report.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    report.cuesStarted = engine.stats().cuesStarted;
    report.transitions = engine.stats().transitions;

    const auto& picks = engine.picks();
    const char* modes[] = {"sequence", "random", "shuffle"};
    for (size_t c = 0; c < score->containers.size(); ++c) {
        const Container& container = score->containers[c];
        ContainerReport r;
        r.id = container.id;
        r.mode = modes[int(container.selector.mode)];
        r.avoidLastN = container.selector.avoidLastN;
        std::vector<int> seq;
        std::vector<int64_t> frames;
        for (const PickRecord& p : picks)
            if (p.container == int(c)) seq.push_back(p.child), frames.push_back(p.frame);
        r.picks = int64_t(seq.size());
        const size_t k = container.children.size();
        double weightSum = 0;
        for (const auto& ch : container.children)
            weightSum += ch.weight;
        const size_t hours = size_t(std::max(1.0, std::ceil(report.simulatedSeconds / 3600.0)));
        std::vector<std::vector<int64_t>> perHour(k, std::vector<int64_t>(hours, 0));
        std::vector<int64_t> plays(k, 0), lastIndex(k, -1), lastFrameOf(k, -1), minGap(k, -1), gapCount(k, 0);
        std::vector<double> gapSum(k, 0), gapSecondsSum(k, 0), minGapSeconds(k, -1);
        int64_t immediate = 0, run = 0, heard = 0;
        for (size_t i = 0; i < seq.size(); ++i) {
            const size_t item = size_t(seq[i]);
            ++perHour[item][std::min(hours - 1, size_t(frames[i] / (int64_t(rate) * 3600)))];
            if (plays[item]++ == 0 && ++heard == int64_t(k))
                r.secondsUntilAllHeard = double(frames[i]) / rate;
            if (i > 0 && seq[i] == seq[i - 1])
                ++immediate, ++run;
            else
                run = 1;
            r.longestRun = std::max(r.longestRun, run);
            if (lastIndex[item] >= 0) {
                const int64_t gap = int64_t(i) - lastIndex[item];
                ++r.gapHistogram[size_t(std::min<int64_t>(gap, ContainerReport::kGapBins) - 1)];
                const double gapSeconds = double(frames[i] - lastFrameOf[item]) / rate;
                minGap[item] = minGap[item] < 0 ? gap : std::min(minGap[item], gap);
                minGapSeconds[item] =
                    minGapSeconds[item] < 0 ? gapSeconds : std::min(minGapSeconds[item], gapSeconds);
                gapSum[item] += double(gap);
                gapSecondsSum[item] += gapSeconds;
                ++gapCount[item];
            }
            lastIndex[item] = int64_t(i);
            lastFrameOf[item] = frames[i];
        }
        std::vector<double> share(k, 0.0);
        for (size_t i = 0; i < k; ++i) {
            const ContainerChild& ch = container.children[i];
            ItemReport item;
            item.id =
                ch.isContainer ? score->containers[size_t(ch.index)].id : score->cues[size_t(ch.index)].id;
            item.weight = ch.weight;
            item.plays = plays[i];
            item.share = r.picks ? double(plays[i]) / double(r.picks) : 0.0;
            share[i] = item.share;
            item.targetShare = weightSum > 0 ? ch.weight / weightSum : 0.0;
            item.minGapPlays = minGap[i];
            item.meanGapPlays = gapCount[i] ? gapSum[i] / double(gapCount[i]) : 0.0;
            item.minGapSeconds = minGapSeconds[i];
            item.meanGapSeconds = gapCount[i] ? gapSecondsSum[i] / double(gapCount[i]) : 0.0;
            item.playsPerHour = std::move(perHour[i]);
            if (item.share > 0) r.entropyBits -= item.share * std::log2(item.share);
            if (item.share > 0 && item.targetShare > 0)
                r.klBits += item.share * std::log2(item.share / item.targetShare);
            r.independentRepeatRate += item.share * item.share;
            r.items.push_back(item);
        }
        r.maxEntropyBits = k > 0 ? std::log2(double(k)) : 0.0;
        r.immediateRepeatRate = seq.size() > 1 ? double(immediate) / double(seq.size() - 1) : 0.0;
        r.repeated2Grams = repeats(seq, 2);
        r.repeated3Grams = repeats(seq, 3);
        r.independent2Grams = expectedRepeats(share, 2, std::max<int64_t>(0, r.picks - 1));
        r.independent3Grams = expectedRepeats(share, 3, std::max<int64_t>(0, r.picks - 2));
        report.containers.push_back(r);
    }
    return report;
}

} // namespace segue::music
