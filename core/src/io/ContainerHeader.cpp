// A small, bounded chunk walker for RIFF/WAVE and IFF/AIFF headers (see ContainerHeader.h).

#include "io/ContainerHeader.h"

#include "io/SndfileSupport.h"

#include <array>
#include <cstring>
#include <fstream>

namespace segue::io {

namespace {

enum class Endian { Little, Big };

uint32_t readU32(const unsigned char* bytes, Endian endian) {
    if (endian == Endian::Little)
        return uint32_t(bytes[0]) | uint32_t(bytes[1]) << 8 | uint32_t(bytes[2]) << 16 |
               uint32_t(bytes[3]) << 24;
    return uint32_t(bytes[3]) | uint32_t(bytes[2]) << 8 | uint32_t(bytes[1]) << 16 | uint32_t(bytes[0]) << 24;
}

// Walks the chunks after a 12-byte RIFF/FORM preamble until `wanted` is found. On success the stream is
// positioned at the chunk's payload and its size is returned. A hostile file cannot make this loop long:
// the number of chunks visited is bounded and every step moves forward.
std::optional<uint32_t> findChunk(std::ifstream& file, const char* wanted, Endian endian) {
    constexpr int maxChunks = 4096;
    std::streamoff position = 12;
    for (int chunk = 0; chunk < maxChunks; ++chunk) {
        file.seekg(position);
        std::array<unsigned char, 8> header{};
        if (!file.read(reinterpret_cast<char*>(header.data()), header.size())) return std::nullopt;
        const uint32_t sizeBytes = readU32(header.data() + 4, endian);
        if (std::memcmp(header.data(), wanted, 4) == 0) return sizeBytes;
        // Chunks are padded to an even length in both RIFF and IFF.
        position += 8 + std::streamoff(sizeBytes) + std::streamoff(sizeBytes & 1u);
    }
    return std::nullopt;
}

} // namespace

std::optional<int64_t> declaredFrames(const std::string& path, int majorFormat, int subFormat, int channels) {
    const int sampleBytes = bytesPerSample(subFormat);
    if (sampleBytes <= 0 || channels <= 0) return std::nullopt;
    const bool isWav = majorFormat == SF_FORMAT_WAV || majorFormat == SF_FORMAT_WAVEX;
    const bool isAiff = majorFormat == SF_FORMAT_AIFF;
    if (!isWav && !isAiff) return std::nullopt;

    std::ifstream file(path, std::ios::binary);
    std::array<unsigned char, 12> preamble{};
    if (!file.read(reinterpret_cast<char*>(preamble.data()), preamble.size())) return std::nullopt;

    if (isWav) {
        Endian endian = Endian::Little;
        if (std::memcmp(preamble.data(), "RIFX", 4) == 0)
            endian = Endian::Big;
        else if (std::memcmp(preamble.data(), "RIFF", 4) != 0)
            return std::nullopt; // RF64 and friends
        if (std::memcmp(preamble.data() + 8, "WAVE", 4) != 0) return std::nullopt;
        const auto dataBytes = findChunk(file, "data", endian);
        // 0 and 0xFFFFFFFF are what streaming writers leave when they cannot seek back to patch the size.
        if (!dataBytes || *dataBytes == 0 || *dataBytes == 0xFFFFFFFFu) return std::nullopt;
        return int64_t(*dataBytes) / (int64_t(sampleBytes) * channels);
    }

    if (std::memcmp(preamble.data(), "FORM", 4) != 0) return std::nullopt;
    if (std::memcmp(preamble.data() + 8, "AIFF", 4) != 0 && std::memcmp(preamble.data() + 8, "AIFC", 4) != 0)
        return std::nullopt;
    const auto commBytes = findChunk(file, "COMM", Endian::Big);
    if (!commBytes || *commBytes < 6) return std::nullopt;
    // COMM payload: numChannels (u16), numSampleFrames (u32), sampleSize (u16), sampleRate (80-bit float).
    std::array<unsigned char, 6> comm{};
    if (!file.read(reinterpret_cast<char*>(comm.data()), comm.size())) return std::nullopt;
    return int64_t(readU32(comm.data() + 2, Endian::Big));
}

} // namespace segue::io
