#pragma once
// Labels on the pictures of `segue compare --diff-png`: text drawn through FreeType (Debian
// libfreetype-dev) with DejaVu Sans (fonts-dejavu-core, /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf;
// SEGUE_FONT names another TrueType file). Without a font the pictures are drawn unlabelled.
//
// Threads: [control]; one renderer per thread.

#include "PngWriter.h"

#include <memory>
#include <string>

namespace segue::cli {

enum class TextAlign { Left, Right, Centre };

class TextRenderer {
public:
    explicit TextRenderer(int pixelSize);
    ~TextRenderer();
    TextRenderer(const TextRenderer&) = delete;
    TextRenderer& operator=(const TextRenderer&) = delete;

    bool available() const; // a font was loaded
    // Width in pixels of `text` (ASCII and Latin-1 as UTF-8 are drawn; other code points are skipped).
    int width(const std::string& text);
    // Draws `text` with its baseline at y; `x` is its left edge, right edge or centre.
    void draw(RgbImage& image, int x, int baselineY, const std::string& text, Rgb colour,
              TextAlign align = TextAlign::Left);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

} // namespace segue::cli
