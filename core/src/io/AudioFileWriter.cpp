// Writing WAV, FLAC and AIFF through libsndfile, with Segue's own float-to-integer conversion.
//
// libsndfile is only handed integers that are already final: 16-bit output is dithered (seeded TPDF,
// see TpdfDither.h), rounded and clipped here; 24-bit output is rounded and clipped here and passed as the
// top 24 bits of an int. Float output is written as is. So the bytes of a render depend only on its
// samples and the dither seed. The conversion runs in AVX2 vectors where the CPU has them, bit-identical
// to the scalar reference (io/SampleConversion.h); the dither is drawn for a whole chunk first.
//
// Threads: [control]. One writer is used by one thread.

#include "segue/core/AudioFile.h"

#include "io/SampleConversion.h"
#include "io/SndfileSupport.h"
#include "io/TpdfDither.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>

namespace segue {

namespace {

constexpr int64_t chunkFramesMax = 4096;
constexpr int flacMaxChannels = 8;

int sfMajorFormat(FileFormat format) {
    switch (format) {
    case FileFormat::Wav:
        return SF_FORMAT_WAV;
    case FileFormat::Flac:
        return SF_FORMAT_FLAC;
    case FileFormat::Aiff:
        return SF_FORMAT_AIFF;
    }
    return 0;
}

int sfSubFormat(SampleFormat format) {
    switch (format) {
    case SampleFormat::Int16:
        return SF_FORMAT_PCM_16;
    case SampleFormat::Int24:
        return SF_FORMAT_PCM_24;
    case SampleFormat::Float32:
        return SF_FORMAT_FLOAT;
    }
    return 0;
}

class SndfileWriter final : public AudioFileWriter {
public:
    SndfileWriter(std::string path, const AudioWriterConfig& config, io::SndfileHandle handle)
        : m_path(std::move(path)), m_config(config), m_handle(std::move(handle)),
          m_dither(config.ditherSeed) {
        const size_t scratchSamples = size_t(chunkFramesMax) * size_t(config.channels);
        if (config.sampleFormat == SampleFormat::Int16) {
            m_shorts.resize(scratchSamples);
            m_ditherLsb.resize(scratchSamples);
        }
        if (config.sampleFormat == SampleFormat::Int24) m_ints.resize(scratchSamples);
    }

    ~SndfileWriter() override { (void)close(); }

    Result<void> write(const float* interleaved, int64_t frames) override {
        assert(currentThreadRole() != ThreadRole::Audio && "files are never written on the audio thread");
        if (!m_handle) return makeError(ErrorCode::WriteFailed, m_path + ": write after close");
        if (frames < 0 || (frames > 0 && interleaved == nullptr))
            return makeError(ErrorCode::InvalidArgument,
                             m_path + ": write of " + std::to_string(frames) + " frames from " +
                                 (interleaved == nullptr ? "a null buffer" : "a buffer"));
        const int channels = m_config.channels;
        // Refuse the whole block before writing any of it: a file with NaN in it would not decode.
        if (const int64_t i = io::firstNonFinite(interleaved, frames * channels); i >= 0)
            return makeError(ErrorCode::InvalidArgument,
                             m_path + ": non-finite sample at frame " +
                                 std::to_string(m_framesWritten + i / channels) + ", channel " +
                                 std::to_string(i % channels) + " (expected finite samples)");

        for (int64_t doneFrames = 0; doneFrames < frames;) {
            const int64_t chunkFrames = std::min(chunkFramesMax, frames - doneFrames);
            const float* source = interleaved + doneFrames * channels;
            const int64_t chunkSamples = chunkFrames * channels;
            sf_count_t wroteFrames = 0;
            switch (m_config.sampleFormat) {
            case SampleFormat::Int16:
                m_dither.fill(m_ditherLsb.data(), chunkSamples);
                io::convertToInt16(source, m_ditherLsb.data(), m_shorts.data(), chunkSamples);
                wroteFrames = sf_writef_short(m_handle.get(), m_shorts.data(), chunkFrames);
                break;
            case SampleFormat::Int24:
                io::convertToInt24(source, m_ints.data(), chunkSamples); // the top 24 bits of an int
                wroteFrames = sf_writef_int(m_handle.get(), m_ints.data(), chunkFrames);
                break;
            case SampleFormat::Float32:
                wroteFrames = sf_writef_float(m_handle.get(), source, chunkFrames);
                break;
            }
            if (wroteFrames != chunkFrames)
                return makeError(ErrorCode::WriteFailed, m_path + ": wrote " + std::to_string(wroteFrames) +
                                                             " of " + std::to_string(chunkFrames) +
                                                             " frames: " + sf_strerror(m_handle.get()));
            m_framesWritten += chunkFrames;
            doneFrames += chunkFrames;
        }
        return {};
    }

