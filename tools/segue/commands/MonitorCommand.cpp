// segue monitor SCENE.json [--events SCRIPT] [--null] [--port N] [--seconds S]: plays a scene in real time
// (as `segue play` does) and serves a live page on 127.0.0.1 only: bus meters, voices, the music's state,
// a scrolling timeline of its events and plug-in faults (MonitorPage.h, MonitorState.h).
//
// Threads: the main thread is [control]: it dispatches the scene ahead of the play position, takes the
// events and builds the state document about 30 times a second. cpp-httplib's threads serve the page and
// the latest document, a copy taken under a mutex that only they and the main thread use: the audio
// thread never sees it.
#include "CliSupport.h"
#include "Commands.h"
#include "MonitorPage.h"
#include "MonitorState.h"
#include "RealtimeOutput.h"
#include "SceneSetup.h"

#include <CLI/CLI.hpp>

#if SEGUE_HAVE_MONITOR
#include <httplib.h>
#endif

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

namespace segue::cli {

namespace {

struct MonitorArgs {
    std::string scene;
    std::string events;
    std::string device;
    bool null = false;
    bool verbose = false;
    int port = 8177;
    double seconds = 0.0;
    int blockFrames = 512;
};

#if SEGUE_HAVE_MONITOR

std::atomic<bool> g_stopRequested{false};

void requestStop(int) {
    g_stopRequested.store(true);
}

int runMonitor(const MonitorArgs& args) {
    if (args.port < 0 || args.port > 65535)
        return fail(kExitUsage, "monitor", "--port: expected 0..65535, found %d", args.port);
    int status = kExitOk;
    auto scene =
        loadRealtimeScene(args.scene, args.events, args.blockFrames, args.verbose, "monitor", status);
    if (!scene) return status;
    Engine& engine = *scene->engine;
    const int rate = engine.config().sampleRate;
    const int64_t lookaheadFrames = rate / 5;
    const int64_t endFrame = args.seconds > 0.0 ? int64_t(std::llround(args.seconds * rate)) : -1;

    MonitorState state(*scene, args.scene);
    std::mutex documentMutex;
    std::string document = state.json(0);
    httplib::Server server;
    server.Get("/", [](const httplib::Request&, httplib::Response& res) {
        res.set_content(kMonitorPage, "text/html; charset=utf-8");
    });
    server.Get("/state.json", [&](const httplib::Request&, httplib::Response& res) {
        std::string copy;
        {
            std::lock_guard<std::mutex> lock(documentMutex);
            copy = document;
        }
        res.set_header("Cache-Control", "no-store");
        res.set_content(copy, "application/json");
    });
    // Loopback only: the monitor is for the person at this machine.
    const char* const host = "127.0.0.1";
    int port = args.port;
    if (port == 0) {
        port = server.bind_to_any_port(host);
        if (port <= 0) return fail(kExitRuntime, "monitor", "cannot listen on %s (no free port)", host);
    } else if (!server.bind_to_port(host, port)) {
        return fail(kExitRuntime, "monitor", "cannot listen on %s:%d (in use? --port 0 picks a free one)",
                    host, port);
    }
    std::thread serving([&server] { server.listen_after_bind(); });

    auto output = RealtimeOutput::start(*scene, args.scene,
                                        {.null = args.null,
                                         .device = args.device,
                                         .blockFrames = args.blockFrames,
                                         .lookaheadFrames = lookaheadFrames},
                                        "monitor");
    status = kExitOk;
    if (output) {
        std::printf("monitor    http://%s:%d/  (Ctrl-C stops)\n", host, port);
        std::fflush(stdout);
        g_stopRequested.store(false);
        std::signal(SIGINT, requestStop);
        std::signal(SIGTERM, requestStop);
        auto nextDocument = std::chrono::steady_clock::now();
        while (!g_stopRequested.load()) {
            const int64_t now = engine.renderedFrames();
            if (endFrame >= 0 && now >= endFrame) break;
            scene->timeline->dispatch(engine, now + lookaheadFrames);
            engine.update();
            if (std::chrono::steady_clock::now() >= nextDocument) {
                state.update();
                std::string fresh = state.json(output->underruns());
                {
                    std::lock_guard<std::mutex> lock(documentMutex);
                    document.swap(fresh);
                }
                nextDocument += std::chrono::milliseconds(33);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
        const EngineStats stats = engine.stats();
        const int64_t underruns = output->underruns();
        output.reset();
        std::printf("played %.3f s, %lld voices, %lld underruns, %lld starved stream frames\n",
                    double(stats.renderedFrames) / rate, (long long)stats.voicesStarted, (long long)underruns,
                    (long long)stats.streamStarvedFrames);
    } else {
        status = kExitRuntime;
    }
    server.stop();
    serving.join();
    return status;
}

#else

int runMonitor(const MonitorArgs&) {
    return fail(kExitRuntime, "monitor",
                "this segue was built without cpp-httplib (Debian libcpp-httplib-dev): no monitor");
}

#endif

} // namespace

void addMonitorCommand(CLI::App& app, int& exitCode) {
    auto args = std::make_shared<MonitorArgs>();
    CLI::App* cmd = app.add_subcommand(
        "monitor", "Play a scene in real time and serve a live page of its meters, voices and music");
    cmd->add_option("scene", args->scene, "Scene file (JSON)")->required();
    cmd->add_option("--events", args->events, "Music event script (JSON) replacing the scene's own");
    CLI::Option* device =
        cmd->add_option("--device", args->device, "Output device (a part of its name; see `segue devices`)");
    cmd->add_flag("--null", args->null, "Render in real time to no device")->excludes(device);
    cmd->add_option("--port", args->port, "Port on 127.0.0.1 (default 8177; 0 picks a free one)");
    cmd->add_option("--seconds", args->seconds, "Stop after this long (> 0; default: until Ctrl-C)")
        ->check(positiveSeconds());
    cmd->add_option("--block-size", args->blockFrames, "Engine block size (1..8192)");
    cmd->add_flag("-v,--verbose", args->verbose, "Show ALSA's and JACK's own messages");
    cmd->callback([args, &exitCode] { exitCode = runMonitor(*args); });
}

namespace {
const CommandRegistration kMonitorCommandRegistration{"", 65, addMonitorCommand};
} // namespace

} // namespace segue::cli
