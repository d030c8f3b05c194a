// Text in messages (segue/core/MessageText.h): UTF-8 boundaries and escapes.
//
// Threads: [any].
#include "segue/core/MessageText.h"

#include <cstdint>

namespace segue {

namespace {

bool isContinuation(unsigned char c) noexcept {
    return (c & 0xC0) == 0x80;
}

// How many bytes a character takes at `at`, counting a stray byte as one.
size_t characterBytes(std::string_view text, size_t at) noexcept {
    const size_t n = utf8SequenceLength(text, at);
    return n == 0 ? 1 : n;
}

void appendHexByte(std::string& out, unsigned char c) {
    static const char kHex[] = "0123456789ABCDEF";
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 0x0F];
}

// The code point of the well-formed sequence of `n` bytes at `at`.
uint32_t decode(std::string_view text, size_t at, size_t n) noexcept {
    const auto byte = [&](size_t i) { return uint32_t(static_cast<unsigned char>(text[at + i])); };
    switch (n) {
    case 1:
        return byte(0);
    case 2:
        return (byte(0) & 0x1F) << 6 | (byte(1) & 0x3F);
    case 3:
        return (byte(0) & 0x0F) << 12 | (byte(1) & 0x3F) << 6 | (byte(2) & 0x3F);
    default:
        return (byte(0) & 0x07) << 18 | (byte(1) & 0x3F) << 12 | (byte(2) & 0x3F) << 6 | (byte(3) & 0x3F);
    }
}

struct Range {
    uint32_t first;
    uint32_t last;
};

// Wide (2 columns): Hangul Jamo, CJK and its punctuation, kana, Yi, Hangul syllables, CJK compatibility,
// full-width forms, emoji and pictographs, the supplementary ideographic planes.
constexpr Range kWide[] = {
    {0x1100, 0x115F},   {0x231A, 0x231B},   {0x2329, 0x232A},   {0x23E9, 0x23EC},   {0x23F0, 0x23F0},
    {0x23F3, 0x23F3},   {0x25FD, 0x25FE},   {0x2614, 0x2615},   {0x2648, 0x2653},   {0x267F, 0x267F},
    {0x2693, 0x2693},   {0x26A1, 0x26A1},   {0x26AA, 0x26AB},   {0x26BD, 0x26BE},   {0x26C4, 0x26C5},
    {0x26CE, 0x26CE},   {0x26D4, 0x26D4},   {0x26EA, 0x26EA},   {0x26F2, 0x26F5},   {0x26FA, 0x26FD},
    {0x2705, 0x2705},   {0x270A, 0x270B},   {0x2728, 0x2728},   {0x274C, 0x274C},   {0x2753, 0x2755},
    {0x2757, 0x2757},   {0x2795, 0x2797},   {0x27B0, 0x27B0},   {0x27BF, 0x27BF},   {0x2B1B, 0x2B1C},
    {0x2B50, 0x2B50},   {0x2B55, 0x2B55},   {0x2E80, 0x303E},   {0x3041, 0x33FF},   {0x3400, 0x4DBF},
    {0x4E00, 0x9FFF},   {0xA000, 0xA4CF},   {0xA960, 0xA97F},   {0xAC00, 0xD7A3},   {0xF900, 0xFAFF},
    {0xFE10, 0xFE19},   {0xFE30, 0xFE6F},   {0xFF00, 0xFF60},   {0xFFE0, 0xFFE6},   {0x16FE0, 0x18CFF},
    {0x1B000, 0x1B2FF}, {0x1F004, 0x1F004}, {0x1F0CF, 0x1F0CF}, {0x1F18E, 0x1F18E}, {0x1F191, 0x1F19A},
    {0x1F200, 0x1F2FF}, {0x1F300, 0x1F64F}, {0x1F680, 0x1F6FF}, {0x1F7E0, 0x1F7EB}, {0x1F90C, 0x1F9FF},
    {0x1FA70, 0x1FAFF}, {0x20000, 0x3FFFD}};
// Zero width: combining marks, zero-width space/joiners and direction marks, variation selectors.
constexpr Range kZero[] = {
    {0x0300, 0x036F}, {0x0483, 0x0489}, {0x0591, 0x05BD}, {0x05BF, 0x05BF}, {0x05C1, 0x05C2},
    {0x05C4, 0x05C5}, {0x05C7, 0x05C7}, {0x0610, 0x061A}, {0x064B, 0x065F}, {0x0670, 0x0670},
    {0x06D6, 0x06DC}, {0x06DF, 0x06E4}, {0x0E31, 0x0E31}, {0x0E34, 0x0E3A}, {0x0E47, 0x0E4E},
    {0x1AB0, 0x1AFF}, {0x1DC0, 0x1DFF}, {0x200B, 0x200F}, {0x202A, 0x202E}, {0x2060, 0x2064},
    {0x20D0, 0x20FF}, {0xFE00, 0xFE0F}, {0xFE20, 0xFE2F}, {0xFEFF, 0xFEFF}, {0xE0100, 0xE01EF}};

template <size_t N> bool inRanges(const Range (&ranges)[N], uint32_t c) noexcept {
    for (const Range& r : ranges)
        if (c >= r.first && c <= r.last) return true;
    return false;
}

size_t columnsOf(std::string_view text, size_t at, size_t n) noexcept {
    if (n == 0) return 1;
    const uint32_t c = decode(text, at, n);
    if (inRanges(kZero, c)) return 0;
    return inRanges(kWide, c) ? 2 : 1;
}

} // namespace

