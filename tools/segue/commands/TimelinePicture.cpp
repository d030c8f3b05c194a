// The timelines of TimelinePicture.h, drawn once on a TimelineCanvas (PNG or SVG).
#include "TimelinePicture.h"

#include "TimelineCanvas.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace segue::cli {

const Rgb TimelineColours::kBackground{16, 16, 22};
const Rgb TimelineColours::kGrid{44, 44, 56};
const Rgb TimelineColours::kWave{110, 200, 255};
const Rgb TimelineColours::kLoudness{170, 140, 255};
const Rgb TimelineColours::kNoCategory{140, 140, 150};
const Rgb TimelineColours::kRequest{120, 170, 230};
const Rgb TimelineColours::kStinger{255, 230, 0};
const Rgb TimelineColours::kRejected{255, 60, 60};
const Rgb TimelineColours::kIntensity{255, 150, 60};
const Rgb TimelineColours::kVoices{90, 220, 200};

Rgb TimelineColours::category(int index) {
    static const Rgb kPalette[] = {{90, 200, 110}, {235, 175, 50},  {225, 70, 90},
                                   {90, 140, 255}, {200, 110, 235}, {60, 205, 210}};
    if (index < 0) return kNoCategory;
    return kPalette[size_t(index) % (sizeof kPalette / sizeof kPalette[0])];
}

int TimelineLayout::loudnessRow(double lufs) const {
    const double clamped = std::clamp(lufs, kLoudnessFloorLufs, 0.0);
    return loudnessTop() + int(std::lround(-clamped));
}

int TimelineLayout::column(int64_t frame, int64_t frames) {
    if (frames <= 0) return kPlotLeft;
    return kPlotLeft + int(std::clamp<int64_t>(frame, 0, frames - 1) * kPlotWidth / frames);
}

std::vector<std::string> timelineLanes(const TimelineData& data) {
    std::vector<std::string> lanes;
    for (const TimelineCue& c : data.cues)
        if (std::find(lanes.begin(), lanes.end(), c.cue) == lanes.end()) lanes.push_back(c.cue);
    return lanes;
}

bool timelineExtensionKnown(const std::string& path) {
    return makeTimelineCanvas(path, 1, 1, {}) != nullptr;
}

void measureTimelineAudio(TimelineData& data, const DecodedAudio& audio) {
    const int channels = std::max(1, audio.info.channels);
    data.sampleRate = audio.info.sampleRate;
    data.frames = audio.info.frames;
    data.waveMin.assign(TimelineLayout::kPlotWidth, 0.0f);
    data.waveMax.assign(TimelineLayout::kPlotWidth, 0.0f);
    for (int64_t f = 0; f < data.frames; ++f) {
        const size_t x = size_t(f * TimelineLayout::kPlotWidth / data.frames);
        for (int c = 0; c < channels; ++c) {
            const float s = audio.samples[size_t(f) * size_t(channels) + size_t(c)];
            data.waveMin[x] = std::min(data.waveMin[x], s);
            data.waveMax[x] = std::max(data.waveMax[x], s);
        }
    }
    data.loudnessLufs.clear();
    const int64_t second = data.sampleRate;
    for (int64_t start = 0; second > 0 && start + second <= data.frames; start += second)
        data.loudnessLufs.push_back(measureSignal(audio.samples.data() + size_t(start) * size_t(channels),
                                                  second, channels, data.sampleRate)
                                        .integratedLufs);
}

