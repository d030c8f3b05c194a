#pragma once
// The pictures of `segue render --timeline FILE.png|.svg` and `segue music report --timeline FILE.png|.svg`:
// what the music engine decided, drawn over the render, so a composer or QA can look instead of reading the
// event log.
//
//   render timeline, top to bottom (every band spans the plot's columns, the same time mapping):
//     - a header: the scene, its length, the counts, and the category colours;
//     - the bar axis: a tick at every bar line (bar numbers, 1-based since the music started), shorter
//       ticks at beats;
//     - the waveform (per column the min..max of every channel, scaled to the peak);
//     - loudness per second (EBU R128 loudness of each whole second, libebur128), 0 LUFS at the top to
//       -60 LUFS at the bottom, one row per LU;
//     - one lane per cue that played, filled in its category's colour from its cue_start frame to its
//       cue_end frame (bridges and cues of no category in grey); bar lines as grid;
//     - the requests lane: each transition as a line from the frame it was requested at (a dot) to the
//       frame it landed at (a full-height tick in the destination's category colour);
//     - the stingers lane: accepted stingers as a line from request to landing and a yellow bar at the
//       landing frame; rejected ones as a red cross at the request frame with the reason;
//     - the intensity curve (0 .. 1) and the number of voices playing (sampled every block);
//     - the time axis in seconds.
//   report timeline: one row per container: plays of each of its items per simulated hour (lines, one
//   colour per item) and the histogram of its repeat gaps (picks between two plays of an item).
//
// Time maps to columns as DiffPicture does: column(frame) = kPlotLeft + frame * kPlotWidth / frames (frame
// clamped to 0 .. frames - 1), so frame f of a render of F frames lands on that column in the PNG, and the
// SVG's elements carry the same x (and their frames as data- attributes).
//
// Threads: [control].

#include "PngWriter.h"

#include "segue/core/AudioFile.h"
#include "segue/core/Error.h"

#include <cstdint>
#include <string>
#include <vector>

namespace segue::cli {

struct TimelineCue {
    std::string cue;
    int category = -1;      // index in TimelineData::categories; -1: none (a bridge, a stinger cue)
    int64_t startFrame = 0; // cue_start
    int64_t endFrame = -1;  // cue_end (or the music stopped); -1: still current at the end of the render
};

struct TimelineTransition {
    std::string from, to;
    int toCategory = -1;
    int64_t requestFrame = 0; // where the request was made
    int64_t frame = 0;        // where it landed
    bool performed = false;   // a transition_performed was seen at `frame`
};

struct TimelineStinger {
    std::string stinger;
    int64_t requestFrame = 0;
    int64_t frame = 0; // accepted: where it landed; rejected: the request frame
    bool accepted = true;
    std::string reason; // rejected: "cooldown", "pending"
};

struct TimelineBeat {
    int64_t frame = 0;
    int64_t bar = 0;
    int beat = 0; // 1: a bar line
};

struct TimelinePoint {
    int64_t frame = 0;
    double value = 0.0;
};

struct TimelineData {
    std::string title; // the scene's file
    int sampleRate = 48000;
    int64_t frames = 0;
    std::vector<std::string> categories; // colour order: the score's categories
    std::vector<TimelineCue> cues;
    std::vector<TimelineTransition> transitions;
    std::vector<TimelineStinger> stingers;
    std::vector<TimelineBeat> beats;
    std::vector<TimelinePoint> intensity; // step function: each value holds from its frame on
    std::vector<TimelinePoint> voices;
    std::vector<float> waveMin, waveMax; // per plot column (measureTimelineAudio)
    std::vector<double> loudnessLufs;    // per whole second; -300: silence (gated out)
};

struct TimelineLayout {
    static constexpr int kWidth = 1200;
    static constexpr int kPlotLeft = 150; // first column of every band (lane names to its left)
    static constexpr int kPlotWidth = 1000;
    static constexpr int kHeaderHeight = 44;
    static constexpr int kBarAxisHeight = 22;
    static constexpr int kLabelHeight = 16; // the title row above each band
    static constexpr int kWaveHeight = 90;
    static constexpr double kLoudnessFloorLufs = -60.0;
    static constexpr int kLoudnessHeight = 61; // one row per LU: 0 .. -60 LUFS
    static constexpr int kLaneHeight = 16;
    static constexpr int kCurveHeight = 50;
    static constexpr int kAxisHeight = 30;