size_t utf8SequenceLength(std::string_view text, size_t at) noexcept {
    if (at >= text.size()) return 0;
    const auto byte = [&](size_t i) { return static_cast<unsigned char>(text[i]); };
    const unsigned char lead = byte(at);
    if (lead < 0x80) return 1;
    size_t length = 0;
    unsigned char low =
        0x80; // the range of the second byte (excludes overlong forms, surrogates, > U+10FFFF)
    unsigned char high = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
        length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
        length = 3;
        if (lead == 0xE0) low = 0xA0;
        if (lead == 0xED) high = 0x9F;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
        length = 4;
        if (lead == 0xF0) low = 0x90;
        if (lead == 0xF4) high = 0x8F;
    } else {
        return 0;
    }
    if (text.size() - at < length) return 0;
    if (byte(at + 1) < low || byte(at + 1) > high) return 0;
    for (size_t i = 2; i < length; ++i)
        if (!isContinuation(byte(at + i))) return 0;
    return length;
}

bool isValidUtf8(std::string_view text) noexcept {
    for (size_t i = 0; i < text.size();) {
        const size_t n = utf8SequenceLength(text, i);
        if (n == 0) return false;
        i += n;
    }
    return true;
}

size_t utf8PrefixBytes(std::string_view text, size_t maxBytes) noexcept {
    size_t end = 0;
    while (end < text.size()) {
        const size_t n = characterBytes(text, end);
        if (end + n > maxBytes) break;
        end += n;
    }
    return end;
}

size_t utf8SuffixStart(std::string_view text, size_t maxBytes) noexcept {
    if (text.size() <= maxBytes) return 0;
    // Walk forward so that stray bytes and sequences are told apart exactly as utf8PrefixBytes does.
    size_t start = 0;
    while (start < text.size() && text.size() - start > maxBytes)
        start += characterBytes(text, start);
    return start;
}

size_t utf8Length(std::string_view text) noexcept {
    size_t count = 0;
    for (size_t i = 0; i < text.size(); i += characterBytes(text, i))
        ++count;
    return count;
}

std::string shortenText(std::string_view text, size_t maxCharacters) {
    if (utf8Length(text) <= maxCharacters) return std::string(text);
    const size_t keep = maxCharacters > 3 ? maxCharacters - 3 : 0;
    size_t end = 0;
    for (size_t kept = 0; kept < keep && end < text.size(); ++kept)
        end += characterBytes(text, end);
    return std::string(text.substr(0, end)) + "...";
}

std::string printableText(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (size_t i = 0; i < text.size();) {
        const auto c = static_cast<unsigned char>(text[i]);
        const size_t n = utf8SequenceLength(text, i);
        if (n == 0 || (n == 1 && ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F))) {
            appendHexByte(out, c);
            ++i;
            continue;
        }
        out.append(text.substr(i, n));
        i += n;
    }
    return out;
}

std::string quotedText(std::string_view text, size_t maxCharacters) {
    const std::string cut =
        maxCharacters == std::string_view::npos ? std::string(text) : shortenText(text, maxCharacters);
    std::string out = "\"";
    out.reserve(cut.size() + 2);
    for (size_t i = 0; i < cut.size();) {
        const auto c = static_cast<unsigned char>(cut[i]);
        const size_t n = utf8SequenceLength(cut, i);
        if (n == 0) {
            appendHexByte(out, c);
            ++i;
            continue;
        }
        if (n > 1) {
            out.append(cut, i, n);
            i += n;
            continue;
        }
        ++i;
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        case '\r':
            out += "\\r";
            break;
        case '\b':
            out += "\\b";
            break;
        case '\f':
            out += "\\f";
            break;
        default:
            if (c < 0x20) {
                static const char kHex[] = "0123456789abcdef";
                out += "\\u00";
                out += kHex[c >> 4];
                out += kHex[c & 0x0F];
            } else {
                out += char(c);
            }
        }
    }
    out += '"';
    return out;
}

size_t displayColumns(std::string_view text) noexcept {
    size_t columns = 0;
    for (size_t i = 0; i < text.size();) {
        const size_t n = utf8SequenceLength(text, i);
        columns += columnsOf(text, i, n);
        i += n == 0 ? 1 : n;
    }
    return columns;
}

std::string padColumns(std::string_view text, size_t columns) {
    std::string out(text);
    const size_t used = displayColumns(text);
    if (used < columns) out.append(columns - used, ' ');
    return out;
}

std::string fitColumns(std::string_view text, size_t columns) {
    size_t end = 0;
    size_t used = 0;
    while (end < text.size()) {
        const size_t n = utf8SequenceLength(text, end);
        const size_t w = columnsOf(text, end, n);
        if (used + w > columns) break;
        used += w;
        end += n == 0 ? 1 : n;
    }
    return padColumns(text.substr(0, end), columns);
}

} // namespace segue
