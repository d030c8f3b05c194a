#pragma once
// Audio files in and out, through libsndfile (kept out of this header).
//
// Audio files are hostile input: every reader checks the container and codec, the channel count, the
// sample rate and the size against AudioLimits before it decodes a frame, and reports a truncated or
// corrupt body instead of returning garbage. Decoding runs on the loader thread or the control thread,
// never on the audio thread.
//
// Threads: every function here is [control] or [loader]; none may be called on the audio thread.

#include "segue/core/Error.h"
#include "segue/core/spatial/SpeakerLayout.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace segue {

struct AudioLimits {
    int minSampleRate = 8000;
    int maxSampleRate = 192000;
    int maxChannels = 2;                        // voices play mono and stereo sounds
    int64_t maxFrames = int64_t{192000} * 3600; // an hour at 192 kHz
    int64_t maxFileBytes = int64_t{2} << 30;    // 2 GiB
};

struct AudioFileInfo {
    std::string path;
    std::string container; // "WAV", "AIFF", "FLAC", "OGG" ...
    std::string encoding;  // "PCM_16", "PCM_24", "FLOAT", "VORBIS", "OPUS" ...
    int sampleRate = 0;
    int channels = 0;
    int64_t frames = 0;
    double durationSeconds() const { return sampleRate > 0 ? double(frames) / sampleRate : 0.0; }
};

// [control][loader] Opens the header only and checks it against the limits.
Result<AudioFileInfo> probeAudioFile(const std::string& path, const AudioLimits& limits = {});

// Decoded audio, interleaved 32-bit float.
struct DecodedAudio {
    AudioFileInfo info;
    std::vector<float> samples; // info.frames * info.channels
};

// [control][loader] Decodes a whole file. Rejects non-finite samples and bodies shorter than the header says.
Result<DecodedAudio> decodeAudioFile(const std::string& path, const AudioLimits& limits = {});

// Sequential reader for streaming from disk ([loader] only once opened).
class AudioFileReader {
public:
    // [control][loader]
    static Result<std::unique_ptr<AudioFileReader>> open(const std::string& path,
                                                         const AudioLimits& limits = {});
    virtual ~AudioFileReader() = default;
    virtual const AudioFileInfo& info() const = 0;
    // [loader] Reads up to `frames` interleaved frames; returns frames read (0 at the end) or an error.
    virtual Result<int64_t> read(float* interleaved, int64_t frames) = 0;
    // [loader] Seeks to an absolute frame.
    virtual Result<void> seek(int64_t frame) = 0;
};

// The containers Segue writes, all through libsndfile: PCM (WAV, FLAC, AIFF, CAF, Wave64, RF64, AU) and
// lossy (Ogg Vorbis, Ogg Opus, MP3). Lossy formats are encoded from 32-bit float samples.
enum class FileFormat { Wav, Flac, Aiff, Caf, W64, Rf64, Au, OggVorbis, OggOpus, Mp3 };
enum class SampleFormat { Int16, Int24, Float32 };

// [any] A format's name: "wav" | "flac" | "aiff" | "caf" | "w64" | "rf64" | "au" | "ogg" (also "vorbis") |
// "opus" | "mp3"; a sample format's: "16" | "24" | "32f". Anything else is an InvalidArgument error that
// lists the names.
Result<FileFormat> parseFileFormat(const std::string& text);
Result<SampleFormat> parseSampleFormat(const std::string& text);
// [any] The format a file name's extension says (.wav, .flac, .aif/.aiff, .caf, .w64, .rf64, .au/.snd,
// .ogg/.oga, .opus, .mp3; any case); an InvalidArgument error for no extension or another one.
Result<FileFormat> fileFormatForPath(const std::string& path);
// [any] The name parseFileFormat accepts ("ogg" for OggVorbis), also the usual file extension.
const char* toString(FileFormat format) noexcept;
const char* toString(SampleFormat format) noexcept;
// [any] Ogg Vorbis, Ogg Opus and MP3: encoded from float samples, no --bits.
bool isLossy(FileFormat format) noexcept;

