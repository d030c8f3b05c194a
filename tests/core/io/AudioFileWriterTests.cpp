// Writer round trips: float bit-exact, 16-bit TPDF dither statistics, 24-bit rounding, FLAC and AIFF,
// exact frame counts for any block size, clipping, and byte-identical output for the same dither seed;
// speaker layouts: the WAVE_FORMAT_EXTENSIBLE channel mask at its byte offset, RF64, AIFF and CAF maps.

#include "TestSupport.h"

#include "segue/core/AudioFile.h"

#include <catch2/catch.hpp>
#include <sndfile.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

using namespace segue;

namespace {

std::string readAllBytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
}

// Writes `samples` with `config`, in blocks of the given sizes (cycled), and returns framesWritten.
int64_t writeFile(const std::string& path, const AudioWriterConfig& config, const std::vector<float>& samples,
                  const std::vector<int64_t>& blockFrames = {}) {
    auto writer = AudioFileWriter::create(path, config);
    REQUIRE(writer.ok());
    const int64_t frames = int64_t(samples.size()) / config.channels;
    int64_t done = 0;
    for (size_t block = 0; done < frames; ++block) {
        const int64_t size = blockFrames.empty() ? frames : blockFrames[block % blockFrames.size()];
        const int64_t count = std::min(size, frames - done);
        REQUIRE((*writer)->write(samples.data() + done * config.channels, count).ok());
        done += count;
    }
    const int64_t written = (*writer)->framesWritten();
    REQUIRE((*writer)->close().ok());
    return written;
}

DecodedAudio decode(const std::string& path) {
    auto decoded = decodeAudioFile(path, AudioLimits{.maxChannels = 8});
    if (!decoded) FAIL(decoded.error().describe());
    return std::move(decoded).value();
}

struct ErrorStats {
    double maxAbsLsb = 0.0;
    double rmsLsb = 0.0;
    double meanLsb = 0.0;
};

ErrorStats errorInLsb(const std::vector<float>& original, const std::vector<float>& decoded,
                      double lsbPerUnit) {
    REQUIRE(original.size() == decoded.size());
    ErrorStats stats;
    double sum = 0.0, sumSquares = 0.0;
    for (size_t i = 0; i < original.size(); ++i) {
        const double error = (double(decoded[i]) - double(original[i])) * lsbPerUnit;
        stats.maxAbsLsb = std::max(stats.maxAbsLsb, std::fabs(error));
        sum += error;
        sumSquares += error * error;
    }
    stats.meanLsb = sum / double(original.size());
    stats.rmsLsb = std::sqrt(sumSquares / double(original.size()));
    return stats;
}

} // namespace

TEST_CASE("float WAV decodes back bit-exact, values above full scale included", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-float");
    std::vector<float> samples = test::sine(441.0, 44100, 4410, 2, 0.8);
    samples[10] = 1.5f; // float output is not clipped
    samples[11] = -2.25f;
    samples[12] = 1.0e-40f; // a denormal survives
    samples[13] = -0.0f;
    const std::string path = dir + "/float.wav";
    writeFile(path, {.format = FileFormat::Wav, .sampleFormat = SampleFormat::Float32, .sampleRate = 44100},
              samples);

    const DecodedAudio decoded = decode(path);
    CHECK(decoded.info.container == "WAV");
    CHECK(decoded.info.encoding == "FLOAT");
    CHECK(decoded.info.sampleRate == 44100);
    CHECK(decoded.info.channels == 2);
    CHECK(decoded.info.frames == 4410);
    REQUIRE(decoded.samples.size() == samples.size());
    CHECK(std::memcmp(decoded.samples.data(), samples.data(), samples.size() * sizeof(float)) == 0);
}

