#pragma once
// The audio file a command writes (`segue render -o`, `segue stretch -o`): its container from the file
// name's extension or --format, its sample format from --bits, and no guessing. An extension Segue does
// not write, a --format that contradicts the extension, or --bits with a lossy format is a usage error.
//
// Threads: [control].

#include "segue/core/AudioFile.h"

#include <optional>
#include <string>

namespace segue::cli {

struct OutputFormat {
    FileFormat format = FileFormat::Wav;
    SampleFormat sampleFormat = SampleFormat::Int16;
};

// [control] `format` and `bits` are empty when not given (then: the extension's format, and 16-bit for
// PCM, float for lossy formats). Prints "segue <command>: ..." and returns nullopt on a usage error.
std::optional<OutputFormat> chooseOutputFormat(const char* command, const std::string& output,
                                               const std::string& format, const std::string& bits);

// [control] The chosen format against the rate and channels of what is written (Opus and MP3 store a
// few rates, FLAC at most 8 channels...); prints the reason and returns false when it cannot be written.
bool checkOutputFormat(const char* command, const std::string& output, const OutputFormat& chosen,
                       int sampleRate, int channels, std::optional<spatial::Layout> layout = std::nullopt);

} // namespace segue::cli
