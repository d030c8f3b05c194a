// [cli] The timelines of `segue render --timeline` and `segue music report --timeline`
// (tools/segue/commands/TimelinePicture.cpp), written and read back through libpng: cue lanes start and end
// on the columns of their frames in their category's colour, transitions and stingers sit where they were
// requested and where they landed, the loudness band maps LUFS to rows, the SVG carries the names and the
// same x; the report's gap histogram has bars of the heights its counts give.
#include "TestSupport.h"

#include "PngWriter.h"
#include "TimelinePicture.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace segue;
using namespace segue::cli;

namespace {

using L = TimelineLayout;
using C = TimelineColours;

constexpr int64_t kFrames = 480000; // 10 s at 48 kHz: 48 frames per column

TimelineData scenario() {
    TimelineData d;
    d.title = "generated";
    d.sampleRate = 48000;
    d.frames = kFrames;
    d.categories = {"explore", "tension", "battle"};
    d.cues = {{"explore-a", 0, 0, 192000}, {"battle-a", 2, 240000, -1}};
    d.transitions = {{"explore-a", "battle-a", 2, 150000, 240000, true}};
    d.stingers = {{"hit", 300000, 312000, true, ""}, {"hit", 400000, 400000, false, "cooldown"}};
    for (int64_t bar = 0; bar * 96000 < kFrames; ++bar) // 2 s bars of 4 beats
        for (int beat = 1; beat <= 4; ++beat)
            d.beats.push_back({bar * 96000 + (beat - 1) * 24000, bar + 1, beat});
    d.intensity = {{0, 0.25}, {240000, 1.0}};
    d.voices = {{0, 2}, {240000, 6}};
    d.waveMin.assign(L::kPlotWidth, -0.5f);
    d.waveMax.assign(L::kPlotWidth, 0.5f);
    d.loudnessLufs = {-23.0, -300.0, -10.0};
    return d;
}

std::string readText(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

} // namespace

TEST_CASE("render timeline: lanes, requests and stingers at the columns of their frames", "[cli]") {
    const std::string dir = test::makeTempDir("cli-timeline");
    const std::string path = dir + "/timeline.png";
    const TimelineData data = scenario();
    REQUIRE(writeTimeline(path, data).ok());
    const Result<RgbImage> read = readPng(path);
    REQUIRE(read.ok());
    const RgbImage& image = *read;
    const L layout{.cueLanes = 2};
    REQUIRE(timelineLanes(data) == std::vector<std::string>{"explore-a", "battle-a"});
    REQUIRE(image.width == L::kWidth);
    REQUIRE(image.height == layout.height());
    CHECK(layout.height() == 44 + 22 + 16 + 90 + 16 + 61 + 16 + 4 * 16 + 16 + 50 + 16 + 50 + 30);

    // The documented mapping: kPlotLeft + frame * kPlotWidth / frames.
    const int battleX = L::column(240000, kFrames);
    CHECK(battleX == 150 + 240000 * 1000 / 480000); // 650
    const int battleRow = layout.laneMiddle(1);
    CHECK(image.at(battleX, battleRow) == C::category(2));
    CHECK(image.at(battleX - 1, battleRow) == C::kBackground);
    CHECK(image.at(L::kPlotLeft + L::kPlotWidth - 1, battleRow) ==
          C::category(2)); // still playing at the end

    const int exploreRow = layout.laneMiddle(0);
    CHECK(image.at(L::kPlotLeft, exploreRow) == C::category(0));
    const int exploreEnd = L::column(192000, kFrames); // 550, also a bar line
    CHECK(image.at(exploreEnd - 1, exploreRow) == C::category(0));
    CHECK(image.at(exploreEnd, exploreRow) == C::kGrid);
    CHECK(image.at(exploreEnd + 1, exploreRow) == C::kBackground);

    // The transition: a dot where it was asked for, a tick in battle's colour where it landed.
    const int requestRow = layout.laneMiddle(layout.requestsLane());
    const int requestX = L::column(150000, kFrames); // 462
    CHECK(requestX == 462);
    CHECK(image.at(requestX, requestRow) == C::kRequest);
    CHECK(image.at(requestX, requestRow - 3) == C::kBackground);
    CHECK(image.at(battleX, layout.laneTop(layout.requestsLane()) + 2) == C::category(2));

    // Stingers: accepted at its landing column (800), its request line before; rejected: a red cross at 983.
    const int stingerRow = layout.laneMiddle(layout.stingersLane());
    const int landX = L::column(312000, kFrames);
    CHECK(landX == 800);
    CHECK(image.at(landX, layout.laneTop(layout.stingersLane()) + 2) == C::kStinger);
    CHECK(image.at(L::column(300000, kFrames) + 1, stingerRow) == C::kRequest);
    const int rejectedX = L::column(400000, kFrames);
    CHECK(rejectedX == 983);
    CHECK(image.at(rejectedX, stingerRow) == C::kRejected);
    CHECK(image.at(rejectedX - 3, stingerRow - 3) == C::kRejected);
    CHECK(image.at(rejectedX + 3, stingerRow - 3) == C::kRejected);

    // Loudness: -23 LUFS in second 0 fills from row loudnessTop + 23 down; second 1 is silence.
    const int row23 = layout.loudnessRow(-23.0);
    CHECK(row23 == layout.loudnessTop() + 23);
    CHECK(image.at(200, row23) == C::kLoudness);
    CHECK(image.at(200, row23 - 1) == C::kBackground);
    CHECK(image.at(300, layout.loudnessRow(-30.0)) == C::kBackground);
    CHECK(image.at(L::column(96000, kFrames) + 10, layout.loudnessRow(-10.0)) == C::kLoudness);

    // Intensity 0.25 then 1.0 from frame 240000 on (the curve is 2 rows thick, 0 at the bottom row).
    const int top = layout.intensityTop();
    const int quarterRow = top + L::kCurveHeight - 1 - 12; // lround(0.25 * 49)
    CHECK(image.at(300, quarterRow) == C::kIntensity);
    CHECK(image.at(battleX + 1, top) == C::kIntensity);
    // Voices: 2 of 6 then 6 of 6, filled up from the bottom.
    const int vtop = layout.voicesTop();
    CHECK(image.at(300, vtop + L::kCurveHeight - 1) == C::kVoices);
    CHECK(image.at(300, vtop + 2) == C::kBackground);
    CHECK(image.at(battleX + 1, vtop + 1) == C::kVoices);
}

TEST_CASE("render timeline: the SVG has the same geometry, the names and the frames", "[cli]") {
    const std::string dir = test::makeTempDir("cli-timeline-svg");
    const std::string path = dir + "/timeline.svg";
    REQUIRE(writeTimeline(path, scenario()).ok());
    const std::string svg = readText(path);
    CHECK(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1200\"") != std::string::npos);
    CHECK(svg.find(">explore-a</text>") != std::string::npos);
    CHECK(svg.find(">battle-a</text>") != std::string::npos);
    CHECK(svg.find("<rect x=\"650\" y=\"" + std::to_string(L{.cueLanes = 2}.laneTop(1) + 2) +
                   "\" width=\"500\" height=\"12\" fill=\"#e1465a\" class=\"cue\" data-name=\"battle-a\" "
                   "data-frame=\"240000\" data-end-frame=\"-1\"/>") != std::string::npos);
    CHECK(svg.find("class=\"stinger-rejected\" data-name=\"hit (cooldown)\" data-frame=\"400000\"") !=
          std::string::npos);
    CHECK(svg.find(">hit: cooldown</text>") != std::string::npos);
    CHECK(writeTimeline(dir + "/timeline.jpg", scenario()).error().code == ErrorCode::InvalidArgument);
}

