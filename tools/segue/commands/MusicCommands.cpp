// segue music report SCENE.json [--events FILE] [--hours H] [--seed N] [--json OUT] [--timeline FILE]:
// simulates the scene's interactive score for hours without audio and prints, per container, how
// repetitive its choices are; --timeline draws plays per hour and repeat gaps (TimelinePicture.h).
//
// Threads: [control] (the CLI's main thread).

#include "CliSupport.h"
#include "Commands.h"
#include "SceneSetup.h"
#include "TimelinePicture.h"

#include "segue/core/MessageText.h"
#include "segue/core/Scene.h"
#include "segue/music/MusicScene.h"
#include "segue/music/RepetitionReport.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <memory>

namespace segue::cli {

namespace {

struct ReportArgs {
    std::string scene;
    std::string events;
    double hours = 10.0;
    uint64_t seed = 0;
    bool seedGiven = false;
    std::string json;
    std::string timeline;
};

// The report's picture: the containers that picked, their items' plays per hour and repeat gaps.
ReportTimelineData reportTimeline(const music::RepetitionReport& r) {
    ReportTimelineData data{.title = r.scene, .simulatedHours = r.simulatedSeconds / 3600.0};
    for (const auto& c : r.containers) {
        if (c.picks == 0) continue;
        ReportTimelineContainer container{.id = c.id, .gapHistogram = c.gapHistogram};
        for (const auto& it : c.items)
            container.items.push_back({.id = it.id, .playsPerHour = it.playsPerHour});
        data.containers.push_back(std::move(container));
    }
    return data;
}

std::string gapText(int64_t plays, double seconds) {
    if (plays < 0) return "-";
    char text[64];
    std::snprintf(text, sizeof text, "%lld / %.0f s", (long long)plays, seconds);
    return text;
}

int runReport(const ReportArgs& args) {
    if (!(args.hours > 0.0 && args.hours <= 10000.0))
        return fail(kExitUsage, "music report", "--hours: expected 0 < H <= 10000, found %g", args.hours);
    if (!args.timeline.empty() && !timelineExtensionKnown(args.timeline))
        return fail(kExitUsage, "music report", "--timeline: expected a .png or .svg file name, found '%s'",
                    args.timeline.c_str());
    auto scene = readScene(args.scene, "music report"); // every section checked, banks included
    if (!scene) return kExitRuntime;
    music::ReportOptions options{
        .hours = args.hours, .seed = args.seed, .seedGiven = args.seedGiven, .eventsPath = args.events};
    auto report = music::simulateRepetition(*scene, options);
    if (!report) return fail(kExitRuntime, "music report", "%s", report.error().describe().c_str());
    const music::RepetitionReport& r = *report;
    JsonOutput json("music report", args.json);
    std::printf("scene      %s\nsimulated  %.1f h (seed %llu) in %.2f s: %.0f simulated hours per second\n",
                r.scene.c_str(), r.simulatedSeconds / 3600.0, (unsigned long long)r.seed, r.wallSeconds,
                r.simulatedSeconds / 3600.0 / std::max(1e-9, r.wallSeconds));
    std::printf("cues       %lld started, %lld transitions\n", (long long)r.cuesStarted,
                (long long)r.transitions);
    for (const auto& c : r.containers) {
        if (c.picks == 0) continue;
        std::printf("\ncontainer %s (%s, avoid last %d): %lld picks\n", c.id.c_str(), c.mode.c_str(),
                    c.avoidLastN, (long long)c.picks);
        std::printf("  %-18s %8s %7s %7s %18s %18s\n", "item", "plays", "share", "target", "min gap",
                    "mean gap");
        for (const auto& it : c.items) {
            char mean[64];
            std::snprintf(mean, sizeof mean, "%.2f / %.0f s", it.meanGapPlays, it.meanGapSeconds);
            std::printf("  %s %8lld %6.1f%% %6.1f%% %18s %18s\n", padColumns(it.id, 18).c_str(),
                        (long long)it.plays, 100 * it.share, 100 * it.targetShare,
                        gapText(it.minGapPlays, it.minGapSeconds).c_str(), it.plays > 1 ? mean : "-");
        }
        std::printf("  immediate repeats %.2f%% (independent draws %.2f%%), longest run %lld\n",
                    100 * c.immediateRepeatRate, 100 * c.independentRepeatRate, (long long)c.longestRun);
        std::printf("  repeated 2-grams %lld (independent %.0f), 3-grams %lld (independent %.0f)\n",
                    (long long)c.repeated2Grams, c.independent2Grams, (long long)c.repeated3Grams,
                    c.independent3Grams);
        std::printf("  entropy %.3f of %.3f bits, KL from weights %.5f bits, every item heard after %s\n",
                    c.entropyBits, c.maxEntropyBits, c.klBits,
                    c.secondsUntilAllHeard < 0
                        ? "never"
                        : (std::to_string(int64_t(c.secondsUntilAllHeard)) + " s").c_str());
    }
    if (!args.timeline.empty()) {
        if (auto ok = writeReportTimeline(args.timeline, reportTimeline(r)); !ok)
            return fail(kExitRuntime, "music report", "--timeline: %s", ok.error().describe().c_str());
        std::printf("\ntimeline   %s\n", args.timeline.c_str());
    }
    if (!args.json.empty()) {
        nlohmann::json j = {{"scene", r.scene},
                            {"simulated_s", r.simulatedSeconds},
                            {"wall_s", r.wallSeconds},
                            {"seed", r.seed},
                            {"cues_started", r.cuesStarted},
                            {"transitions", r.transitions},
                            {"containers", nlohmann::json::array()}};
        for (const auto& c : r.containers) {
            nlohmann::json items = nlohmann::json::array();
            for (const auto& it : c.items)
                items.push_back({{"id", it.id},
                                 {"weight", it.weight},
                                 {"plays", it.plays},
                                 {"share", it.share},
                                 {"target_share", it.targetShare},
                                 {"min_gap_plays", it.minGapPlays},
                                 {"mean_gap_plays", it.meanGapPlays},
                                 {"min_gap_s", it.minGapSeconds},
                                 {"mean_gap_s", it.meanGapSeconds},
                                 {"plays_per_hour", it.playsPerHour}});
            j["containers"].push_back({{"id", c.id},
                                       {"mode", c.mode},
                                       {"avoid_last", c.avoidLastN},
                                       {"picks", c.picks},
                                       {"items", items},
                                       {"immediate_repeat_rate", c.immediateRepeatRate},
                                       {"independent_repeat_rate", c.independentRepeatRate},
                                       {"longest_run", c.longestRun},
                                       {"repeated_2grams", c.repeated2Grams},
                                       {"independent_2grams", c.independent2Grams},
                                       {"repeated_3grams", c.repeated3Grams},
                                       {"independent_3grams", c.independent3Grams},
                                       {"entropy_bits", c.entropyBits},
                                       {"max_entropy_bits", c.maxEntropyBits},
                                       {"kl_bits", c.klBits},
                                       {"seconds_until_all_heard", c.secondsUntilAllHeard},
                                       {"gap_histogram", c.gapHistogram}});
        }
        if (!json.write(j)) return kExitRuntime;
    }
    return kExitOk;
}

void addMusicReportCommand(CLI::App& parent, int& exitCode) {
    auto args = std::make_shared<ReportArgs>();
    CLI::App* cmd = parent.add_subcommand(
        "report", "Simulate a scene's music for hours and report repetition per container");
    cmd->add_option("scene", args->scene, "Scene file with a \"music\" section")->required();
    cmd->add_option("--events", args->events,
                    "Event script (default: the scene's own), repeated over the hours");
    cmd->add_option("--hours", args->hours, "Simulated hours (default 10)");
    auto* seed = cmd->add_option("--seed", args->seed, "Seed (default: the scene's)");
    cmd->add_option("--timeline", args->timeline,
                    "Draw each container's plays per hour and repeat gaps to FILE (.png or .svg)");
    cmd->add_option("--json", args->json, "Also write the report as JSON to FILE ('-': stdout)");
    cmd->callback([args, seed, &exitCode] {
        args->seedGiven = seed->count() > 0;
        exitCode = runReport(*args);
    });
}

} // namespace

static const CommandRegistration r{"music", 10, addMusicReportCommand};

} // namespace segue::cli