namespace {

using Layout = TimelineLayout;
using Colours = TimelineColours;

constexpr Rgb kText{220, 220, 230};
constexpr Rgb kDimText{150, 150, 165};

std::string formatted(const char* pattern, double value) {
    char text[64];
    std::snprintf(text, sizeof text, pattern, value);
    return text;
}

std::string frameTag(const char* cls, const std::string& name, int64_t a, int64_t b) {
    return "class=\"" + std::string(cls) + "\" data-name=\"" + xmlEscaped(name) + "\" data-frame=\"" +
           std::to_string(a) + "\" data-end-frame=\"" + std::to_string(b) + "\"";
}

// A step in seconds that puts at most 10 labels on `seconds`.
double secondsStep(double seconds) {
    for (const double s : {0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 60.0, 120.0, 300.0, 600.0, 1200.0,
                           1800.0, 3600.0, 7200.0, 18000.0, 36000.0})
        if (seconds / s <= 10.0) return s;
    return 86400.0;
}

class TimelinePainter {
public:
    TimelinePainter(TimelineCanvas& canvas, const TimelineData& data)
        : c(canvas), d(data), lanes(timelineLanes(data)), layout{.cueLanes = int(lanes.size())} {}

    TimelineCanvas& c;
    const TimelineData& d;
    std::vector<std::string> lanes;
    Layout layout;

    int x(int64_t frame) const { return Layout::column(frame, d.frames); }
    int64_t lastFrame() const { return std::max<int64_t>(1, d.frames); }
    void title(int bandTop, const std::string& label) {
        c.text(Layout::kPlotLeft, bandTop - 4, label, kText);
    }

    void header() {
        int cuesPlayed = int(d.cues.size()), rejected = 0;
        for (const TimelineStinger& s : d.stingers)
            rejected += s.accepted ? 0 : 1;
        c.text(10, 17, d.title, kText);
        c.text(10, 35,
               formatted("%.3f s", double(d.frames) / std::max(1, d.sampleRate)) + ", " +
                   std::to_string(cuesPlayed) + " cues, " + std::to_string(d.transitions.size()) +
                   " transitions, " + std::to_string(int(d.stingers.size()) - rejected) + " stingers (" +
                   std::to_string(rejected) + " rejected)",
               kDimText);
        int right = Layout::kWidth - 10;
        for (int i = int(d.categories.size()) - 1; i >= -1; --i) {
            const std::string name = i < 0 ? std::string("no category") : d.categories[size_t(i)];
            const int w = c.textWidth(name);
            c.text(right, 17, name, kText, TextAlign::Right);
            c.rect(right - w - 14, 8, 10, 10, Colours::category(i));
            right -= w + 24;
        }
    }

    void barAxis() {
        const int top = layout.barAxisTop();
        c.text(Layout::kPlotLeft - 8, top + 15, "bar:beat", kDimText, TextAlign::Right);
        int lastLabel = -1000;
        int lastBeatX = -1000;
        for (const TimelineBeat& b : d.beats) {
            const int bx = x(b.frame);
            if (b.beat == 1) {
                c.rect(bx, top + 8, 1, Layout::kBarAxisHeight - 8, kDimText,
                       "class=\"bar\" data-bar=\"" + std::to_string(b.bar) + "\" data-frame=\"" +
                           std::to_string(b.frame) + "\"");
                const std::string label = std::to_string(b.bar) + ":1";
                if (bx - lastLabel > c.textWidth(label) + 8) {
                    c.text(bx + 2, top + 12, label, kDimText);
                    lastLabel = bx;
                }
            } else if (bx - lastBeatX >= 3) {
                c.rect(bx, top + Layout::kBarAxisHeight - 4, 1, 4, kDimText);
            }
            lastBeatX = bx;
        }
    }

