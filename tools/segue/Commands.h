#pragma once
// The subcommands of `segue`. Each add*Command registers a CLI11 subcommand on `app`; its callback runs
// the command and stores the process exit status in `exitCode` (0 success, 1 a check failed, 2 an error).
// Messages go to stderr, results to stdout.

namespace CLI {
class App;
}

namespace segue::cli {

void addRenderCommand(CLI::App& app, int& exitCode);
void addPlayCommand(CLI::App& app, int& exitCode);
void addDevicesCommand(CLI::App& app, int& exitCode);
void addInfoCommand(CLI::App& app, int& exitCode);
void addCompareCommand(CLI::App& app, int& exitCode);
void addBenchCommand(CLI::App& app, int& exitCode);

} // namespace segue::cli
