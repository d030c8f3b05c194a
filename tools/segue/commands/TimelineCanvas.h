#pragma once
// Where the timelines of TimelinePicture.h are drawn: one interface, two surfaces, so the PNG and the SVG
// come from the same drawing code with the same geometry.
//   PngCanvas  an RgbImage with FreeType labels (TextRenderer), written through libpng;
//   SvgCanvas  SVG text written by hand: rectangles and labels, each rectangle with an optional class
//              and data- attributes (the frames it stands for) for tests and tools to read.
//
// Threads: [control].

#include "PngWriter.h"
#include "TextRenderer.h"

#include "segue/core/Error.h"

#include <memory>
#include <string>

namespace segue::cli {

class TimelineCanvas {
public:
    virtual ~TimelineCanvas() = default;
    // A filled rectangle; `tag` is "class" and data- attributes in SVG ("" for none), unused in PNG.
    virtual void rect(int x, int y, int w, int h, Rgb colour, const std::string& tag = "") = 0;
    // A label with its baseline at y.
    virtual void text(int x, int baselineY, const std::string& text, Rgb colour,
                      TextAlign align = TextAlign::Left) = 0;
    // Width of a label in pixels (an estimate in SVG: the viewer's font decides).
    virtual int textWidth(const std::string& text) = 0;
    virtual Result<void> save(const std::string& path) = 0;
};

// [control] The canvas for `path`: .png or .svg; nullptr for any other extension.
std::unique_ptr<TimelineCanvas> makeTimelineCanvas(const std::string& path, int width, int height,
                                                   Rgb background);

// [any] `text` with &, <, > and " escaped for XML.
std::string xmlEscaped(const std::string& text);

} // namespace segue::cli
