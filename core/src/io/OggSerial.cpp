#include "io/OggSerial.h"

#include <array>
#include <cstring>
#include <fstream>
#include <vector>

namespace segue::io {

namespace {

std::array<uint32_t, 256> crcTable() {
    std::array<uint32_t, 256> table{};
    for (uint32_t i = 0; i < 256; ++i) {
        uint32_t r = i << 24;
        for (int k = 0; k < 8; ++k)
            r = (r & 0x80000000u) ? (r << 1) ^ 0x04c11db7u : r << 1;
        table[i] = r;
    }
    return table;
}

constexpr size_t kHeaderBytes = 27; // "OggS", version, flags, granule, serial, sequence, CRC, segments
constexpr size_t kSerialAt = 14;
constexpr size_t kCrcAt = 22;

} // namespace

uint32_t oggCrc(const uint8_t* data, size_t size, uint32_t crc) {
    static const std::array<uint32_t, 256> table = crcTable();
    for (size_t i = 0; i < size; ++i)
        crc = (crc << 8) ^ table[((crc >> 24) ^ data[i]) & 0xFF];
    return crc;
}

Result<void> setOggSerial(const std::string& path, uint32_t serial) {
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    if (!file)
        return makeError(ErrorCode::WriteFailed, path + ": cannot reopen to set the Ogg serial number");
    std::vector<uint8_t> page;
    for (std::streamoff at = 0;;) {
        page.resize(kHeaderBytes);
        file.seekg(at);
        if (!file.read(reinterpret_cast<char*>(page.data()), kHeaderBytes)) {
            if (file.gcount() == 0 && file.eof()) break; // the end of the last page
            return makeError(ErrorCode::CorruptFile,
                             path + ": a truncated Ogg page at byte " + std::to_string(at));
        }
        if (std::memcmp(page.data(), "OggS", 4) != 0)
            return makeError(ErrorCode::CorruptFile, path + ": no Ogg page at byte " + std::to_string(at));
        const size_t segments = page[26];
        page.resize(kHeaderBytes + segments);
        if (!file.read(reinterpret_cast<char*>(page.data() + kHeaderBytes), std::streamsize(segments)))
            return makeError(ErrorCode::CorruptFile,
                             path + ": a truncated Ogg page at byte " + std::to_string(at));
        size_t body = 0;
        for (size_t s = 0; s < segments; ++s)
            body += page[kHeaderBytes + s];
        page.resize(kHeaderBytes + segments + body);
        if (!file.read(reinterpret_cast<char*>(page.data() + kHeaderBytes + segments), std::streamsize(body)))
            return makeError(ErrorCode::CorruptFile,
                             path + ": a truncated Ogg page at byte " + std::to_string(at));
        for (int b = 0; b < 4; ++b) {
            page[kSerialAt + size_t(b)] = uint8_t(serial >> (8 * b)); // little-endian
            page[kCrcAt + size_t(b)] = 0;
        }
        const uint32_t crc = oggCrc(page.data(), page.size());
        for (int b = 0; b < 4; ++b)
            page[kCrcAt + size_t(b)] = uint8_t(crc >> (8 * b));
        file.seekp(at);
        if (!file.write(reinterpret_cast<const char*>(page.data()), kHeaderBytes))
            return makeError(ErrorCode::WriteFailed,
                             path + ": cannot rewrite the Ogg page at byte " + std::to_string(at));
        at += std::streamoff(page.size());
    }
    return {};
}

} // namespace segue::io