TEST_CASE("16-bit write: TPDF dither error within 1.5 LSB peak and 0.5 LSB RMS", "[io][writer]") {
    // Expectation: TPDF dither d = u1 - u2 (u uniform on [0,1)) is triangular on (-1, 1) LSB, variance 1/6;
    // rounding adds 1/12, and with TPDF the two add independently of the signal: total error variance
    // 1/4 LSB^2, RMS 0.5 LSB; |error| < |d| + 0.5 < 1.5 LSB. Plain rounding without dither would give an
    // RMS of 0.289 LSB, so the RMS bound also proves the dither is there.
    // Statistical margin: with 96000 samples the RMS estimate has a standard deviation of about 0.001 LSB;
    // the bound 0.5 +- 0.01 LSB is ten of those.
    const std::string dir = test::makeTempDir("io-writer-16");
    const std::vector<float> samples = test::sine(997.0, 48000, 48000, 2, 0.5);
    const std::string path = dir + "/dither.wav";
    writeFile(path, {.format = FileFormat::Wav, .sampleFormat = SampleFormat::Int16, .ditherSeed = 7},
              samples);

    const DecodedAudio decoded = decode(path);
    CHECK(decoded.info.encoding == "PCM_16");
    CHECK(decoded.info.frames == 48000);
    const ErrorStats stats = errorInLsb(samples, decoded.samples, 32768.0);
    CHECK(stats.maxAbsLsb < 1.5);
    CHECK(stats.maxAbsLsb > 1.0); // the triangular tails are reached: dither, not plain rounding
    CHECK(stats.rmsLsb == Approx(0.5).margin(0.01));
    CHECK(std::fabs(stats.meanLsb) < 0.01);
}

TEST_CASE("24-bit round trip is within half an LSB (rounding, no dither)", "[io][writer]") {
    // Rounding to nearest bounds the error by 0.5 LSB (1/16777216). (Its RMS is not the uniform 0.289 LSB:
    // a float above 0.5 has only 24 significant bits, so it sits on a 0.5-LSB grid.)
    const std::string dir = test::makeTempDir("io-writer-24");
    const std::vector<float> samples = test::sine(1234.5, 96000, 20000, 2, 0.9);
    for (const FileFormat format : {FileFormat::Wav, FileFormat::Flac, FileFormat::Aiff, FileFormat::Caf,
                                    FileFormat::W64, FileFormat::Rf64, FileFormat::Au}) {
        const std::string path = dir + "/sine24." + toString(format);
        writeFile(path, {.format = format, .sampleFormat = SampleFormat::Int24, .sampleRate = 96000},
                  samples);
        const DecodedAudio decoded = decode(path);
        INFO(path);
        CHECK(decoded.info.encoding == "PCM_24");
        CHECK(decoded.info.frames == 20000);
        const ErrorStats stats = errorInLsb(samples, decoded.samples, 8388608.0);
        CHECK(stats.maxAbsLsb <= 0.5);
        CHECK(stats.maxAbsLsb > 0.25);          // it was quantised
        CHECK(std::fabs(stats.meanLsb) < 0.01); // round half to even: no DC bias from the ties
    }
}

TEST_CASE("FLAC and AIFF decode to exactly what WAV decodes to", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-containers");
    const std::vector<float> samples = test::sine(440.0, 48000, 9600, 2, 0.7);
    for (const SampleFormat sampleFormat :
         {SampleFormat::Int16, SampleFormat::Int24, SampleFormat::Float32}) {
        const AudioWriterConfig wavConfig{
            .format = FileFormat::Wav, .sampleFormat = sampleFormat, .ditherSeed = 3};
        const std::string wavPath = dir + "/ref-" + toString(sampleFormat) + ".wav";
        writeFile(wavPath, wavConfig, samples);
        const DecodedAudio reference = decode(wavPath);

        for (const FileFormat format : {FileFormat::Flac, FileFormat::Aiff}) {
            if (format == FileFormat::Flac && sampleFormat == SampleFormat::Float32) continue;
            AudioWriterConfig config = wavConfig;
            config.format = format;
            const std::string path = dir + "/copy-" + toString(sampleFormat) + "." + toString(format);
            writeFile(path, config, samples);
            const DecodedAudio decoded = decode(path);
            INFO(path);
            CHECK(decoded.info.container == (format == FileFormat::Flac ? "FLAC" : "AIFF"));
            CHECK(decoded.info.frames == 9600);
            REQUIRE(decoded.samples.size() == reference.samples.size());
            CHECK(std::memcmp(decoded.samples.data(), reference.samples.data(),
                              reference.samples.size() * sizeof(float)) == 0);
        }
    }
}

