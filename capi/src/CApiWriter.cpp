// segue.h: audio files for offline renders (a thin layer over segue::AudioFileWriter).
//
// Threads: [control]. A writer is used by one thread at a time.
#include "CApiEngine.h"

#include "segue/core/AudioFile.h"

#include <cctype>

using namespace segue;
using namespace segue::capi;

struct segue_writer {
    std::unique_ptr<AudioFileWriter> writer;
    int channels = 0;
};

namespace {

FileFormat formatOf(const std::string& path) {
    const auto dot = path.rfind('.');
    std::string ext = dot == std::string::npos ? std::string() : path.substr(dot + 1);
    for (char& c : ext)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == "flac") return FileFormat::Flac;
    if (ext == "aif" || ext == "aiff") return FileFormat::Aiff;
    return FileFormat::Wav;
}

} // namespace

extern "C" {

segue_result segue_writer_open(const char* path, int32_t sample_rate, int32_t channels, int32_t bits,
                               segue_writer** out_writer) {
    static const char* const kFunction = "segue_writer_open";
    return guarded(kFunction, [&]() -> segue_result {
        if (path == nullptr || out_writer == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER,
                        std::string(kFunction) + ": path and out_writer must not be NULL");
        AudioWriterConfig config;
        config.format = formatOf(path);
        config.sampleRate = sample_rate;
        config.channels = channels;
        if (bits == 16)
            config.sampleFormat = SampleFormat::Int16;
        else if (bits == 24)
            config.sampleFormat = SampleFormat::Int24;
        else if (bits == 32)
            config.sampleFormat = SampleFormat::Float32;
        else
            return fail(SEGUE_ERROR_INVALID_ARGUMENT, std::string(kFunction) +
                                                          ": bits: expected 16, 24 or 32, found " +
                                                          std::to_string(bits));
        auto created = AudioFileWriter::create(path, config);
        if (!created) return fail(kFunction, created.error());
        auto writer = std::make_unique<segue_writer>();
        writer->writer = std::move(*created);
        writer->channels = channels;
        *out_writer = writer.release();
        return succeed();
    });
}

segue_result segue_writer_write(segue_writer* writer, const float* interleaved, int64_t frames) {
    static const char* const kFunction = "segue_writer_write";
    return guarded(kFunction, [&]() -> segue_result {
        if (writer == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": writer is NULL");
        if (frames < 0)
            return fail(SEGUE_ERROR_INVALID_ARGUMENT,
                        std::string(kFunction) + ": frames: expected >= 0, found " + std::to_string(frames));
        if (frames > 0 && interleaved == nullptr)
            return fail(SEGUE_ERROR_NULL_POINTER, std::string(kFunction) + ": interleaved is NULL");
        if (auto ok = writer->writer->write(interleaved, frames); !ok) return fail(kFunction, ok.error());
        return succeed();
    });
}

segue_result segue_writer_close(segue_writer* writer) {
    static const char* const kFunction = "segue_writer_close";
    if (writer == nullptr) return succeed();
    return guarded(kFunction, [&]() -> segue_result {
        std::unique_ptr<segue_writer> owned(writer);
        if (auto ok = owned->writer->close(); !ok) return fail(kFunction, ok.error());
        return succeed();
    });
}

} // extern "C"