    void wave() {
        const int top = layout.waveTop();
        title(top, "output: every channel, min..max per column");
        double peak = 1e-9;
        for (size_t i = 0; i < d.waveMax.size(); ++i)
            peak = std::max({peak, double(d.waveMax[i]), double(-d.waveMin[i])});
        const int mid = top + Layout::kWaveHeight / 2;
        c.rect(Layout::kPlotLeft, mid, Layout::kPlotWidth, 1, Colours::kGrid);
        c.text(Layout::kPlotLeft - 8, top + 10,
               peak > 1e-9 ? formatted("%.1f dBFS", 20.0 * std::log10(peak)) : std::string("silence"),
               kDimText, TextAlign::Right);
        const double half = Layout::kWaveHeight / 2 - 1;
        for (size_t i = 0; i < d.waveMax.size(); ++i) {
            const int y0 = mid - int(std::lround(std::clamp(d.waveMax[i] / peak, -1.0, 1.0) * half));
            const int y1 = mid - int(std::lround(std::clamp(d.waveMin[i] / peak, -1.0, 1.0) * half));
            c.rect(Layout::kPlotLeft + int(i), y0, 1, y1 - y0 + 1, Colours::kWave);
        }
    }

    void loudness() {
        const int top = layout.loudnessTop();
        title(top, "loudness per second, LUFS (EBU R128 over each second)");
        for (int lufs = 0; lufs >= int(Layout::kLoudnessFloorLufs); lufs -= 20) {
            const int y = layout.loudnessRow(lufs);
            c.rect(Layout::kPlotLeft, y, Layout::kPlotWidth, 1, Colours::kGrid);
            c.text(Layout::kPlotLeft - 8, y + 4, std::to_string(lufs), kDimText, TextAlign::Right);
        }
        const int bottom = layout.loudnessRow(Layout::kLoudnessFloorLufs);
        for (size_t s = 0; s < d.loudnessLufs.size(); ++s) {
            const double lufs = d.loudnessLufs[s];
            if (lufs <= Layout::kLoudnessFloorLufs) continue;
            const int64_t begin = int64_t(s) * d.sampleRate;
            const int x0 = x(begin), x1 = x(begin + d.sampleRate);
            const int y = layout.loudnessRow(lufs);
            c.rect(x0, y, std::max(1, x1 - x0 - 1), bottom - y + 1, Colours::kLoudness,
                   "class=\"loudness\" data-second=\"" + std::to_string(s) + "\" data-lufs=\"" +
                       formatted("%.2f", lufs) + "\"");
        }
    }

    void barGrid(int top, int height) {
        for (const TimelineBeat& b : d.beats)
            if (b.beat == 1) c.rect(x(b.frame), top, 1, height, Colours::kGrid);
    }

    void cueLanes() {
        const int top = layout.lanesTop();
        title(top, "cues (category colours), requests and stingers");
        barGrid(top, (layout.cueLanes + 2) * Layout::kLaneHeight);
        for (int lane = 0; lane < layout.cueLanes; ++lane)
            c.text(Layout::kPlotLeft - 8, layout.laneTop(lane) + 12, lanes[size_t(lane)], kText,
                   TextAlign::Right);
        c.text(Layout::kPlotLeft - 8, layout.laneTop(layout.requestsLane()) + 12, "requests", kDimText,
               TextAlign::Right);
        c.text(Layout::kPlotLeft - 8, layout.laneTop(layout.stingersLane()) + 12, "stingers", kDimText,
               TextAlign::Right);
        for (const TimelineCue& cue : d.cues) {
            const int lane = int(std::find(lanes.begin(), lanes.end(), cue.cue) - lanes.begin());
            const int64_t end = cue.endFrame < 0 ? d.frames : cue.endFrame;
            const int x0 = x(cue.startFrame);
            const int x1 = end >= d.frames ? Layout::kPlotLeft + Layout::kPlotWidth : x(end);
            c.rect(x0, layout.laneTop(lane) + 2, std::max(1, x1 - x0), Layout::kLaneHeight - 4,
                   Colours::category(cue.category), frameTag("cue", cue.cue, cue.startFrame, cue.endFrame));
        }
    }

    // Draws a label of a lane at x unless it would overlap the one before it (`end`: where that one ends).
    void laneLabel(int lane, int lx, int& end, const std::string& label, Rgb colour) {
        if (lx < end) return;
        c.text(lx, layout.laneTop(lane) + 12, label, colour);
        end = lx + c.textWidth(label) + 6;
    }

