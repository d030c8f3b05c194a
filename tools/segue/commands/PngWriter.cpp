// The PNG encoder of PngWriter.h (PNG 1.2: signature, IHDR, one IDAT, IEND).
#include "PngWriter.h"

#include <algorithm>
#include <cstddef>
#include <cstdio>

namespace segue::cli {

RgbImage::RgbImage(int w, int h, uint8_t r, uint8_t g, uint8_t b) : width(w), height(h) {
    pixels.resize(size_t(w) * size_t(h) * 3);
    for (size_t i = 0; i < pixels.size(); i += 3) {
        pixels[i] = r;
        pixels[i + 1] = g;
        pixels[i + 2] = b;
    }
}

void RgbImage::set(int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    uint8_t* p = &pixels[(size_t(y) * size_t(width) + size_t(x)) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
}

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
    static const auto table = [] {
        std::vector<uint32_t> t(256);
        for (uint32_t n = 0; n < 256; ++n) {
            uint32_t c = n;
            for (int k = 0; k < 8; ++k)
                c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    crc = ~crc;
    for (size_t i = 0; i < size; ++i)
        crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

uint32_t adler32(const uint8_t* data, size_t size) {
    constexpr uint32_t kMod = 65521;
    uint32_t a = 1, b = 0;
    for (size_t i = 0; i < size; ++i) {
        a = (a + data[i]) % kMod;
        b = (b + a) % kMod;
    }
    return (b << 16) | a;
}

namespace {

void put32(std::vector<uint8_t>& out, uint32_t value) { // big-endian, as PNG and zlib want
    out.push_back(uint8_t(value >> 24));
    out.push_back(uint8_t(value >> 16));
    out.push_back(uint8_t(value >> 8));
    out.push_back(uint8_t(value));
}

void chunk(std::vector<uint8_t>& out, const char type[4], const std::vector<uint8_t>& data) {
    put32(out, uint32_t(data.size()));
    const size_t start = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), data.begin(), data.end());
    put32(out, crc32(&out[start], out.size() - start));
}

} // namespace

std::vector<uint8_t> encodePng(const RgbImage& image) {
    // Scanlines, each with filter type 0 (none).
    const size_t rowBytes = size_t(image.width) * 3;
    std::vector<uint8_t> raw;
    raw.reserve((rowBytes + 1) * size_t(image.height));
    for (int y = 0; y < image.height; ++y) {
        raw.push_back(0);
        const uint8_t* row = &image.pixels[size_t(y) * rowBytes];
        raw.insert(raw.end(), row, row + rowBytes);
    }
    // zlib stream: CMF/FLG (deflate, 32 KiB window, no dictionary; 0x7801 is a multiple of 31), stored
    // blocks of at most 65535 bytes, Adler-32 of the uncompressed data.
    std::vector<uint8_t> zlib = {0x78, 0x01};
    size_t offset = 0;
    do {
        const size_t n = std::min<size_t>(65535, raw.size() - offset);
        const bool final = offset + n == raw.size();
        zlib.push_back(final ? 1 : 0); // BFINAL, BTYPE 00 (stored)
        zlib.push_back(uint8_t(n & 0xFF));
        zlib.push_back(uint8_t(n >> 8));
        zlib.push_back(uint8_t(~n & 0xFF));
        zlib.push_back(uint8_t((~n >> 8) & 0xFF));
        zlib.insert(zlib.end(), raw.begin() + std::ptrdiff_t(offset),
                    raw.begin() + std::ptrdiff_t(offset + n));
        offset += n;
    } while (offset < raw.size());
    put32(zlib, adler32(raw.data(), raw.size()));

    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    std::vector<uint8_t> header;
    put32(header, uint32_t(image.width));
    put32(header, uint32_t(image.height));
    header.push_back(8); // bit depth
    header.push_back(2); // colour type: RGB
    header.push_back(0); // compression: deflate
    header.push_back(0); // filter method 0
    header.push_back(0); // no interlace
    chunk(png, "IHDR", header);
    chunk(png, "IDAT", zlib);
    chunk(png, "IEND", {});
    return png;
}

Result<void> writePng(const std::string& path, const RgbImage& image) {
    const std::vector<uint8_t> bytes = encodePng(image);
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (file == nullptr) return makeError(ErrorCode::WriteFailed, path + ": cannot create the file");
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size();
    const bool closed = std::fclose(file) == 0;
    if (!written || !closed) return makeError(ErrorCode::WriteFailed, path + ": write failed");
    return {};
}

} // namespace segue::cli
