#include "TextRenderer.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cstdlib>
#include <vector>

namespace segue::cli {

namespace {

constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

// UTF-8 to code points (invalid bytes are skipped).
std::vector<unsigned> codePoints(const std::string& text) {
    std::vector<unsigned> out;
    for (size_t i = 0; i < text.size();) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
        if (extra < 0 || (extra > 0 && i + size_t(extra) >= text.size())) {
            ++i;
            continue;
        }
        unsigned cp = extra == 0 ? c : c & (0x3F >> extra);
        for (int k = 1; k <= extra; ++k)
            cp = (cp << 6) | (static_cast<unsigned char>(text[i + size_t(k)]) & 0x3F);
        out.push_back(cp);
        i += size_t(extra) + 1;
    }
    return out;
}

} // namespace

struct TextRenderer::Impl {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
};

TextRenderer::TextRenderer(int pixelSize) : m_impl(std::make_unique<Impl>()) {
    const char* path = std::getenv("SEGUE_FONT");
    if (FT_Init_FreeType(&m_impl->library) != 0) return;
    if (FT_New_Face(m_impl->library, path && *path ? path : kDefaultFont, 0, &m_impl->face) != 0) {
        m_impl->face = nullptr;
        return;
    }
    FT_Set_Pixel_Sizes(m_impl->face, 0, FT_UInt(pixelSize));
}

TextRenderer::~TextRenderer() {
    if (m_impl->face) FT_Done_Face(m_impl->face);
    if (m_impl->library) FT_Done_FreeType(m_impl->library);
}

bool TextRenderer::available() const {
    return m_impl->face != nullptr;
}

int TextRenderer::width(const std::string& text) {
    if (!available()) return 0;
    long advance = 0;
    for (const unsigned cp : codePoints(text))
        if (FT_Load_Char(m_impl->face, cp, FT_LOAD_DEFAULT) == 0) advance += m_impl->face->glyph->advance.x;
    return int(advance >> 6);
}

void TextRenderer::draw(RgbImage& image, int x, int baselineY, const std::string& text, Rgb colour,
                        TextAlign align) {
    if (!available()) return;
    if (align == TextAlign::Right) x -= width(text);
    if (align == TextAlign::Centre) x -= width(text) / 2;
    long penX = long(x) << 6;
    for (const unsigned cp : codePoints(text)) {
        if (FT_Load_Char(m_impl->face, cp, FT_LOAD_RENDER) != 0) continue;
        const FT_GlyphSlot glyph = m_impl->face->glyph;
        const FT_Bitmap& bitmap = glyph->bitmap;
        const int left = int(penX >> 6) + glyph->bitmap_left;
        const int top = baselineY - glyph->bitmap_top;
        for (unsigned row = 0; row < bitmap.rows; ++row)
            for (unsigned col = 0; col < bitmap.width; ++col)
                image.blend(left + int(col), top + int(row), colour,
                            bitmap.buffer[row * unsigned(bitmap.pitch) + col]);
        penX += glyph->advance.x;
    }
}

} // namespace segue::cli
