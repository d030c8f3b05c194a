#include "PngWriter.h"

#include <png.h>

#include <algorithm>

namespace segue::cli {

RgbImage::RgbImage(int w, int h, Rgb fill) : width(w), height(h), pixels(size_t(w) * size_t(h) * 3) {
    for (size_t i = 0; i < pixels.size(); i += 3) {
        pixels[i] = fill.r;
        pixels[i + 1] = fill.g;
        pixels[i + 2] = fill.b;
    }
}

void RgbImage::set(int x, int y, Rgb colour) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    uint8_t* p = &pixels[(size_t(y) * size_t(width) + size_t(x)) * 3];
    p[0] = colour.r;
    p[1] = colour.g;
    p[2] = colour.b;
}

Rgb RgbImage::at(int x, int y) const {
    if (x < 0 || y < 0 || x >= width || y >= height) return {};
    const uint8_t* p = &pixels[(size_t(y) * size_t(width) + size_t(x)) * 3];
    return {p[0], p[1], p[2]};
}

void RgbImage::blend(int x, int y, Rgb colour, int coverage) {
    if (coverage <= 0) return;
    if (coverage >= 255) return set(x, y, colour);
    const Rgb under = at(x, y);
    const auto mix = [coverage](uint8_t over, uint8_t base) {
        return uint8_t((int(over) * coverage + int(base) * (255 - coverage) + 127) / 255);
    };
    set(x, y, {mix(colour.r, under.r), mix(colour.g, under.g), mix(colour.b, under.b)});
}

void RgbImage::fillRect(int x, int y, int w, int h, Rgb colour) {
    for (int yy = std::max(0, y); yy < std::min(height, y + h); ++yy)
        for (int xx = std::max(0, x); xx < std::min(width, x + w); ++xx)
            set(xx, yy, colour);
}

Result<void> writePng(const std::string& path, const RgbImage& image) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    png.width = png_uint_32(image.width);
    png.height = png_uint_32(image.height);
    png.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&png, path.c_str(), 0, image.pixels.data(), png_int_32(image.width * 3),
                                 nullptr)) {
        const std::string message = png.message;
        png_image_free(&png);
        return makeError(ErrorCode::WriteFailed, path + ": cannot write the PNG: " + message);
    }
    return {};
}

Result<RgbImage> readPng(const std::string& path) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str()))
        return makeError(ErrorCode::FileUnreadable, path + ": not a PNG libpng reads: " + png.message);
    png.format = PNG_FORMAT_RGB;
    RgbImage image(int(png.width), int(png.height));
    if (!png_image_finish_read(&png, nullptr, image.pixels.data(), png_int_32(image.width * 3), nullptr)) {
        const std::string message = png.message;
        png_image_free(&png);
        return makeError(ErrorCode::CorruptFile, path + ": " + message);
    }
    return image;
}

} // namespace segue::cli