    void requests() {
        const int lane = layout.requestsLane();
        int labelEnd = 0;
        const int mid = layout.laneMiddle(lane), top = layout.laneTop(lane);
        for (const TimelineTransition& t : d.transitions) {
            const int x0 = x(t.requestFrame), x1 = x(t.frame);
            c.rect(x0, mid, std::max(1, x1 - x0), 1, Colours::kRequest);
            c.rect(x0 - 1, mid - 1, 3, 3, Colours::kRequest);
            c.rect(x1, top + 1, 2, Layout::kLaneHeight - 2, Colours::category(t.toCategory),
                   frameTag("transition", t.from + " -> " + t.to, t.requestFrame, t.frame));
            laneLabel(lane, x1 + 4, labelEnd, t.to, kDimText);
        }
    }

    void stingers() {
        const int lane = layout.stingersLane();
        struct Label {
            int x;
            std::string text;
            Rgb colour;
        };
        std::vector<Label> labels;
        const int mid = layout.laneMiddle(lane), top = layout.laneTop(lane);
        for (const TimelineStinger& s : d.stingers) {
            if (!s.accepted) continue;
            const int x0 = x(s.requestFrame), x1 = x(s.frame);
            c.rect(x0, mid, std::max(1, x1 - x0), 1, Colours::kRequest);
            c.rect(x1 - 1, top + 1, 3, Layout::kLaneHeight - 2, Colours::kStinger,
                   frameTag("stinger", s.stinger, s.requestFrame, s.frame));
            labels.push_back({x1 + 4, s.stinger, kDimText});
        }
        // Rejected ones on top: a cross at the request, the reason beside it.
        for (const TimelineStinger& s : d.stingers) {
            if (s.accepted) continue;
            const int cx = x(s.requestFrame);
            for (int k = -3; k <= 3; ++k) {
                c.rect(cx + k, mid + k, 1, 1, Colours::kRejected);
                c.rect(cx + k, mid - k, 1, 1, Colours::kRejected);
            }
            c.rect(cx, mid, 1, 1, Colours::kRejected,
                   frameTag("stinger-rejected", s.stinger + " (" + s.reason + ")", s.requestFrame, s.frame));
            labels.push_back({cx + 5, s.stinger + ": " + s.reason, Colours::kRejected});
        }
        // Rejections (with their reason) first, then the accepted names where there is room.
        std::vector<std::pair<int, int>> taken;
        for (const bool rejected : {true, false})
            for (const Label& label : labels) {
                if ((label.colour == Colours::kRejected) != rejected) continue;
                const int end = label.x + c.textWidth(label.text) + 6;
                bool free = true;
                for (const auto& [a, b] : taken)
                    free = free && (end <= a || label.x >= b);
                if (!free) continue;
                taken.emplace_back(label.x, end);
                c.text(label.x, layout.laneTop(lane) + 12, label.text, label.colour);
            }
    }

    // A step curve of `points` in the band at `top`, 0 .. `high` bottom to top.
    void curve(int top, const std::vector<TimelinePoint>& points, double high, Rgb colour, bool filled) {
        c.rect(Layout::kPlotLeft, top + Layout::kCurveHeight - 1, Layout::kPlotWidth, 1, Colours::kGrid);
        c.rect(Layout::kPlotLeft, top, Layout::kPlotWidth, 1, Colours::kGrid);
        size_t next = 0;
        double value = 0.0, largest = 0.0;
        bool any = false;
        for (int col = 0; col < Layout::kPlotWidth && d.frames > 0; ++col) {
            const int64_t end = d.frames * (col + 1) / Layout::kPlotWidth;
            largest = value;
            while (next < points.size() && points[next].frame < end) {
                value = points[next++].value;
                largest = std::max(largest, value);
                any = true;
            }
            if (!any) continue;
            const double shown = filled ? largest : value;
            const int y = top + Layout::kCurveHeight - 1 -
                          int(std::lround(std::clamp(shown / high, 0.0, 1.0) * (Layout::kCurveHeight - 1)));
            if (filled)
                c.rect(Layout::kPlotLeft + col, y, 1, top + Layout::kCurveHeight - y, colour);
            else
                c.rect(Layout::kPlotLeft + col, y - 1, 1, 2, colour);
        }
    }

