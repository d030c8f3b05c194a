// [cli] The picture of `segue compare --diff-png` (tools/segue/commands/DiffPicture.cpp), written and read
// back through libpng: its size, the per-channel |B - A| bands on their absolute dBFS scale, the tolerance
// line and the worst-frame marker, at the pixels DiffPictureLayout says.
#include "TestSupport.h"

#include "DiffPicture.h"
#include "PngWriter.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace segue;
using namespace segue::cli;

namespace {

DecodedAudio stereo(int64_t frames) {
    DecodedAudio audio;
    audio.info.path = "generated";
    audio.info.sampleRate = 48000;
    audio.info.channels = 2;
    audio.info.frames = frames;
    audio.samples = test::sine(440.0, 48000, frames, 2, 0.5);
    return audio;
}

// The first row from the top, in column x between rows [top, bottom], that has `colour`; -1 if none.
int firstRowWith(const RgbImage& image, int x, int top, int bottom, Rgb colour) {
    for (int y = top; y <= bottom; ++y)
        if (image.at(x, y) == colour) return y;
    return -1;
}

} // namespace

TEST_CASE("diff picture: dBFS rows, the tolerance line and the worst frame, one band per channel", "[cli]") {
    const std::string dir = test::makeTempDir("cli-diff-picture");
    const int64_t frames = 48000;
    const DecodedAudio a = stereo(frames);
    DecodedAudio b = a;
    // Channel 1: B - A = 1e-4 (-80 dBFS) everywhere. Channel 2: a 0.1 (-20 dBFS) click at frame 30000,
    // the worst frame.
    for (int64_t f = 0; f < frames; ++f)
        b.samples[size_t(f * 2)] += 1e-4f;
    b.samples[size_t(30000 * 2 + 1)] += 0.1f;
    const std::string path = dir + "/diff.png";
    REQUIRE(writeDifferencePicture(path, a, b, {.nameA = "a.wav", .nameB = "b.wav", .maxAbsTolerance = 1e-3})
                .ok());

    const Result<RgbImage> read = readPng(path);
    REQUIRE(read.ok());
    const RgbImage& image = *read;
    const DiffPictureLayout layout{.channels = 2};
    REQUIRE(image.width == DiffPictureLayout::kWidth);
    REQUIRE(image.height == layout.height());

    const int markerX = DiffPictureLayout::column(30000, frames);
    CHECK(markerX == DiffPictureLayout::kPlotLeft + 30000 * DiffPictureLayout::kPlotWidth / 48000);
    const int quietX = DiffPictureLayout::kPlotLeft + 100; // far from the click
    const int bottom0 = layout.levelRow(0, DiffPictureLayout::kLevelFloorDb);
    const int bottom1 = layout.levelRow(1, DiffPictureLayout::kLevelFloorDb);

    // The -80 dBFS difference of channel 1 reaches row levelTop + 80, and not one row higher.
    const int top80 = firstRowWith(image, quietX, layout.levelTop(0), bottom0, DiffPictureColours::kLevel);
    CHECK(top80 == layout.levelTop(0) + 80);
    CHECK(top80 == layout.levelRow(0, 20.0 * std::log10(double(1e-4f))));
    CHECK(image.at(quietX, bottom0) == DiffPictureColours::kLevel);
    // Channel 2 has no difference away from the click: its band is empty there.
    CHECK(firstRowWith(image, quietX, layout.levelTop(1), bottom1, DiffPictureColours::kLevel) == -1);
    // The click: -20 dBFS in channel 2's band, in the marker's column.
    CHECK(firstRowWith(image, markerX, layout.levelTop(1), bottom1, DiffPictureColours::kLevel) ==
          layout.levelTop(1) + 20);
    CHECK(firstRowWith(image, markerX - 2, layout.levelTop(1), bottom1, DiffPictureColours::kLevel) == -1);

    // The tolerance (1e-3, -60 dBFS) is a line at row levelTop + 60 of both bands, where no bar covers it.
    CHECK(image.at(quietX, layout.levelRow(1, -60.0)) == DiffPictureColours::kTolerance);
    CHECK(image.at(quietX, layout.levelRow(0, -60.0)) == DiffPictureColours::kTolerance);
    CHECK(image.at(quietX, layout.levelRow(1, -59.0)) != DiffPictureColours::kTolerance);

    // The worst-frame marker: in the waveform band and above the click's bar, only in its column.
    const int waveRow = layout.waveTop() + 2;
    CHECK(image.at(markerX, waveRow) == DiffPictureColours::kMarker);
    CHECK(image.at(markerX, layout.levelTop(1) + 5) == DiffPictureColours::kMarker);
    CHECK(image.at(markerX, layout.levelTop(0) + 5) == DiffPictureColours::kMarker);
    for (const int x : {markerX - 3, markerX + 3})
        CHECK(image.at(x, layout.levelTop(1) + 5) != DiffPictureColours::kMarker);
    int markerColumns = 0;
    for (int x = DiffPictureLayout::kPlotLeft;
         x < DiffPictureLayout::kPlotLeft + DiffPictureLayout::kPlotWidth; ++x)
        markerColumns += image.at(x, layout.levelTop(1) + 5) == DiffPictureColours::kMarker ? 1 : 0;
    CHECK(markerColumns == 1);

    // Compressed by libpng: far below the raw 3 bytes a pixel.
    std::FILE* f = std::fopen(path.c_str(), "rb");
    REQUIRE(f);
    std::fseek(f, 0, SEEK_END);
    const long bytes = std::ftell(f);
    std::fclose(f);
    CHECK(bytes < long(image.width) * image.height * 3 / 4);
}

TEST_CASE("diff picture: a mono pair has one level band", "[cli]") {
    const std::string dir = test::makeTempDir("cli-diff-picture-mono");
    DecodedAudio a;
    a.info.sampleRate = 22050;
    a.info.channels = 1;
    a.info.frames = 1000;
    a.samples = test::sine(1000.0, 22050, 1000, 1, 0.25);
    DecodedAudio b = a;
    b.samples[10] += 0.5f;
    const std::string path = dir + "/mono.png";
    REQUIRE(writeDifferencePicture(path, a, b, {.maxAbsTolerance = 0.0}).ok());
    const Result<RgbImage> read = readPng(path);
    REQUIRE(read.ok());
    const DiffPictureLayout layout{.channels = 1};
    CHECK(read->height == layout.height());
    CHECK(read->at(DiffPictureLayout::column(10, 1000), layout.waveTop() + 1) == DiffPictureColours::kMarker);
}
