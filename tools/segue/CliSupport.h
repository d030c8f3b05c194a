#pragma once
// Conventions every `segue` command follows (docs/cli.md), in one place:
// - exit statuses: 0 ok, 1 a check that failed (compare, plugin validate), 2 usage (the command line is
//   wrong: an unknown command, a bad or contradictory option), 3 a runtime error (a file that cannot be
//   read or written, a scene with a mistake in it, a device that does not start);
// - every message starts with "segue <command>: ";
// - `--json FILE` writes the command's JSON to FILE, `--json -` to standard output (the text report then
//   goes to standard error, so standard output holds JSON only); keys are snake_case.
//
// Threads: [control] only (the CLI's main thread).

#include <nlohmann/json_fwd.hpp>

#include <memory>
#include <string>

namespace CLI {
class Validator;
}

namespace segue::cli {

enum ExitStatus : int { kExitOk = 0, kExitCheckFailed = 1, kExitUsage = 2, kExitRuntime = 3 };

// [control] Prints "segue <command>: <message>" (printf-style) and a newline to stderr; returns `status`.
[[gnu::format(printf, 3, 4)]] int fail(ExitStatus status, const char* command, const char* format, ...);

// [control] Where a command's `--json` goes. Constructed before the command prints its text report: for
// "-", stdout is pointed at stderr until write() (the JSON then goes to the real stdout). Empty: no JSON.
class JsonOutput {
public:
    JsonOutput(std::string command, std::string path);
    ~JsonOutput();
    JsonOutput(const JsonOutput&) = delete;
    JsonOutput& operator=(const JsonOutput&) = delete;

    bool wanted() const { return !m_path.empty(); }
    // Writes `json` (two-space indent, trailing newline); false after printing why it could not.
    bool write(const nlohmann::json& json);

private:
    void restoreStdout();
    std::string m_command;
    std::string m_path;
    int m_savedStdout = -1; // the real stdout while the text report goes to stderr
};

// [control] `--seconds`: a finite number > 0 ("expected seconds > 0, found '-1'").
const CLI::Validator& positiveSeconds();

// [control] Quiets the audio back ends on a machine without sound hardware: ALSA's error handler and
// JACK's error and info callbacks print nothing, and JACK does not try to start a server. With
// `verbose`, they keep their own messages. Call before PortAudio is initialised.
void configureAudioBackendMessages(bool verbose);

} // namespace segue::cli