    void intensityAndVoices() {
        const int top = layout.intensityTop();
        title(top, "music intensity (0 .. 1)");
        c.text(Layout::kPlotLeft - 8, top + 10, "1", kDimText, TextAlign::Right);
        c.text(Layout::kPlotLeft - 8, top + Layout::kCurveHeight, "0", kDimText, TextAlign::Right);
        curve(top, d.intensity, 1.0, Colours::kIntensity, false);
        const int vtop = layout.voicesTop();
        double most = 1.0;
        for (const TimelinePoint& p : d.voices)
            most = std::max(most, p.value);
        title(vtop, "voices playing (most per column)");
        c.text(Layout::kPlotLeft - 8, vtop + 10, formatted("%.0f", most), kDimText, TextAlign::Right);
        c.text(Layout::kPlotLeft - 8, vtop + Layout::kCurveHeight, "0", kDimText, TextAlign::Right);
        curve(vtop, d.voices, most, Colours::kVoices, true);
    }

    void timeAxis() {
        const int y = layout.height() - Layout::kAxisHeight;
        c.rect(Layout::kPlotLeft, y + 2, Layout::kPlotWidth, 1, kDimText);
        const double seconds = double(d.frames) / std::max(1, d.sampleRate);
        const double step = secondsStep(seconds);
        for (int k = 0; k * step <= seconds + 1e-9 && d.frames > 0; ++k) {
            const int tx = x(int64_t(std::llround(k * step * d.sampleRate)));
            if (k > 0 && tx <= Layout::kPlotLeft) break;
            c.rect(tx, y + 2, 1, 5, kDimText);
            c.text(tx, y + 18, formatted("%g", k * step), kDimText, TextAlign::Centre);
        }
        c.text(Layout::kPlotLeft + Layout::kPlotWidth + 8, y + 18, "s", kDimText);
    }
};

Error badExtension(const std::string& path) {
    return makeError(ErrorCode::InvalidArgument, path + ": --timeline: expected a .png or .svg file name");
}

} // namespace

Result<void> writeTimeline(const std::string& path, const TimelineData& data) {
    if (!timelineExtensionKnown(path)) return badExtension(path);
    const Layout layout{.cueLanes = int(timelineLanes(data).size())};
    auto canvas = makeTimelineCanvas(path, Layout::kWidth, layout.height(), Colours::kBackground);
    TimelinePainter p(*canvas, data);
    p.header();
    p.barAxis();
    p.wave();
    p.loudness();
    p.cueLanes();
    p.requests();
    p.stingers();
    p.intensityAndVoices();
    p.timeAxis();
    return canvas->save(path);
}

