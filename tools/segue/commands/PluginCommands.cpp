// segue plugin list | validate | probe: the plug-in host's command line.
//   segue plugin list [--json FILE] [--details] [--wide]
//   segue plugin validate PATH [--id ID] [--seed N] [--strictness 1..10] [--timeout S] [--test NAME]...
//   [--json FILE]
// Also registers the "plugin" scene insert type, so `segue render` and `segue play` handle scenes with
// plug-ins.
#include "CliSupport.h"
#include "Commands.h"

#include "segue/core/MessageText.h"
#include "segue/plugins/Lv2Host.h"
#include "segue/plugins/PluginHost.h"
#include "segue/plugins/PluginScene.h"
#include "segue/plugins/Validator.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace segue::cli {

namespace {

struct ListArgs {
    std::string json;
    bool details = false;
    bool wide = false;
};

// Long LV2 URIs keep the table readable: cut in the middle (the host and the plug-in's own name stay),
// unless --wide.
constexpr size_t kUriColumnMax = 44; // the LV2 table's last column
constexpr size_t kIdColumnMax = 36;  // the plug-in table's first column

std::string fitUri(const std::string& uri, bool wide, size_t columns = kUriColumnMax) {
    if (wide || uri.size() <= columns) return uri;
    // Cut in bytes (the column is ASCII in practice), but never inside a character: an IRI may carry any.
    const size_t keepEnd = columns / 2;
    const size_t keepStart = columns - keepEnd - 3;
    return uri.substr(0, utf8PrefixBytes(uri, keepStart)) + "..." + uri.substr(utf8SuffixStart(uri, keepEnd));
}

// Where a plug-in comes from: its library's file name (the whole path with --wide).
std::string fromText(const std::string& path, bool wide) {
    if (path.empty()) return "(built in)";
    if (wide) return path;
    const auto slash = path.rfind('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The LV2 plug-ins lilv finds: kind, ports, parameters, latency, and why Segue refuses some.
nlohmann::json listLv2(bool details, bool wide) {
    namespace lv2 = plugins::lv2;
    nlohmann::json out = nlohmann::json::array();
    const auto& infos = lv2::scanPlugins();
    std::printf("\nLV2 plug-ins (lilv, LV2_PATH honoured): %zu\n", infos.size());
    std::printf("%-11s %-7s %-5s %-6s %-8s %-24s %s\n", "kind", "audio", "midi", "params", "latency", "name",
                "uri");
    for (const lv2::Lv2PluginInfo& p : infos) {
        const std::string audio = std::to_string(p.ports.audioIn) + "/" + std::to_string(p.ports.audioOut);
        std::printf("%-11s %-7s %-5s %-6zu %-8s %s %s\n", p.generator ? "generator" : lv2::toString(p.kind),
                    audio.c_str(), p.ports.midiIn ? "in" : "-", p.params.size(),
                    p.latencyPort >= 0 ? "reported" : "-", fitColumns(p.name, 24).c_str(),
                    fitUri(p.id, wide).c_str());
        if (!p.supported) std::printf("%12sunsupported: %s\n", "", p.unsupportedReason.c_str());
        nlohmann::json params = nlohmann::json::array();
        for (const lv2::Lv2Param& q : p.params) {
            params.push_back({{"id", q.portIndex},
                              {"name", q.symbol},
                              {"label", q.name},
                              {"unit", q.unit},
                              {"min", q.minValue},
                              {"max", q.maxValue},
                              {"default", q.defaultValue},
                              {"integer", q.integer},
                              {"toggled", q.toggled},
                              {"enumeration", q.enumeration},
                              {"logarithmic", q.logarithmic},
                              {"scale_points", q.scalePoints.size()}});
            if (!details) continue;
            std::string flags = std::string(q.integer ? " integer" : "") + (q.toggled ? " toggled" : "") +
                                (q.enumeration ? " enum" : "") + (q.logarithmic ? " log" : "");
            std::string points;
            for (const lv2::Lv2ScalePoint& sp : q.scalePoints)
                points += (points.empty() ? " {" : ", ") + sp.label + "=" + nlohmann::json(sp.value).dump();
            if (!points.empty()) points += "}";
            std::printf("    %-3u %-20s %g .. %g, default %g %s%s%s\n", q.portIndex, q.symbol.c_str(),
                        q.minValue, q.maxValue, q.defaultValue, q.unit.c_str(), flags.c_str(),
                        points.c_str());
        }
        out.push_back({{"id", p.id},
                       {"name", p.name},
                       {"author", p.author},
                       {"class", p.className},
                       {"kind", p.generator ? "generator" : lv2::toString(p.kind)},
                       {"audio_in", p.ports.audioIn},
                       {"audio_out", p.ports.audioOut},
                       {"midi_in", p.ports.midiIn},
                       {"cv_in", p.ports.cvIn},
                       {"latency_port", p.latencyPort},
                       {"parameters", params},
                       {"required_features", p.requiredFeatures},
                       {"supported", p.supported},
                       {"unsupported_reason", p.unsupportedReason},
                       {"binary", p.binaryPath}});
    }
    return out;
}

int runList(const ListArgs& args) {
    JsonOutput json("plugin list", args.json);
    plugins::PluginRegistry& registry = plugins::PluginRegistry::global();
    const auto& list = registry.plugins();
    const int idWidth = int(kIdColumnMax);
    std::printf("%-*s %-12s %-8s %-20s %s\n", idWidth, "id", "kind", "version", "name", "from");
    // Columns counted in terminal columns, not bytes: names and ids may be in any script.
    for (const plugins::PluginInfo& p : list)
        std::printf("%s %-12s %-8s %s %s\n",
                    padColumns(fitUri(p.id, args.wide, kIdColumnMax), idWidth).c_str(),
                    plugins::toString(p.kind), p.version.c_str(), fitColumns(p.name, 20).c_str(),
                    fromText(p.path, args.wide).c_str());
    for (const plugins::PluginInfo& p : registry.shadowed())
        std::printf("%s %-12s %-8s %s %s (shadowed)\n",
                    padColumns(fitUri(p.id, args.wide, kIdColumnMax), idWidth).c_str(),
                    plugins::toString(p.kind), p.version.c_str(), fitColumns(p.name, 20).c_str(),
                    fromText(p.path, args.wide).c_str());
    for (const plugins::ScanProblem& problem : registry.problems())
        std::fprintf(stderr, "segue plugin list: %s\n", problem.message.c_str());
    std::printf("search path:");
    for (const std::string& folder : plugins::PluginRegistry::searchPaths())
        std::printf(" %s", folder.c_str());
    std::printf("\n");
    const nlohmann::json lv2 = listLv2(args.details, args.wide);
    if (json.wanted()) {
        nlohmann::json j = nlohmann::json::array();
        for (const plugins::PluginInfo& p : list)
            j.push_back({{"id", p.id},
                         {"name", p.name},
                         {"vendor", p.vendor},
                         {"version", p.version},
                         {"kind", plugins::toString(p.kind)},
                         {"features", p.features},
                         {"path", p.path}});
        // LV2 plug-ins: the hosted ones get their LV2 details; the refused ones are listed with the reason.
        for (const nlohmann::json& l : lv2) {
            auto it =
                std::find_if(j.begin(), j.end(), [&](const nlohmann::json& e) { return e["id"] == l["id"]; });
            if (it != j.end())
                (*it)["lv2"] = l;
            else
                j.push_back({{"id", l["id"]}, {"name", l["name"]}, {"kind", l["kind"]}, {"lv2", l}});
        }
        if (!json.write(j)) return kExitRuntime;
    }
    return kExitOk;
}

struct ValidateArgs {
    plugins::ValidateOptions options;
    std::string json;
};

int runValidate(const ValidateArgs& args) {
    JsonOutput json("plugin validate", args.json);
    std::printf("validating %s (seed %llu, strictness %d)\n", args.options.path.c_str(),
                (unsigned long long)args.options.seed, args.options.strictness);
    std::fflush(stdout);
    Result<plugins::ValidateReport> report = plugins::validatePlugins(args.options);
    if (!report)
        // --strictness out of range or an unknown --test is the command line's mistake; the rest is not.
        return fail(report.error().code == ErrorCode::InvalidArgument ? kExitUsage : kExitRuntime,
                    "plugin validate", "%s", report.error().describe().c_str());
    int failed = 0;
    for (const plugins::TestResult& r : report->results) {
        failed += r.passed ? 0 : 1;
        std::printf("%-4s %s %-12s %7.2f s  %s\n", r.passed ? "pass" : "FAIL",
                    padColumns(r.plugin, 22).c_str(), r.test.c_str(), r.seconds, r.reason.c_str());
    }
    std::printf("%d of %zu tests passed\n", int(report->results.size()) - failed, report->results.size());
    if (json.wanted()) {
        nlohmann::json j = {{"path", args.options.path},
                            {"seed", args.options.seed},
                            {"strictness", args.options.strictness},
                            {"results", nlohmann::json::array()}};
        for (const plugins::TestResult& r : report->results)
            j["results"].push_back({{"plugin", r.plugin},
                                    {"test", r.test},
                                    {"passed", r.passed},
                                    {"reason", r.reason},
                                    {"seconds", r.seconds}});
        if (!json.write(j)) return kExitRuntime;
    }
    return report->allPassed() ? kExitOk : kExitCheckFailed;
}

void addPluginCommands(CLI::App& plugin, int& exitCode) {
    auto list = std::make_shared<ListArgs>();
    CLI::App* listCmd = plugin.add_subcommand(
        "list", "List the plug-ins: built in, then SEGUE_PLUGIN_PATH and the default folder");
    listCmd->add_option("--json", list->json, "Also write the list as JSON to FILE ('-': stdout)");
    listCmd->add_flag("--wide", list->wide,
                      "Print ids, LV2 URIs and library paths whole (default: long ones cut in the middle)");
    listCmd->add_flag("--details", list->details, "Also print every LV2 plug-in's parameters");
    listCmd->callback([list, &exitCode] { exitCode = runList(*list); });

    auto validate = std::make_shared<ValidateArgs>();
    CLI::App* v = plugin.add_subcommand(
        "validate", "Test a plug-in library, each test in a child process with a timeout");
    v->add_option("path", validate->options.path, "The plug-in library (.so), or an LV2 plug-in as lv2:URI")
        ->required();
    v->add_option("--id", validate->options.id, "Only this plug-in of the library");
    v->add_option("--seed", validate->options.seed, "Seed of the random inputs (default 1)");
    v->add_option("--strictness", validate->options.strictness,
                  "1 (quick) .. 10 (every rate, longest runs; default 5)");
    v->add_option("--timeout", validate->options.timeoutSeconds, "Seconds per test (default 60)");
    v->add_option("--test", validate->options.only, "Run only this test (repeatable)");
    v->add_option("--json", validate->json, "Also write the results as JSON to FILE ('-': stdout)");
    v->callback([validate, &exitCode] { exitCode = runValidate(*validate); });
}

} // namespace

static const CommandRegistration registration{"plugin", 10, addPluginCommands};

} // namespace segue::cli
