// segue music bank-report SCENE.json [--hours H] [--seed N] [--json OUT]: the scene's short-cue banks run
// for hours of simulated time (its trigger list repeated), with repetition and voice measures per bank.
#include "CliSupport.h"
#include "Commands.h"
#include "SceneSetup.h"

#include "segue/music/banks/BankReport.h"
#include "segue/music/banks/BankScene.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <nlohmann/json.hpp>

namespace segue::cli {

namespace {

struct BankReportArgs {
    std::string scene;
    double hours = 1.0;
    uint64_t seed = 0;
    std::string json;
};

int runBankReport(const BankReportArgs& args, bool seedGiven) {
    SceneOverrides overrides{
        .mode = RenderMode::Offline, .noStreaming = true, .command = "music bank-report"};
    auto scene = loadScene(args.scene, overrides);
    if (!scene) return kExitRuntime;
    auto set = music::parseBanks(scene->desc, scene->instance, *scene->engine);
    if (!set) return fail(kExitRuntime, "music bank-report", "%s", set.error().describe().c_str());
    auto report = music::simulateBanks(
        std::make_shared<const music::BankSet>(std::move(*set)),
        music::BankReportOptions{.hours = args.hours, .seed = args.seed, .overrideSeed = seedGiven});
    if (!report) return fail(kExitRuntime, "music bank-report", "%s", report.error().describe().c_str());
    JsonOutput json("music bank-report", args.json);
    std::printf("scene      %s\n%s", args.scene.c_str(), music::formatBankReport(*report).c_str());
    if (json.wanted() && !json.write(nlohmann::json::parse(music::bankReportJson(*report))))
        return kExitRuntime;
    return kExitOk;
}

void addBankReportCommand(CLI::App& music, int& exitCode) {
    auto args = std::make_shared<BankReportArgs>();
    CLI::App* cmd = music.add_subcommand(
        "bank-report",
        "Simulate a scene's short-cue banks for hours: repeats, gaps, plays per variation, drops");
    cmd->add_option("scene", args->scene, "Scene file with a \"banks\" section")->required();
    cmd->add_option("--hours", args->hours, "Simulated hours (the scene's bank triggers repeat)");
    auto* seed = cmd->add_option("--seed", args->seed, "Seed; default: the banks' seed");
    cmd->add_option("--json", args->json, "Also write the report as JSON to FILE ('-': stdout)");
    cmd->callback([args, seed, &exitCode] { exitCode = runBankReport(*args, seed->count() > 0); });
}

const CommandRegistration kBankReportRegistration{"music", 40, addBankReportCommand};

} // namespace

} // namespace segue::cli
