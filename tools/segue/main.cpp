// segue: the command line of the Segue audio engine.
#include "CliSupport.h"
#include "Commands.h"

#include "segue/core/Threading.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

namespace segue::cli {

std::vector<RegisteredCommand>& registeredCommands() {
    static std::vector<RegisteredCommand> commands;
    return commands;
}

CommandRegistration::CommandRegistration(const char* group, int order, AddCommand add) {
    registeredCommands().push_back({group, order, add});
}

} // namespace segue::cli

namespace {

const std::map<std::string, std::string> kGroups = {
    {"bench", "Benchmarks: tables of run time against error, and JSON"},
    {"plugin", "Plug-ins: list and validate"},
    {"music", "The interactive music engine"},
    {"loop", "Acid-style loops: inspect and tag"},
};

// "render" for `segue render`, "music report" for `segue music report`: the deepest command parsed.
std::string commandPath(CLI::App& app) {
    std::string path;
    for (CLI::App* at = &app;;) {
        const auto parsed = at->get_subcommands();
        if (parsed.empty()) return path;
        at = parsed.front();
        path += (path.empty() ? "" : " ") + at->get_name();
    }
}

// An unknown command or group member ("segue frobnicate", "segue loop info") is named as such before
// CLI11 parses (which would say "A subcommand is required" or that the word was not expected).
int checkCommandNames(CLI::App& app, int argc, char** argv) {
    CLI::App* at = &app;
    std::string path;
    const auto all = [](CLI::App*) { return true; };
    for (int i = 1; i < argc; ++i) {
        const std::string word = argv[i];
        const std::vector<CLI::App*> subcommands = at->get_subcommands(all);
        if (word.empty() || word[0] == '-' || subcommands.empty()) return 0;
        const auto next = std::find_if(subcommands.begin(), subcommands.end(),
                                       [&](CLI::App* sub) { return sub->check_name(word); });
        if (next == subcommands.end()) {
            std::string known;
            for (const CLI::App* sub : subcommands)
                known += (known.empty() ? "" : ", ") + sub->get_name();
            return segue::cli::fail(segue::cli::kExitUsage, path.c_str(),
                                    "unknown command '%s' (expected one of: %s; see segue %s%s--help)",
                                    word.c_str(), known.c_str(), path.c_str(), path.empty() ? "" : " ");
        }
        at = *next;
        path += (path.empty() ? "" : " ") + word;
    }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    segue::setCurrentThreadRole(segue::ThreadRole::Control);
    CLI::App app{"segue: render, play, inspect and compare audio with the Segue engine"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "segue 0.1.0");
    int exitCode = 0;
    auto commands = segue::cli::registeredCommands();
    std::stable_sort(commands.begin(), commands.end(),
                     [](const auto& a, const auto& b) { return a.order < b.order; });
    std::map<std::string, CLI::App*> groups;
    for (const auto& command : commands) {
        CLI::App* parent = &app;
        if (!command.group.empty()) {
            auto& group = groups[command.group];
            if (!group) {
                const auto description = kGroups.find(command.group);
                group = app.add_subcommand(command.group, description != kGroups.end() ? description->second
                                                                                       : command.group);
                group->require_subcommand(1);
            }
            parent = group;
        }
        command.add(*parent, exitCode);
    }
    if (const int status = checkCommandNames(app, argc, argv); status != 0) return status;
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        const std::string path = commandPath(app);
        return segue::cli::fail(segue::cli::kExitUsage, path.c_str(), "%s (see segue %s%s--help)", e.what(),
                                path.c_str(), path.empty() ? "" : " ");
    }
    return exitCode;
}