TEST_CASE("render timeline: waveform and loudness per second measured from the audio", "[cli]") {
    DecodedAudio audio;
    audio.info.sampleRate = 48000;
    audio.info.channels = 2;
    audio.info.frames = 48000 * 2 + 100; // two whole seconds and a part
    audio.samples = test::sine(1000.0, 48000, audio.info.frames, 2, 0.1);
    TimelineData data;
    measureTimelineAudio(data, audio);
    CHECK(data.frames == 96100);
    REQUIRE(data.loudnessLufs.size() == 2);
    // A 1 kHz sine at 0.1 in both channels: -0.691 + 10 log10(2 * 0.005) + about 0.7 dB of K-weighting.
    CHECK(data.loudnessLufs[0] == Approx(-20.0).margin(0.3));
    CHECK(data.loudnessLufs[1] == Approx(-20.0).margin(0.3));
    REQUIRE(data.waveMax.size() == size_t(L::kPlotWidth));
    CHECK(data.waveMax[500] == Approx(0.1).margin(0.002));
    CHECK(data.waveMin[500] == Approx(-0.1).margin(0.002));
}

TEST_CASE("report timeline: gap histogram bars as tall as their counts", "[cli]") {
    using R = ReportTimelineLayout;
    const std::string dir = test::makeTempDir("cli-report-timeline");
    const std::string path = dir + "/report.png";
    ReportTimelineData data{.title = "generated", .simulatedHours = 3.0};
    std::vector<int64_t> gaps(16, 0);
    gaps[0] = 10; // immediate repeats: the tallest bar, red
    gaps[1] = 5;
    data.containers.push_back(
        {.id = "main", .items = {{"a", {10, 20, 5}}, {"b", {20, 0, 5}}}, .gapHistogram = gaps});
    REQUIRE(writeReportTimeline(path, data).ok());
    const Result<RgbImage> read = readPng(path);
    REQUIRE(read.ok());
    const RgbImage& image = *read;
    const R layout{.containers = 1};
    REQUIRE(image.height == layout.height());
    const int bottom = layout.rowTop(0) + R::kRowHeight - 1;
    const int bin0 = R::gapBinLeft(0, 16) + 1, bin1 = R::gapBinLeft(1, 16) + 1;
    CHECK(bin1 == 861);
    CHECK(image.at(bin0, bottom - 1) == C::kRejected);
    CHECK(image.at(bin0, bottom - 138) == C::kRejected); // 10 of 10: 138 rows
    CHECK(image.at(bin0, bottom - 139) == C::kBackground);
    CHECK(image.at(bin1, bottom - 69) == C::kWave); // 5 of 10: 69 rows
    CHECK(image.at(bin1, bottom - 70) == C::kBackground);
    // Plays per hour: item b's 20 plays in hour 1 reach the top row of the band, item a's 10 half-way.
    const int hourWidth = R::kHoursWidth / 3, slot = (hourWidth - 4) / 2;
    const int aX = R::kHoursLeft + 2, bX = R::kHoursLeft + 2 + slot;
    CHECK(image.at(bX + 1, bottom - 1 - 138) == C::category(1));
    CHECK(image.at(aX + 1, bottom - 1 - 69) == C::category(0));
    CHECK(image.at(aX + 1, bottom - 1 - 70) == C::kBackground);
}
