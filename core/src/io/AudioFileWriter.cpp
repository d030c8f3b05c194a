// Writing PCM (WAV, FLAC, AIFF, CAF, Wave64, RF64, AU) and lossy (Ogg Vorbis, Ogg Opus, MP3) files through
// libsndfile, with Segue's own float-to-integer conversion.
//
// libsndfile is only handed integers that are already final: 16-bit output is dithered (seeded TPDF,
// see TpdfDither.h), rounded and clipped here; 24-bit output is rounded and clipped here and passed as the
// top 24 bits of an int. Float output is written as is. So the bytes of a render depend only on its
// samples and the dither seed. The conversion runs in AVX2 vectors where the CPU has them, bit-identical
// to the scalar reference (io/SampleConversion.h); the dither is drawn for a whole chunk first. Lossy
// formats are handed float samples and encoded by libsndfile's codecs; Ogg files get a fixed stream
// serial number (OggSerial.h), so they too are bit-identical from run to run.
//
// Threads: [control]. One writer is used by one thread.

#include "segue/core/AudioFile.h"

#include "io/OggSerial.h"
#include "io/SampleConversion.h"
#include "io/SndfileSupport.h"
#include "io/TpdfDither.h"

#include "segue/core/Threading.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

namespace segue {

namespace {

constexpr int64_t chunkFramesMax = 4096;
constexpr int flacMaxChannels = 8;
constexpr uint32_t kOggSerial = 0x75676553; // "Segu", little-endian

struct FormatEntry {
    FileFormat format;
    const char* name;
    int sfMajor;
    int sfLossySub;    // the codec of a lossy format; 0 for PCM
    const char* label; // in messages
};

constexpr FormatEntry kFormats[] = {
    {FileFormat::Wav, "wav", SF_FORMAT_WAV, 0, "WAV"},
    {FileFormat::Flac, "flac", SF_FORMAT_FLAC, 0, "FLAC"},
    {FileFormat::Aiff, "aiff", SF_FORMAT_AIFF, 0, "AIFF"},
    {FileFormat::Caf, "caf", SF_FORMAT_CAF, 0, "CAF"},
    {FileFormat::W64, "w64", SF_FORMAT_W64, 0, "Wave64"},
    {FileFormat::Rf64, "rf64", SF_FORMAT_RF64, 0, "RF64"},
    {FileFormat::Au, "au", SF_FORMAT_AU, 0, "AU"},
    {FileFormat::OggVorbis, "ogg", SF_FORMAT_OGG, SF_FORMAT_VORBIS, "Ogg Vorbis"},
    {FileFormat::OggOpus, "opus", SF_FORMAT_OGG, SF_FORMAT_OPUS, "Ogg Opus"},
    {FileFormat::Mp3, "mp3", SF_FORMAT_MPEG, SF_FORMAT_MPEG_LAYER_III, "MP3"},
};

const FormatEntry& entry(FileFormat format) {
    for (const FormatEntry& e : kFormats)
        if (e.format == format) return e;
    return kFormats[0];
}

std::string formatNames() {
    std::string names;
    for (const FormatEntry& e : kFormats)
        names += (names.empty() ? "" : ", ") + std::string(e.name);
    return names;
}

// The rates the Opus and MP3 encoders take (libopus; MPEG-1, -2 and -2.5 layer III).
constexpr int kOpusRates[] = {8000, 12000, 16000, 24000, 48000};
constexpr int kMp3Rates[] = {8000, 11025, 12000, 16000, 22050, 24000, 32000, 44100, 48000};

template <size_t N> bool contains(const int (&rates)[N], int rate) {
    return std::find(std::begin(rates), std::end(rates), rate) != std::end(rates);
}

template <size_t N> std::string rateList(const int (&rates)[N]) {
    std::string list;
    for (const int r : rates)
        list += (list.empty() ? "" : ", ") + std::to_string(r);
    return list;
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
            return makeError(ErrorCode::InvalidArgument, m_path + ": non-finite sample at frame " +
                                                             std::to_string(m_framesWritten + i / channels) +
                                                             ", channel " + std::to_string(i % channels) +
                                                             " (expected finite samples)");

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
        // libsndfile picks a random Ogg serial number: a fixed one keeps renders bit-identical.
        if (m_config.format == FileFormat::OggVorbis || m_config.format == FileFormat::OggOpus)
            return io::setOggSerial(m_path, kOggSerial);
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

int sfFormat(const AudioWriterConfig& config) {
    const FormatEntry& e = entry(config.format);
    // A WAV with speaker positions is WAVE_FORMAT_EXTENSIBLE: the only WAV header with a channel mask.
    const int major = config.format == FileFormat::Wav && config.layout ? SF_FORMAT_WAVEX : e.sfMajor;
    return major | (e.sfLossySub != 0 ? e.sfLossySub : sfSubFormat(config.sampleFormat));
}

// libsndfile's position of each speaker of `layout`, in channel order, as `format` stores them; empty
// when it stores none. WAV and RF64: the WAVE_FORMAT_EXTENSIBLE channel mask, whose bits follow from the
// positions (LEFT 0x1, RIGHT 0x2, CENTER 0x4, LFE 0x8, REAR_LEFT 0x10, REAR_RIGHT 0x20, SIDE_LEFT 0x200,
// SIDE_RIGHT 0x400), so each layout's mask is the one SpeakerLayout.h states. AIFF and CAF: a channel
// layout tag, which libsndfile has for mono, stereo, quad and 5.1 (MPEG 5.1 A, whose surrounds it calls
// REAR_*), not for 7.1.
std::vector<int> sndfileChannelMap(spatial::Layout layout, FileFormat format) {
    const bool wavLike = format == FileFormat::Wav || format == FileFormat::Rf64;
    const bool tagged = format == FileFormat::Aiff || format == FileFormat::Caf;
    if (!wavLike && !(tagged && layout != spatial::Layout::Surround71)) return {};
    const spatial::SpeakerLayout& speakers = spatial::speakerLayout(layout);
    struct Position {
        const char* name;
        int sfPosition;
    };
    const int side = wavLike ? SF_CHANNEL_MAP_SIDE_LEFT : SF_CHANNEL_MAP_REAR_LEFT;
    const Position positions[] = {
        {"L", SF_CHANNEL_MAP_LEFT},
        {"FL", SF_CHANNEL_MAP_LEFT},
        {"R", SF_CHANNEL_MAP_RIGHT},
        {"FR", SF_CHANNEL_MAP_RIGHT},
        {"C", SF_CHANNEL_MAP_CENTER},
        {"LFE", SF_CHANNEL_MAP_LFE},
        {"BL", SF_CHANNEL_MAP_REAR_LEFT},
        {"Lb", SF_CHANNEL_MAP_REAR_LEFT},
        {"BR", SF_CHANNEL_MAP_REAR_RIGHT},
        {"Rb", SF_CHANNEL_MAP_REAR_RIGHT},
        {"Ls", side},
        {"Rs", side + 1},
    };
    static_assert(SF_CHANNEL_MAP_SIDE_RIGHT == SF_CHANNEL_MAP_SIDE_LEFT + 1 &&
                  SF_CHANNEL_MAP_REAR_RIGHT == SF_CHANNEL_MAP_REAR_LEFT + 1);
    std::vector<int> map(size_t(speakers.channels), SF_CHANNEL_MAP_INVALID);
    for (int c = 0; c < speakers.channels; ++c)
        for (const Position& p : positions)
            if (std::string(p.name) == speakers.names[size_t(c)]) map[size_t(c)] = p.sfPosition;
    if (layout == spatial::Layout::Mono) map[0] = wavLike ? SF_CHANNEL_MAP_CENTER : SF_CHANNEL_MAP_MONO;
    return map;
}

} // namespace

Result<void> checkWriterConfig(const AudioWriterConfig& config) {
    const FormatEntry& e = entry(config.format);
    const std::string combination = std::string(e.name) + " " + toString(config.sampleFormat);
    if (config.channels < 1)
        return makeError(ErrorCode::InvalidArgument,
                         std::to_string(config.channels) + " channels, expected at least 1");
    if (config.sampleRate < 1)
        return makeError(ErrorCode::InvalidArgument,
                         "sample rate " + std::to_string(config.sampleRate) + " Hz, expected > 0");
    if (e.sfLossySub != 0 && config.sampleFormat != SampleFormat::Float32)
        return makeError(ErrorCode::InvalidArgument, std::string(e.label) +
                                                         " is lossy: it is encoded from 32f samples, not " +
                                                         toString(config.sampleFormat) + "-bit integers");
    if (config.format == FileFormat::Flac && config.sampleFormat == SampleFormat::Float32)
        return makeError(ErrorCode::InvalidArgument,
                         combination + " is not possible: FLAC stores 16 or 24-bit integers");
    if (config.format == FileFormat::Flac && config.channels > flacMaxChannels)
        return makeError(ErrorCode::InvalidArgument, "FLAC stores at most " +
                                                         std::to_string(flacMaxChannels) + " channels, got " +
                                                         std::to_string(config.channels));
    if (config.format == FileFormat::OggOpus && !contains(kOpusRates, config.sampleRate))
        return makeError(ErrorCode::InvalidArgument, "Ogg Opus stores " + rateList(kOpusRates) + " Hz, not " +
                                                         std::to_string(config.sampleRate) + " Hz");
    if (config.format == FileFormat::Mp3 && !contains(kMp3Rates, config.sampleRate))
        return makeError(ErrorCode::InvalidArgument, "MP3 stores " + rateList(kMp3Rates) + " Hz, not " +
                                                         std::to_string(config.sampleRate) + " Hz");
    if (config.format == FileFormat::Mp3 && config.channels > 2)
        return makeError(ErrorCode::InvalidArgument,
                         "MP3 stores 1 or 2 channels, got " + std::to_string(config.channels));
    if (config.layout) {
        const spatial::SpeakerLayout& speakers = spatial::speakerLayout(*config.layout);
        if (speakers.channels != config.channels)
            return makeError(ErrorCode::InvalidArgument,
                             std::string("layout ") + spatial::toString(*config.layout) + " has " +
                                 std::to_string(speakers.channels) + " channels, got " +
                                 std::to_string(config.channels));
        if ((config.format == FileFormat::OggVorbis || config.format == FileFormat::OggOpus) &&
            speakers.lfeChannel >= 0)
            return makeError(ErrorCode::InvalidArgument,
                             std::string(e.label) + " cannot store " + spatial::toString(*config.layout) +
                                 ": its channel order puts the centre second and the LFE last, not "
                                 "SMPTE's L R C LFE (write WAV, FLAC, RF64, AIFF or CAF)");
    }
    SF_INFO sfInfo{};
    sfInfo.samplerate = config.sampleRate;
    sfInfo.channels = config.channels;
    sfInfo.format = sfFormat(config);
    if (!sf_format_check(&sfInfo))
        return makeError(ErrorCode::InvalidArgument, "libsndfile cannot write " + combination + " with " +
                                                         std::to_string(config.channels) + " channels at " +
                                                         std::to_string(config.sampleRate) + " Hz");
    return {};
}

Result<std::unique_ptr<AudioFileWriter>> AudioFileWriter::create(const std::string& path,
                                                                 const AudioWriterConfig& config) {
    if (path.empty()) return makeError(ErrorCode::InvalidArgument, "audio writer: empty output path");
    if (auto ok = checkWriterConfig(config); !ok)
        return makeError(ok.error().code, path + ": " + ok.error().message);
    SF_INFO sfInfo{};
    sfInfo.samplerate = config.sampleRate;
    sfInfo.channels = config.channels;
    sfInfo.format = sfFormat(config);

    io::SndfileHandle handle(sf_open(path.c_str(), SFM_WRITE, &sfInfo));
    if (!handle) return makeError(ErrorCode::WriteFailed, path + ": cannot create: " + sf_strerror(nullptr));
    // The PEAK chunk of float WAV/AIFF carries a time stamp: without it, the same samples give the same
    // bytes.
    sf_command(handle.get(), SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
    if (std::vector<int> map =
            config.layout ? sndfileChannelMap(*config.layout, config.format) : std::vector<int>{};
        !map.empty()) {
        if (sf_command(handle.get(), SFC_SET_CHANNEL_MAP_INFO, map.data(), int(sizeof(int) * map.size())) !=
            SF_TRUE)
            return makeError(ErrorCode::WriteFailed,
                             path + ": libsndfile did not take the speaker positions of " +
                                 spatial::toString(*config.layout) + " for " + entry(config.format).label);
    }

    return std::unique_ptr<AudioFileWriter>(std::make_unique<SndfileWriter>(path, config, std::move(handle)));
}

Result<FileFormat> parseFileFormat(const std::string& text) {
    const std::string lower = lowerCase(text);
    if (lower == "vorbis") return FileFormat::OggVorbis;
    for (const FormatEntry& e : kFormats)
        if (lower == e.name) return e.format;
    return makeError(ErrorCode::InvalidArgument, "file format '" + text + "': Segue writes " + formatNames());
}

Result<FileFormat> fileFormatForPath(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.rfind('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
        return makeError(ErrorCode::InvalidArgument,
                         path + ": no extension to tell the format by (Segue writes " + formatNames() + ")");
    const std::string ext = lowerCase(path.substr(dot + 1));
    if (ext == "aif") return FileFormat::Aiff;
    if (ext == "snd") return FileFormat::Au;
    if (ext == "oga") return FileFormat::OggVorbis;
    for (const FormatEntry& e : kFormats)
        if (ext == e.name) return e.format;
    return makeError(ErrorCode::InvalidArgument,
                     path + ": Segue does not write ." + ext + " files (it writes " + formatNames() + ")");
}

bool isLossy(FileFormat format) noexcept {
    return entry(format).sfLossySub != 0;
}

Result<SampleFormat> parseSampleFormat(const std::string& text) {
    const std::string lower = lowerCase(text);
    if (lower == "16") return SampleFormat::Int16;
    if (lower == "24") return SampleFormat::Int24;
    if (lower == "32f") return SampleFormat::Float32;
    return makeError(ErrorCode::InvalidArgument, "sample format '" + text + "': expected 16, 24 or 32f");
}

const char* toString(FileFormat format) noexcept {
    return entry(format).name;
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
