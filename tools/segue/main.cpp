// segue: the command line of the Segue audio engine.
#include "Commands.h"

#include "segue/core/Threading.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <map>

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
                group = app.add_subcommand(command.group,
                                           description != kGroups.end() ? description->second : command.group);
                group->require_subcommand(1);
            }
            parent = group;
        }
        command.add(*parent, exitCode);
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    return exitCode;
}
