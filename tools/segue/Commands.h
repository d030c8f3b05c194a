#pragma once
// The subcommands of `segue` register themselves: each command's file holds one
//   static const segue::cli::CommandRegistration registration{"", 10, addRenderCommand};
// where the group is "" for a top-level command or the name of a command group ("bench", "plugin",
// "music", "loop") whose subcommand it adds. The add function registers a CLI11 subcommand on `parent`;
// its callback runs the command and stores the process exit status in `exitCode` (CliSupport.h: 0 success,
// 1 a check failed, 2 usage, 3 a runtime error). Messages go to stderr, results to stdout.

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace segue::cli {

using AddCommand = void (*)(CLI::App& parent, int& exitCode);

struct CommandRegistration {
    CommandRegistration(const char* group, int order, AddCommand add);
};

struct RegisteredCommand {
    std::string group;
    int order;
    AddCommand add;
};

// [control] Every registration, in registration order.
std::vector<RegisteredCommand>& registeredCommands();

} // namespace segue::cli