TEST_CASE("frame counts are exact for any block size, and blocking does not change the bytes",
          "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-blocks");
    const int64_t frames = 12345;
    const std::vector<float> samples = test::sine(300.0, 48000, frames, 2, 0.5);
    for (const FileFormat format : {FileFormat::Wav, FileFormat::Flac, FileFormat::Aiff}) {
        const AudioWriterConfig config{
            .format = format, .sampleFormat = SampleFormat::Int16, .ditherSeed = 11};
        const std::string whole = dir + "/whole." + toString(format);
        const std::string blocked = dir + "/blocked." + toString(format);
        CHECK(writeFile(whole, config, samples) == frames);
        // 1, a prime, and more than the writer's internal 4096-frame chunk.
        CHECK(writeFile(blocked, config, samples, {1, 7, 5000, 13}) == frames);
        auto info = probeAudioFile(blocked);
        REQUIRE(info.ok());
        CHECK(info->frames == frames);
        CHECK(readAllBytes(whole) == readAllBytes(blocked));
    }
}

TEST_CASE("the same dither seed writes identical bytes, another seed does not", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-seed");
    const std::vector<float> samples = test::sine(1000.0, 48000, 4800, 2, 0.25);
    const AudioWriterConfig config{.sampleFormat = SampleFormat::Int16, .ditherSeed = 42};
    AudioWriterConfig otherSeed = config;
    otherSeed.ditherSeed = 43;
    writeFile(dir + "/a.wav", config, samples);
    writeFile(dir + "/b.wav", config, samples);
    writeFile(dir + "/c.wav", otherSeed, samples);
    const std::string a = readAllBytes(dir + "/a.wav");
    CHECK(a.size() == 44 + 4800 * 2 * 2); // canonical 44-byte header, nothing else
    CHECK(a == readAllBytes(dir + "/b.wav"));
    CHECK(a != readAllBytes(dir + "/c.wav"));

    // Float files carry no time-stamped PEAK chunk, so they are reproducible too.
    const AudioWriterConfig floatConfig{.sampleFormat = SampleFormat::Float32};
    writeFile(dir + "/f1.wav", floatConfig, samples);
    writeFile(dir + "/f2.wav", floatConfig, samples);
    CHECK(readAllBytes(dir + "/f1.wav") == readAllBytes(dir + "/f2.wav"));
}

TEST_CASE("integer output clips to full scale and decodes into -1 to 1 (1 excluded)", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-clip");
    const std::vector<float> samples = {1.5f, -1.5f, 4.0f, -4.0f};
    writeFile(dir + "/clip16.wav", {.sampleFormat = SampleFormat::Int16, .channels = 1}, samples);
    writeFile(dir + "/clip24.wav", {.sampleFormat = SampleFormat::Int24, .channels = 1}, samples);
    const DecodedAudio decoded16 = decode(dir + "/clip16.wav");
    const DecodedAudio decoded24 = decode(dir + "/clip24.wav");
    CHECK(decoded16.samples == std::vector<float>{32767.0f / 32768.0f, -1.0f, 32767.0f / 32768.0f, -1.0f});
    CHECK(decoded24.samples ==
          std::vector<float>{8388607.0f / 8388608.0f, -1.0f, 8388607.0f / 8388608.0f, -1.0f});
}