Result<void> writeReportTimeline(const std::string& path, const ReportTimelineData& data) {
    using R = ReportTimelineLayout;
    if (!timelineExtensionKnown(path)) return badExtension(path);
    const R layout{.containers = int(data.containers.size())};
    auto canvas = makeTimelineCanvas(path, R::kWidth, layout.height(), Colours::kBackground);
    TimelineCanvas& c = *canvas;
    c.text(10, 17, data.title, kText);
    c.text(10, 34,
           formatted("%.1f", data.simulatedHours) +
               " simulated hours: plays per hour of each item, repeat gaps",
           kDimText);
    for (int row = 0; row < layout.containers; ++row) {
        const ReportTimelineContainer& ct = data.containers[size_t(row)];
        const int top = layout.rowTop(row), bottom = top + R::kRowHeight - 1;
        c.text(R::kHoursLeft, top - 4, "container " + ct.id + ": plays per hour", kText);
        c.text(R::kGapsLeft, top - 4, "repeat gaps (picks between two plays of an item)", kText);
        size_t hours = 0;
        int64_t most = 1;
        for (const ReportTimelineItem& it : ct.items) {
            hours = std::max(hours, it.playsPerHour.size());
            for (const int64_t n : it.playsPerHour)
                most = std::max(most, n);
        }
        c.rect(R::kHoursLeft, bottom, R::kHoursWidth, 1, kDimText);
        c.rect(R::kHoursLeft, top, R::kHoursWidth, 1, Colours::kGrid);
        c.text(R::kHoursLeft - 6, top + 10, std::to_string(most), kDimText, TextAlign::Right);
        c.text(R::kHoursLeft - 6, bottom + 4, "0", kDimText, TextAlign::Right);
        const int hourWidth = hours > 0 ? R::kHoursWidth / int(hours) : R::kHoursWidth;
        const size_t labelEvery = std::max<size_t>(1, hours / 12);
        for (size_t h = 0; h < hours; h += labelEvery)
            c.text(R::kHoursLeft + int(h) * hourWidth + hourWidth / 2, bottom + 16,
                   formatted("h%.0f", double(h + 1)), kDimText, TextAlign::Centre);
        int legendX = R::kHoursLeft + c.textWidth("container " + ct.id + ": plays per hour") + 20;
        for (size_t i = 0; i < ct.items.size(); ++i) {
            const ReportTimelineItem& it = ct.items[i];
            const Rgb colour = Colours::category(int(i));
            c.rect(legendX, top - 12, 8, 8, colour);
            c.text(legendX + 11, top - 4, it.id, colour);
            legendX += c.textWidth(it.id) + 24;
            for (size_t h = 0; h < it.playsPerHour.size(); ++h) {
                const int y = bottom - 1 - int(it.playsPerHour[h] * (R::kRowHeight - 2) / most);
                // One short bar per item inside the hour's slot, side by side.
                const int slot = std::max(1, (hourWidth - 4) / int(ct.items.size()));
                const int bx = R::kHoursLeft + int(h) * hourWidth + 2 + int(i) * slot;
                c.rect(bx, y, std::max(1, slot - 1), bottom - y, colour,
                       "class=\"plays\" data-item=\"" + xmlEscaped(it.id) + "\" data-hour=\"" +
                           std::to_string(h) + "\" data-plays=\"" + std::to_string(it.playsPerHour[h]) +
                           "\"");
            }
        }
        const int bins = int(ct.gapHistogram.size());
        int64_t tallest = 1;
        for (const int64_t n : ct.gapHistogram)
            tallest = std::max(tallest, n);
        c.rect(R::kGapsLeft, bottom, R::kGapsWidth, 1, kDimText);
        c.text(R::kGapsLeft - 6, top + 10, std::to_string(tallest), kDimText, TextAlign::Right);
        for (int b = 0; b < bins; ++b) {
            const int64_t n = ct.gapHistogram[size_t(b)];
            const int h = int(n * (R::kRowHeight - 2) / tallest);
            c.rect(R::gapBinLeft(b, bins), bottom - h, R::gapBinWidth(bins), h,
                   b == 0 ? Colours::kRejected : Colours::kWave,
                   "class=\"gap\" data-gap=\"" + std::to_string(b + 1) + "\" data-count=\"" +
                       std::to_string(n) + "\"");
            if (b == 0 || b == bins - 1 || (b + 1) % 5 == 0)
                c.text(R::gapBinLeft(b, bins) + R::gapBinWidth(bins) / 2, bottom + 16,
                       b == bins - 1 ? std::to_string(b + 1) + "+" : std::to_string(b + 1), kDimText,
                       TextAlign::Centre);
        }
    }
    return c.save(path);
}

} // namespace segue::cli