    Result<void> close() override {
        if (!m_handle) return {};
        sf_write_sync(m_handle.get());
        const int result = m_handle.close();
        if (result != SF_ERR_NO_ERROR)
            return makeError(ErrorCode::WriteFailed, m_path + ": closing failed: " + sf_error_number(result));
        return {};
    }

    int64_t framesWritten() const override { return m_framesWritten; }

private:
    // Immutable after create.
    const std::string m_path;
    const AudioWriterConfig m_config;
    // [control] Owned by the writing thread.
    io::SndfileHandle m_handle;
    io::TpdfDither m_dither;
    std::vector<double> m_ditherLsb;
    std::vector<int16_t> m_shorts;
    std::vector<int32_t> m_ints;
    int64_t m_framesWritten = 0;
};

std::string lowerCase(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return text;
}

} // namespace

Result<std::unique_ptr<AudioFileWriter>> AudioFileWriter::create(const std::string& path,
                                                                 const AudioWriterConfig& config) {
    const std::string combination =
        std::string(toString(config.format)) + " " + toString(config.sampleFormat);
    if (path.empty()) return makeError(ErrorCode::InvalidArgument, "audio writer: empty output path");
    if (config.channels < 1)
        return makeError(ErrorCode::InvalidArgument,
                         path + ": " + std::to_string(config.channels) + " channels, expected at least 1");
    if (config.sampleRate < 1)
        return makeError(ErrorCode::InvalidArgument,
                         path + ": sample rate " + std::to_string(config.sampleRate) + " Hz, expected > 0");
    if (config.format == FileFormat::Flac && config.sampleFormat == SampleFormat::Float32)
        return makeError(ErrorCode::InvalidArgument,
                         path + ": " + combination + " is not possible: FLAC stores 16 or 24-bit integers");
    if (config.format == FileFormat::Flac && config.channels > flacMaxChannels)
        return makeError(ErrorCode::InvalidArgument, path + ": FLAC stores at most " +
                                                         std::to_string(flacMaxChannels) + " channels, got " +
                                                         std::to_string(config.channels));

    SF_INFO sfInfo{};
    sfInfo.samplerate = config.sampleRate;
    sfInfo.channels = config.channels;
    sfInfo.format = sfMajorFormat(config.format) | sfSubFormat(config.sampleFormat);
    if (!sf_format_check(&sfInfo))
        return makeError(ErrorCode::InvalidArgument, path + ": libsndfile cannot write " + combination +
                                                         " with " + std::to_string(config.channels) +
                                                         " channels at " + std::to_string(config.sampleRate) +
                                                         " Hz");

    io::SndfileHandle handle(sf_open(path.c_str(), SFM_WRITE, &sfInfo));
    if (!handle) return makeError(ErrorCode::WriteFailed, path + ": cannot create: " + sf_strerror(nullptr));
    // The PEAK chunk of float WAV/AIFF carries a time stamp: without it, the same samples give the same
    // bytes.
    sf_command(handle.get(), SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);

    return std::unique_ptr<AudioFileWriter>(std::make_unique<SndfileWriter>(path, config, std::move(handle)));
}

Result<FileFormat> parseFileFormat(const std::string& text) {
    const std::string lower = lowerCase(text);
    if (lower == "wav") return FileFormat::Wav;
    if (lower == "flac") return FileFormat::Flac;
    if (lower == "aiff") return FileFormat::Aiff;
    return makeError(ErrorCode::InvalidArgument, "file format '" + text + "': expected wav, flac or aiff");
}

Result<SampleFormat> parseSampleFormat(const std::string& text) {
    const std::string lower = lowerCase(text);
    if (lower == "16") return SampleFormat::Int16;
    if (lower == "24") return SampleFormat::Int24;
    if (lower == "32f") return SampleFormat::Float32;
    return makeError(ErrorCode::InvalidArgument, "sample format '" + text + "': expected 16, 24 or 32f");
}

const char* toString(FileFormat format) noexcept {
    switch (format) {
    case FileFormat::Wav:
        return "wav";
    case FileFormat::Flac:
        return "flac";
    case FileFormat::Aiff:
        return "aiff";
    }
    return "unknown";
}

const char* toString(SampleFormat format) noexcept {
    switch (format) {
    case SampleFormat::Int16:
        return "16";
    case SampleFormat::Int24:
        return "24";
    case SampleFormat::Float32:
        return "32f";
    }
    return "unknown";
}

} // namespace segue
