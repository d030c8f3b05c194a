#pragma once
// The pictures of `segue compare --diff-png`: an 8-bit RGB image in memory, written and read through
// libpng (Debian libpng-dev), zlib-compressed.
//
// Threads: [any] (no shared state).

#include "segue/core/Error.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::cli {

struct Rgb {
    uint8_t r = 0, g = 0, b = 0;
    friend bool operator==(Rgb, Rgb) = default;
};

struct RgbImage {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> pixels; // width * height * 3 bytes, rows top to bottom

    RgbImage() = default;
    RgbImage(int w, int h, Rgb fill = {});
    void set(int x, int y, Rgb colour); // ignores points outside the image
    Rgb at(int x, int y) const;         // {0,0,0} outside
    // Mixes `colour` into (x, y) with coverage 0..255 (anti-aliased text).
    void blend(int x, int y, Rgb colour, int coverage);
    void fillRect(int x, int y, int w, int h, Rgb colour);
};

// [control] Writes `image` as a PNG through libpng; WriteFailed names the file and libpng's message.
Result<void> writePng(const std::string& path, const RgbImage& image);
// [control] Reads a PNG (any format libpng reads) as 8-bit RGB; tests read the pictures back with it.
Result<RgbImage> readPng(const std::string& path);

} // namespace segue::cli
