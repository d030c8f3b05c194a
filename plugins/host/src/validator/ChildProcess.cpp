// The child-process runner of the validator (see ChildProcess.h).
//
// Threads: [control] (the process running the validator).
#include "validator/ChildProcess.h"
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

// Runs `body` in a child; its result line comes back through a pipe. `body` returns "P note" or "F why".
TestResult runInChild(const std::string& plugin, const std::string& test, double timeoutSeconds,
                      const std::function<std::string()>& body) {
    TestResult result;
    result.plugin = plugin;
    result.test = test;
    int fds[2];
    if (pipe(fds) != 0) {
        result.reason = "pipe() failed";
        return result;
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const auto start = Clock::now();
    const pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        result.reason = "fork() failed";
        return result;
    }
    if (pid == 0) {
        close(fds[0]);
        // The default action for the crash signals: a handler of the program running the validator (a test
        // framework's, a crash reporter's) must not turn the plug-in's crash into an ordinary exit.
        for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS})
            ::signal(sig, SIG_DFL);
        std::string line;
        try {
            line = body();
        } catch (const Failure& f) {
            line = "F " + f.reason;
        } catch (const std::exception& e) {
            line = std::string("F exception: ") + e.what();
        } catch (...) {
            line = "F unknown exception";
        }
        line += "\n";
        ssize_t written = 0;
        while (written < ssize_t(line.size())) {
            const ssize_t n = write(fds[1], line.data() + written, line.size() - size_t(written));
            if (n <= 0) break;
            written += n;
        }
        close(fds[1]);
        _exit(0);
    }
    close(fds[1]);
    std::string text;
    bool timedOut = false;
    for (;;) {
        const double left = timeoutSeconds - std::chrono::duration<double>(Clock::now() - start).count();
        if (left <= 0.0) {
            timedOut = true;
            break;
        }
        pollfd p{fds[0], POLLIN, 0};
        const int ready = poll(&p, 1, int(std::min(left, 1.0) * 1000.0) + 1);
        if (ready < 0 && errno == EINTR) continue;
        if (ready <= 0) continue;
        char buffer[4096];
        const ssize_t n = read(fds[0], buffer, sizeof buffer);
        if (n <= 0) break;
        text.append(buffer, size_t(n));
    }
    close(fds[0]);
    int status = 0;
    if (timedOut) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        result.reason = "timed out after " + fmt(timeoutSeconds) + " s";
    } else {
        waitpid(pid, &status, 0);
        if (WIFSIGNALED(status))
            result.reason = signalDescription(WTERMSIG(status));
        else if (text.size() >= 2 && text[0] == 'P')
            result.passed = true, result.reason = text.substr(2);
        else if (text.size() >= 2 && text[0] == 'F')
            result.reason = text.substr(2);
        else
            result.reason = "the test process exited with status " + std::to_string(WEXITSTATUS(status)) +
                            " and no result";
    }
    while (!result.reason.empty() && result.reason.back() == '\n')
        result.reason.pop_back();
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
}

std::string findProbe(const ValidateOptions& options) {
    namespace fs = std::filesystem;
    if (!options.probeExecutable.empty()) return options.probeExecutable;
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path probe = self.parent_path() / "segue-plugin-probe";
        if (fs::exists(probe, ec)) return probe.string();
    }
#ifdef SEGUE_PLUGIN_PROBE_PATH
    if (fs::exists(SEGUE_PLUGIN_PROBE_PATH, ec)) return SEGUE_PLUGIN_PROBE_PATH;
#endif
    return {};
}
} // namespace segue::plugins::validator
