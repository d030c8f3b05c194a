#pragma once
// A minimal PNG encoder for the pictures of `segue compare --diff-png`: 8-bit RGB, no interlace, the image
// data in zlib "stored" (uncompressed) deflate blocks, with the CRC-32 of every chunk and the Adler-32 of
// the zlib stream. No dependency beyond the C++ library; readable by every PNG decoder.
//
// Threads: [any] (no shared state).

#include "segue/core/Error.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::cli {

struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> pixels; // width * height * 3 bytes, rows top to bottom

    RgbImage(int w, int h, uint8_t r = 0, uint8_t g = 0, uint8_t b = 0);
    void set(int x, int y, uint8_t r, uint8_t g, uint8_t b);
};

// [any] CRC-32 (ISO 3309, as PNG uses it) and Adler-32 (RFC 1950) of `size` bytes.
uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);
uint32_t adler32(const uint8_t* data, size_t size);

// [any] The PNG file's bytes.
std::vector<uint8_t> encodePng(const RgbImage& image);
// [control] Writes encodePng(image) to `path`; WriteFailed names the file.
Result<void> writePng(const std::string& path, const RgbImage& image);

} // namespace segue::cli
