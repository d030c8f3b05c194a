// segue: the command line of the Segue audio engine.
#include "Commands.h"

#include "segue/core/Threading.h"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
    segue::setCurrentThreadRole(segue::ThreadRole::Control);
    CLI::App app{"segue: render, play, inspect and compare audio with the Segue engine"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "segue 0.1.0");
    int exitCode = 0;
    segue::cli::addRenderCommand(app, exitCode);
    segue::cli::addPlayCommand(app, exitCode);
    segue::cli::addDevicesCommand(app, exitCode);
    segue::cli::addInfoCommand(app, exitCode);
    segue::cli::addCompareCommand(app, exitCode);
    segue::cli::addBenchCommand(app, exitCode);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 2;
    }
    return exitCode;
}
