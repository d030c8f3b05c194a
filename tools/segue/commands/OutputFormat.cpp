#include "OutputFormat.h"

#include "CliSupport.h"

namespace segue::cli {

std::optional<OutputFormat> chooseOutputFormat(const char* command, const std::string& output,
                                               const std::string& format, const std::string& bits) {
    OutputFormat chosen;
    const Result<FileFormat> fromExtension = fileFormatForPath(output);
    if (format.empty()) {
        if (!fromExtension) {
            fail(kExitUsage, command, "-o %s (give --format to name the format)",
                 fromExtension.error().message.c_str());
            return std::nullopt;
        }
        chosen.format = *fromExtension;
    } else {
        const Result<FileFormat> named = parseFileFormat(format);
        if (!named) {
            fail(kExitUsage, command, "--format: %s", named.error().message.c_str());
            return std::nullopt;
        }
        if (fromExtension && *fromExtension != *named) {
            fail(kExitUsage, command,
                 "-o %s is a .%s file but --format says %s: give one, or make them agree", output.c_str(),
                 toString(*fromExtension), toString(*named));
            return std::nullopt;
        }
        chosen.format = *named;
    }
    if (isLossy(chosen.format)) {
        if (!bits.empty()) {
            fail(kExitUsage, command, "--bits %s: %s is lossy and has no bit depth; leave --bits out",
                 bits.c_str(), toString(chosen.format));
            return std::nullopt;
        }
        chosen.sampleFormat = SampleFormat::Float32;
        return chosen;
    }
    const Result<SampleFormat> sampleFormat = parseSampleFormat(bits.empty() ? "16" : bits);
    if (!sampleFormat) {
        fail(kExitUsage, command, "--bits: %s", sampleFormat.error().message.c_str());
        return std::nullopt;
    }
    chosen.sampleFormat = *sampleFormat;
    return chosen;
}

bool checkOutputFormat(const char* command, const std::string& output, const OutputFormat& chosen,
                       int sampleRate, int channels, std::optional<spatial::Layout> layout) {
    const Result<void> ok = checkWriterConfig({.format = chosen.format,
                                               .sampleFormat = chosen.sampleFormat,
                                               .sampleRate = sampleRate,
                                               .channels = channels,
                                               .layout = layout});
    if (ok) return true;
    fail(kExitUsage, command, "-o %s: %s", output.c_str(), ok.error().message.c_str());
    return false;
}

} // namespace segue::cli