    int cueLanes = 0; // lanes: the cues, then requests, then stingers
    int barAxisTop() const { return kHeaderHeight; }
    int waveTop() const { return barAxisTop() + kBarAxisHeight + kLabelHeight; }
    int loudnessTop() const { return waveTop() + kWaveHeight + kLabelHeight; }
    int lanesTop() const { return loudnessTop() + kLoudnessHeight + kLabelHeight; }
    int laneTop(int lane) const { return lanesTop() + lane * kLaneHeight; }
    int laneMiddle(int lane) const { return laneTop(lane) + kLaneHeight / 2; }
    int requestsLane() const { return cueLanes; }
    int stingersLane() const { return cueLanes + 1; }
    int intensityTop() const { return laneTop(cueLanes + 2) + kLabelHeight; }
    int voicesTop() const { return intensityTop() + kCurveHeight + kLabelHeight; }
    int height() const { return voicesTop() + kCurveHeight + kAxisHeight; }
    // The row of `lufs` (clamped to 0 .. -60) in the loudness band.
    int loudnessRow(double lufs) const;
    // The column of `frame` of `frames`.
    static int column(int64_t frame, int64_t frames);
};

struct TimelineColours {
    static const Rgb kBackground, kGrid, kWave, kLoudness, kNoCategory, kRequest, kStinger, kRejected,
        kIntensity, kVoices;
    // The colour of category `index` (-1: kNoCategory).
    static Rgb category(int index);
};

// The cue lanes in the order the picture draws them (first start), one per distinct cue.
std::vector<std::string> timelineLanes(const TimelineData& data);

// [control] The waveform per column and the loudness per second of `audio` into `data` (frames, rate too).
void measureTimelineAudio(TimelineData& data, const DecodedAudio& audio);

// [any] True for a path the timelines can be written to (.png, .svg, any case).
bool timelineExtensionKnown(const std::string& path);

// [control] The picture as PNG (libpng) or SVG (text), chosen by the extension of `path` (.png, .svg);
// InvalidArgument for any other.
Result<void> writeTimeline(const std::string& path, const TimelineData& data);

// ---- the report's picture -------------------------------------------------------------------------

struct ReportTimelineItem {
    std::string id;
    std::vector<int64_t> playsPerHour;
};

struct ReportTimelineContainer {
    std::string id;
    std::vector<ReportTimelineItem> items;
    std::vector<int64_t> gapHistogram; // [g - 1]: gaps of g picks; the last bin: that many or more
};

struct ReportTimelineData {
    std::string title;
    double simulatedHours = 0.0;
    std::vector<ReportTimelineContainer> containers; // those with picks
};

struct ReportTimelineLayout {
    static constexpr int kWidth = 1200;
    static constexpr int kHeaderHeight = 40;
    static constexpr int kLabelHeight = 18;
    static constexpr int kRowHeight = 140; // one container: plays per hour and the gap histogram
    static constexpr int kAxisHeight = 24;
    static constexpr int kHoursLeft = 70, kHoursWidth = 680; // plays per hour
    static constexpr int kGapsLeft = 840, kGapsWidth = 320;  // histogram of repeat gaps
    int containers = 0;
    int rowTop(int row) const {
        return kHeaderHeight + row * (kLabelHeight + kRowHeight + kAxisHeight) + kLabelHeight;
    }
    int height() const { return rowTop(containers) - kLabelHeight + 4; }
    // Bin `bin` of `bins` of the histogram: its first column and width.
    static int gapBinLeft(int bin, int bins) { return kGapsLeft + bin * kGapsWidth / bins; }
    static int gapBinWidth(int bins) { return kGapsWidth / bins - 2; }
};

Result<void> writeReportTimeline(const std::string& path, const ReportTimelineData& data);

} // namespace segue::cli
