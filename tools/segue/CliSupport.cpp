#include "CliSupport.h"

#include <CLI/CLI.hpp>
#include <alsa/asoundlib.h>
#include <jack/jack.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <unistd.h>

namespace segue::cli {

int fail(ExitStatus status, const char* command, const char* format, ...) {
    std::fflush(stdout);
    std::fprintf(stderr, "segue%s%s: ", *command ? " " : "", command);
    va_list args;
    va_start(args, format);
    std::vfprintf(stderr, format, args);
    va_end(args);
    std::fputc('\n', stderr);
    return status;
}

JsonOutput::JsonOutput(std::string command, std::string path)
    : m_command(std::move(command)), m_path(std::move(path)) {
    if (m_path != "-") return;
    std::fflush(stdout);
    m_savedStdout = ::dup(STDOUT_FILENO);
    if (m_savedStdout >= 0) ::dup2(STDERR_FILENO, STDOUT_FILENO);
}

JsonOutput::~JsonOutput() {
    restoreStdout();
}

void JsonOutput::restoreStdout() {
    if (m_savedStdout < 0) return;
    std::fflush(stdout);
    ::dup2(m_savedStdout, STDOUT_FILENO);
    ::close(m_savedStdout);
    m_savedStdout = -1;
}

bool JsonOutput::write(const nlohmann::json& json) {
    if (m_path.empty()) return true;
    // Names from plug-in descriptors and file systems may hold bytes that are not UTF-8: written as U+FFFD
    // instead of throwing (dump's default).
    const std::string text = json.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    if (m_path == "-") {
        restoreStdout();
        std::fwrite(text.data(), 1, text.size(), stdout);
        if (std::fflush(stdout) == 0) return true;
        fail(kExitRuntime, m_command.c_str(), "--json -: cannot write to standard output");
        return false;
    }
    std::ofstream out(m_path, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
        fail(kExitRuntime, m_command.c_str(), "--json: cannot write %s", m_path.c_str());
        return false;
    }
    return true;
}

const CLI::Validator& positiveSeconds() {
    static const CLI::Validator validator(
        [](std::string& text) -> std::string {
            char* end = nullptr;
            const double value = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0' || !std::isfinite(value) || !(value > 0.0))
                return "expected seconds > 0, found '" + text + "'";
            return {};
        },
        "SECONDS>0");
    return validator;
}

namespace {

void silentAlsaError(const char*, int, const char*, int, const char*, ...) {}
void silentJackMessage(const char*) {}

} // namespace

void configureAudioBackendMessages(bool verbose) {
    // JACK: never start a server just to list devices or to find that there is none.
    ::setenv("JACK_NO_START_SERVER", "1", 0);
    if (verbose) return;
    snd_lib_error_set_handler(silentAlsaError);
    jack_set_error_function(silentJackMessage);
    jack_set_info_function(silentJackMessage);
}

} // namespace segue::cli