struct AudioWriterConfig {
    FileFormat format = FileFormat::Wav;
    SampleFormat sampleFormat = SampleFormat::Int16;
    int sampleRate = 48000;
    int channels = 2;
    // The speakers of the channels (SMPTE / WAV order, docs/spatial.md); its channel count must be
    // `channels`. WAV is then written as WAVE_FORMAT_EXTENSIBLE with the layout's channel mask, RF64 with
    // the same mask, AIFF and CAF with a channel layout tag (libsndfile has none for 7.1 there); FLAC
    // stores none (its own channel order for 1..8 channels is this one). Ogg Vorbis and Opus refuse 5.1
    // and 7.1 (their channel order differs). Empty: no speaker positions are written (plain WAV).
    std::optional<spatial::Layout> layout;
    // TPDF dither (two uniform variables, +-1 LSB peak each) is applied when writing 16-bit; seeded so
    // that renders stay bit-identical. 24-bit and float are written without dither.
    uint64_t ditherSeed = 1;
};

// [any] Whether AudioFileWriter::create would accept `config` (format and sample format together, the
// channel count and the sample rate the format stores); the error says why not, without a path.
Result<void> checkWriterConfig(const AudioWriterConfig& config);

// [control] Writes interleaved float frames, clipping to full scale for integer formats.
class AudioFileWriter {
public:
    static Result<std::unique_ptr<AudioFileWriter>> create(const std::string& path,
                                                           const AudioWriterConfig& config);
    virtual ~AudioFileWriter() = default;
    virtual Result<void> write(const float* interleaved, int64_t frames) = 0;
    // Flushes and closes; further writes fail. The destructor closes too, ignoring errors.
    virtual Result<void> close() = 0;
    virtual int64_t framesWritten() const = 0;
};

// Measurements of a block of interleaved audio.
struct SignalStats {
    int64_t frames = 0;
    int channels = 0;
    float peak = 0.0f;              // largest |sample|, linear
    double peakDbfs = -300.0;       // -300 for digital silence
    double rmsDbfs = -300.0;        // over all channels
    double integratedLufs = -300.0; // EBU R128 integrated loudness; -300 when gated out (silence)
    int64_t nonFiniteSamples = 0;
};

// [control][loader]
SignalStats measureSignal(const float* interleaved, int64_t frames, int channels, int sampleRate);

// EBU R128 integrated loudness (libebur128) and true peak (BS.1770 Annex 2, libebur128's interpolator in
// SIMD vectors), accumulated block by block (offline renders measure as they go, on a thread of their own).
class LoudnessMeter {
public:
    // `layout`: the BS.1770 weight of each channel (the LFE left out, surrounds at +1.5 dB); empty:
    // libebur128's default assignment (L, R, C, Ls, Rs), right for mono and stereo.
    LoudnessMeter(int channels, int sampleRate, std::optional<spatial::Layout> layout = std::nullopt);
    ~LoudnessMeter();
    LoudnessMeter(const LoudnessMeter&) = delete;
    LoudnessMeter& operator=(const LoudnessMeter&) = delete;
    void add(const float* interleaved, int64_t frames);
    double integratedLufs() const; // -300 when nothing passes the gate
    double truePeakDbtp() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// Golden-audio comparison of two renders.
struct CompareResult {
    int64_t framesA = 0, framesB = 0;
    int channelsA = 0, channelsB = 0;
    int sampleRateA = 0, sampleRateB = 0;
    double maxAbsDiff = 0.0;
    int64_t maxAbsFrame = -1;
    double snrDb = 0.0; // 10 log10(sum a^2 / sum (a-b)^2) over the common length; +inf when identical
    double diffRmsDbfs = -300.0;
    int64_t firstDiffFrame = -1; // -1 when identical over the common length
    int firstDiffChannel = -1;
    bool lengthMismatch() const { return framesA != framesB; }
    bool formatMismatch() const { return channelsA != channelsB || sampleRateA != sampleRateB; }
};

// [control]
CompareResult compareAudio(const DecodedAudio& a, const DecodedAudio& b);

} // namespace segue