TEST_CASE("writer refuses what it cannot write", "[io][writer]") {
    const std::string dir = test::makeTempDir("io-writer-errors");
    auto flacFloat = AudioFileWriter::create(
        dir + "/x.flac", {.format = FileFormat::Flac, .sampleFormat = SampleFormat::Float32});
    REQUIRE_FALSE(flacFloat.ok());
    CHECK(flacFloat.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(flacFloat.error().message, Catch::Contains("flac 32f") && Catch::Contains("x.flac"));

    auto noChannels = AudioFileWriter::create(dir + "/y.wav", {.channels = 0});
    REQUIRE_FALSE(noChannels.ok());
    CHECK(noChannels.error().code == ErrorCode::InvalidArgument);

    auto noFolder = AudioFileWriter::create(dir + "/missing/z.wav", {});
    REQUIRE_FALSE(noFolder.ok());
    CHECK(noFolder.error().code == ErrorCode::WriteFailed);
    CHECK_THAT(noFolder.error().message, Catch::Contains("missing/z.wav"));

    auto writer = AudioFileWriter::create(dir + "/w.wav", {.channels = 2});
    REQUIRE(writer.ok());
    const std::vector<float> bad = {0.0f, 0.0f, 0.0f, NAN};
    auto refused = (*writer)->write(bad.data(), 2);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(refused.error().message, Catch::Contains("frame 1, channel 1"));
    CHECK((*writer)->framesWritten() == 0);
    REQUIRE((*writer)->close().ok());
    const std::vector<float> good = {0.0f, 0.0f};
    auto afterClose = (*writer)->write(good.data(), 1);
    REQUIRE_FALSE(afterClose.ok());
    CHECK(afterClose.error().code == ErrorCode::WriteFailed);
}

TEST_CASE("lossy formats encode a sine that decodes to the same level and length", "[io][writer]") {
    // Ogg Vorbis, Ogg Opus and MP3 through libsndfile's codecs: a 1 kHz sine at -6 dBFS (RMS -9.03 dBFS)
    // comes back within 0.5 dB, and the decoded length is the written one (MP3 within one frame of 1152).
    const std::string dir = test::makeTempDir("io-writer-lossy");
    const std::vector<float> samples = test::sine(1000.0, 48000, 48000, 2, 0.5);
    for (const FileFormat format : {FileFormat::OggVorbis, FileFormat::OggOpus, FileFormat::Mp3}) {
        const std::string path = dir + "/sine." + toString(format);
        INFO(path);
        writeFile(path, {.format = format, .sampleFormat = SampleFormat::Float32, .sampleRate = 48000},
                  samples);
        const DecodedAudio decoded = decode(path);
        CHECK(decoded.info.channels == 2);
        CHECK(std::llabs(decoded.info.frames - 48000) <= (format == FileFormat::Mp3 ? 1152 : 0));
        const SignalStats stats =
            measureSignal(decoded.samples.data(), decoded.info.frames, 2, decoded.info.sampleRate);
        CHECK(std::fabs(stats.rmsDbfs - (-9.0309)) < 0.5);
        // Bit-identical from run to run (Ogg: the writer fixes libsndfile's random stream serial number).
        const std::string again = dir + "/again." + toString(format);
        writeFile(again, {.format = format, .sampleFormat = SampleFormat::Float32, .sampleRate = 48000},
                  samples);
        CHECK(readAllBytes(path) == readAllBytes(again));
    }
}

TEST_CASE("writer configurations a format cannot store are refused before any file exists", "[io][writer]") {
    auto lossyInt = checkWriterConfig({.format = FileFormat::OggVorbis, .sampleFormat = SampleFormat::Int16});
    REQUIRE_FALSE(lossyInt.ok());
    CHECK_THAT(lossyInt.error().message, Catch::Contains("lossy"));
    auto opusRate = checkWriterConfig(
        {.format = FileFormat::OggOpus, .sampleFormat = SampleFormat::Float32, .sampleRate = 44100});
    REQUIRE_FALSE(opusRate.ok());
    CHECK_THAT(opusRate.error().message, Catch::Contains("44100"));
    auto mp3Channels =
        checkWriterConfig({.format = FileFormat::Mp3, .sampleFormat = SampleFormat::Float32, .channels = 6});
    REQUIRE_FALSE(mp3Channels.ok());
    CHECK(checkWriterConfig({.format = FileFormat::Caf, .sampleFormat = SampleFormat::Float32}).ok());
}

TEST_CASE("a file name's extension names its format, and no other is guessed", "[io][writer]") {
    CHECK(*fileFormatForPath("a/b.WAV") == FileFormat::Wav);
    CHECK(*fileFormatForPath("x.aif") == FileFormat::Aiff);
    CHECK(*fileFormatForPath("x.oga") == FileFormat::OggVorbis);
    CHECK(*fileFormatForPath("x.ogg") == FileFormat::OggVorbis);
    CHECK(*fileFormatForPath("x.opus") == FileFormat::OggOpus);
    CHECK(*fileFormatForPath("x.mp3") == FileFormat::Mp3);
    CHECK(*fileFormatForPath("x.rf64") == FileFormat::Rf64);
    CHECK_THAT(fileFormatForPath("x.voc").error().message, Catch::Contains(".voc"));
    CHECK_THAT(fileFormatForPath("dir.d/out").error().message, Catch::Contains("no extension"));
}

TEST_CASE("format names parse and print", "[io][writer]") {
    CHECK(*parseFileFormat("wav") == FileFormat::Wav);
    CHECK(*parseFileFormat("FLAC") == FileFormat::Flac);
    CHECK(*parseFileFormat("aiff") == FileFormat::Aiff);
    CHECK(*parseSampleFormat("16") == SampleFormat::Int16);
    CHECK(*parseSampleFormat("24") == SampleFormat::Int24);
    CHECK(*parseSampleFormat("32f") == SampleFormat::Float32);
    CHECK(*parseFileFormat("mp3") == FileFormat::Mp3);
    CHECK(*parseFileFormat("vorbis") == FileFormat::OggVorbis);
    CHECK(parseFileFormat("voc").error().code == ErrorCode::InvalidArgument);
    CHECK_THAT(parseSampleFormat("32").error().message, Catch::Contains("'32'"));
    for (const FileFormat format :
         {FileFormat::Wav, FileFormat::Flac, FileFormat::Aiff, FileFormat::Caf, FileFormat::W64,
          FileFormat::Rf64, FileFormat::Au, FileFormat::OggVorbis, FileFormat::OggOpus, FileFormat::Mp3}) {
        CHECK(*parseFileFormat(toString(format)) == format);
        CHECK(*fileFormatForPath(std::string("x.") + toString(format)) == format);
    }
    for (const SampleFormat format : {SampleFormat::Int16, SampleFormat::Int24, SampleFormat::Float32})
        CHECK(*parseSampleFormat(toString(format)) == format);
}

namespace {

uint32_t littleEndian(const std::string& bytes, size_t at, int size) {
    uint32_t value = 0;
    for (int i = size - 1; i >= 0; --i)
        value = value << 8 | uint8_t(bytes[at + size_t(i)]);
    return value;
}

// The byte offset of chunk `id` of a RIFF (or RF64) file: its 4-byte id, then its size, then its data.
size_t findChunk(const std::string& bytes, const char* id) {
    for (size_t at = 12; at + 8 <= bytes.size();) {
        if (bytes.compare(at, 4, id) == 0) return at;
        at += 8 + littleEndian(bytes, at + 4, 4);
        at += at & 1;
    }
    return std::string::npos;
}

struct LayoutCase {
    spatial::Layout layout;
    uint32_t mask;
};
constexpr LayoutCase kLayoutCases[] = {{spatial::Layout::Mono, 0x4},
                                       {spatial::Layout::Stereo, 0x3},
                                       {spatial::Layout::Quad, 0x33},
                                       {spatial::Layout::Surround51, 0x60F},
                                       {spatial::Layout::Surround71, 0x63F}};

// Frames whose channel c is c + 1 tenths, to see that the order survives a round trip.
std::vector<float> channelRamp(int channels, int64_t frames) {
    std::vector<float> samples(size_t(frames) * size_t(channels));
    for (size_t i = 0; i < samples.size(); ++i)
        samples[i] = 0.1f * float(i % size_t(channels) + 1) * (i / size_t(channels) % 2 ? -1.0f : 1.0f);
    return samples;
}

} // namespace

TEST_CASE("a WAV with a layout is WAVE_FORMAT_EXTENSIBLE with the layout's channel mask at byte 40",
          "[io][writer][layout]") {
    const std::string dir = test::makeTempDir("io-writer-mask");
    for (const LayoutCase& c : kLayoutCases) {
        const int channels = spatial::speakerLayout(c.layout).channels;
        for (const SampleFormat format : {SampleFormat::Int16, SampleFormat::Int24, SampleFormat::Float32}) {
            const std::string path =
                dir + "/" + spatial::toString(c.layout) + "-" + toString(format) + ".wav";
            INFO(path);
            const std::vector<float> samples = channelRamp(channels, 100);
            writeFile(path, {.sampleFormat = format, .channels = channels, .layout = c.layout}, samples);
            const std::string bytes = readAllBytes(path);
            REQUIRE(bytes.compare(0, 4, "RIFF") == 0);
            REQUIRE(bytes.compare(8, 4, "WAVE") == 0);
            const size_t fmt = findChunk(bytes, "fmt ");
            REQUIRE(fmt == 12);                           // the first chunk: its data starts at byte 20
            CHECK(littleEndian(bytes, fmt + 4, 4) == 40); // WAVEFORMATEXTENSIBLE's size
            CHECK(littleEndian(bytes, 20, 2) == 0xFFFE);  // wFormatTag: WAVE_FORMAT_EXTENSIBLE
            CHECK(littleEndian(bytes, 22, 2) == uint32_t(channels)); // nChannels
            CHECK(littleEndian(bytes, 36, 2) == 22);                 // cbSize
            CHECK(littleEndian(bytes, 40, 4) == c.mask);             // dwChannelMask
            CHECK(littleEndian(bytes, 40, 4) == spatial::speakerLayout(c.layout).wavChannelMask);
            CHECK(littleEndian(bytes, 44, 2) == (format == SampleFormat::Float32 ? 3u : 1u)); // SubFormat
            const DecodedAudio decoded = decode(path);
            CHECK(decoded.info.channels == channels);
            if (format == SampleFormat::Float32) CHECK(decoded.samples == samples);
        }
    }
    // Without a layout nothing changes: WAVE_FORMAT_PCM, a 16-byte fmt chunk, no mask.
    const std::string plain = dir + "/plain.wav";
    writeFile(plain, {.channels = 2}, channelRamp(2, 100));
    const std::string bytes = readAllBytes(plain);
    CHECK(littleEndian(bytes, findChunk(bytes, "fmt ") + 4, 4) == 16);
    CHECK(littleEndian(bytes, 20, 2) == 1);
}

TEST_CASE("RF64, AIFF and CAF carry the layout's speakers (AIFF and CAF not 7.1), FLAC decodes the same",
          "[io][writer][layout]") {
    const std::string dir = test::makeTempDir("io-writer-layout");
    for (const LayoutCase& c : kLayoutCases) {
        const int channels = spatial::speakerLayout(c.layout).channels;
        const std::vector<float> samples = channelRamp(channels, 200);
        std::vector<float> wavSamples;
        for (const FileFormat format :
             {FileFormat::Wav, FileFormat::Rf64, FileFormat::Aiff, FileFormat::Caf, FileFormat::Flac}) {
            const std::string path = dir + "/" + spatial::toString(c.layout) + "." + toString(format);
            INFO(path);
            writeFile(path,
                      {.format = format,
                       .sampleFormat = SampleFormat::Int24,
                       .channels = channels,
                       .layout = c.layout},
                      samples);
            const DecodedAudio decoded = decode(path);
            CHECK(decoded.info.channels == channels);
            if (format == FileFormat::Wav)
                wavSamples = decoded.samples;
            else
                CHECK(decoded.samples == wavSamples);
            if (format == FileFormat::Rf64) {
                const std::string bytes = readAllBytes(path);
                const size_t fmt = findChunk(bytes, "fmt ");
                REQUIRE(fmt != std::string::npos);
                CHECK(littleEndian(bytes, fmt + 8, 2) == 0xFFFE);
                CHECK(littleEndian(bytes, fmt + 8 + 20, 4) == c.mask);
            }
            if (format == FileFormat::Flac) continue; // FLAC's own order for 1..8 channels is SMPTE's
            // What libsndfile reads back as the speakers, channel by channel. WAV and RF64 hold the mask;
            // AIFF and CAF a layout tag, which libsndfile has for every layout but 7.1 (and it calls 5.1's
            // surrounds REAR_*, mono MONO).
            const bool wavLike = format == FileFormat::Wav || format == FileFormat::Rf64;
            SF_INFO info{};
            SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
            REQUIRE(file != nullptr);
            std::vector<int> map(size_t(channels), -1);
            const int got =
                sf_command(file, SFC_GET_CHANNEL_MAP_INFO, map.data(), int(sizeof(int) * map.size()));
            sf_close(file);
            if (!wavLike && c.layout == spatial::Layout::Surround71) {
                CHECK(got == SF_FALSE);
                continue;
            }
            CHECK(got == SF_TRUE);
            const int sideLeft = wavLike ? SF_CHANNEL_MAP_SIDE_LEFT : SF_CHANNEL_MAP_REAR_LEFT;
            const int sideRight = wavLike ? SF_CHANNEL_MAP_SIDE_RIGHT : SF_CHANNEL_MAP_REAR_RIGHT;
            const std::vector<int> expected = [&]() -> std::vector<int> {
                switch (c.layout) {
                case spatial::Layout::Mono:
                    return {wavLike ? SF_CHANNEL_MAP_CENTER : SF_CHANNEL_MAP_MONO};
                case spatial::Layout::Stereo:
                    return {SF_CHANNEL_MAP_LEFT, SF_CHANNEL_MAP_RIGHT};
                case spatial::Layout::Quad:
                    return {SF_CHANNEL_MAP_LEFT, SF_CHANNEL_MAP_RIGHT, SF_CHANNEL_MAP_REAR_LEFT,
                            SF_CHANNEL_MAP_REAR_RIGHT};
                case spatial::Layout::Surround51:
                    return {SF_CHANNEL_MAP_LEFT,
                            SF_CHANNEL_MAP_RIGHT,
                            SF_CHANNEL_MAP_CENTER,
                            SF_CHANNEL_MAP_LFE,
                            sideLeft,
                            sideRight};
                case spatial::Layout::Surround71:
                    return {SF_CHANNEL_MAP_LEFT,      SF_CHANNEL_MAP_RIGHT,     SF_CHANNEL_MAP_CENTER,
                            SF_CHANNEL_MAP_LFE,       SF_CHANNEL_MAP_REAR_LEFT, SF_CHANNEL_MAP_REAR_RIGHT,
                            SF_CHANNEL_MAP_SIDE_LEFT, SF_CHANNEL_MAP_SIDE_RIGHT};
                }
                return {};
            }();
            CHECK(map == expected);
        }
    }
}

TEST_CASE("a layout the format cannot store, or one that disagrees with the channels, is refused",
          "[io][writer][layout]") {
    const auto mismatch = checkWriterConfig({.channels = 2, .layout = spatial::Layout::Surround51});
    REQUIRE_FALSE(mismatch.ok());
    CHECK(mismatch.error().message == "layout 5.1 has 6 channels, got 2");
    const auto vorbis = checkWriterConfig({.format = FileFormat::OggVorbis,
                                           .sampleFormat = SampleFormat::Float32,
                                           .channels = 6,
                                           .layout = spatial::Layout::Surround51});
    REQUIRE_FALSE(vorbis.ok());
    CHECK(vorbis.error().message == "Ogg Vorbis cannot store 5.1: its channel order puts the centre second "
                                    "and the LFE last, not SMPTE's L R "
                                    "C LFE (write WAV, FLAC, RF64, AIFF or CAF)");
    const auto opus = checkWriterConfig({.format = FileFormat::OggOpus,
                                         .sampleFormat = SampleFormat::Float32,
                                         .channels = 8,
                                         .layout = spatial::Layout::Surround71});
    REQUIRE_FALSE(opus.ok());
    CHECK_THAT(opus.error().message, Catch::StartsWith("Ogg Opus cannot store 7.1"));
    // Quad has the same order in Vorbis (FL FR BL BR): allowed.
    CHECK(checkWriterConfig({.format = FileFormat::OggVorbis,
                             .sampleFormat = SampleFormat::Float32,
                             .channels = 4,
                             .layout = spatial::Layout::Quad})
              .ok());
    auto created = AudioFileWriter::create(test::makeTempDir("io-writer-layout-refused") + "/x.wav",
                                           {.channels = 8, .layout = spatial::Layout::Surround51});
    REQUIRE_FALSE(created.ok());
    CHECK_THAT(created.error().message, Catch::EndsWith("x.wav: layout 5.1 has 6 channels, got 8"));
}
