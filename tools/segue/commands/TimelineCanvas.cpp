// The PNG and SVG surfaces of TimelineCanvas.h.
#include "TimelineCanvas.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace segue::cli {

std::string xmlEscaped(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        switch (c) {
        case '&':
            out += "&amp;";
            break;
        case '<':
            out += "&lt;";
            break;
        case '>':
            out += "&gt;";
            break;
        case '"':
            out += "&quot;";
            break;
        default:
            out += c;
        }
    }
    return out;
}

namespace {

std::string hex(Rgb c) {
    char text[8];
    std::snprintf(text, sizeof text, "#%02x%02x%02x", c.r, c.g, c.b);
    return text;
}

class PngCanvas final : public TimelineCanvas {
public:
    PngCanvas(int width, int height, Rgb background) : m_image(width, height, background), m_text(11) {}
    void rect(int x, int y, int w, int h, Rgb colour, const std::string&) override {
        m_image.fillRect(x, y, w, h, colour);
    }
    void text(int x, int baselineY, const std::string& text, Rgb colour, TextAlign align) override {
        m_text.draw(m_image, x, baselineY, text, colour, align);
    }
    int textWidth(const std::string& text) override { return m_text.width(text); }
    Result<void> save(const std::string& path) override { return writePng(path, m_image); }

private:
    RgbImage m_image;
    TextRenderer m_text;
};

class SvgCanvas final : public TimelineCanvas {
public:
    SvgCanvas(int width, int height, Rgb background) {
        char head[400];
        std::snprintf(head, sizeof head,
                      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
                      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
                      "viewBox=\"0 0 %d %d\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"11\" "
                      "shape-rendering=\"crispEdges\">\n",
                      width, height, width, height);
        m_body = head;
        rect(0, 0, width, height, background, "class=\"background\"");
    }
    void rect(int x, int y, int w, int h, Rgb colour, const std::string& tag) override {
        if (w <= 0 || h <= 0) return;
        m_body += "<rect x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\" width=\"" +
                  std::to_string(w) + "\" height=\"" + std::to_string(h) + "\" fill=\"" + hex(colour) + "\"";
        if (!tag.empty()) m_body += " " + tag;
        m_body += "/>\n";
    }
    void text(int x, int baselineY, const std::string& text, Rgb colour, TextAlign align) override {
        const char* anchor = align == TextAlign::Right    ? "end"
                             : align == TextAlign::Centre ? "middle"
                                                          : "start";
        m_body += "<text x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(baselineY) + "\" fill=\"" +
                  hex(colour) + "\" text-anchor=\"" + anchor + "\">" + xmlEscaped(text) + "</text>\n";
    }
    int textWidth(const std::string& text) override { return int(text.size()) * 6; } // 11 px DejaVu Sans
    Result<void> save(const std::string& path) override {
        std::FILE* file = std::fopen(path.c_str(), "wb");
        if (!file) return makeError(ErrorCode::WriteFailed, path + ": cannot write: " + std::strerror(errno));
        const std::string whole = m_body + "</svg>\n";
        const bool written = std::fwrite(whole.data(), 1, whole.size(), file) == whole.size();
        const bool closed = std::fclose(file) == 0;
        if (!written || !closed) return makeError(ErrorCode::WriteFailed, path + ": cannot write");
        return {};
    }

private:
    std::string m_body;
};

bool endsWith(const std::string& text, const std::string& suffix) {
    if (text.size() < suffix.size()) return false;
    for (size_t i = 0; i < suffix.size(); ++i) {
        char c = text[text.size() - suffix.size() + i];
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
        if (c != suffix[i]) return false;
    }
    return true;
}

} // namespace

std::unique_ptr<TimelineCanvas> makeTimelineCanvas(const std::string& path, int width, int height,
                                                   Rgb background) {
    if (endsWith(path, ".png")) return std::make_unique<PngCanvas>(width, height, background);
    if (endsWith(path, ".svg")) return std::make_unique<SvgCanvas>(width, height, background);
    return nullptr;
}

} // namespace segue::cli
