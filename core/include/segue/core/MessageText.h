#pragma once
// Text in messages: names, paths and values quoted in error messages, logs, tables and JSON outputs come
// from content written in any language, and from bytes nobody checked. These helpers cut text on UTF-8
// character boundaries (never inside a multi-byte character) and escape what cannot be shown (bytes that
// are not UTF-8 become \xNN), so a message is always valid UTF-8 and writing it (to a terminal, or as a
// JSON string) cannot fail or throw.
//
// Threads: [any]. Pure functions; they allocate (control and loader threads only, never [audio]).

#include <cstddef>
#include <string>
#include <string_view>

namespace segue {

// [any] The length in bytes of the well-formed UTF-8 sequence starting at `text[at]` (1 to 4), or 0 when
// the byte there does not start one (a stray continuation byte, an overlong form, a surrogate, a value
// beyond U+10FFFF or a sequence cut short).
size_t utf8SequenceLength(std::string_view text, size_t at) noexcept;

// [any] True when every byte of `text` belongs to a well-formed UTF-8 sequence.
bool isValidUtf8(std::string_view text) noexcept;

// [any] The number of bytes of the longest start of `text` that is at most `maxBytes` long and does not
// end inside a character (a well-formed sequence is never split; stray bytes count one each).
size_t utf8PrefixBytes(std::string_view text, size_t maxBytes) noexcept;

// [any] The byte offset where the longest end of `text` of at most `maxBytes` bytes starts, on a
// character boundary.
size_t utf8SuffixStart(std::string_view text, size_t maxBytes) noexcept;

// [any] The number of characters (code points; a stray byte counts one).
size_t utf8Length(std::string_view text) noexcept;

// [any] `text` cut to at most `maxCharacters` characters: when longer, its first `maxCharacters - 3`
// characters followed by "...".
std::string shortenText(std::string_view text, size_t maxCharacters);

// [any] `text` as a message shows it: well-formed UTF-8 (accents, CJK, emoji, right-to-left text) is kept
// as is, tab and newline too; every other byte below 0x20, DEL, and every byte that is not part of
// well-formed UTF-8 becomes "\xNN" (upper-case hex). The result is always valid UTF-8.
std::string printableText(std::string_view text);

// [any] `text` in double quotes, escaped the way JSON escapes a string (\" \\ \n \t \r \b \f, \u00NN for
// other control characters; UTF-8 kept as is), with bytes that are not UTF-8 as "\xNN" and, when
// `maxCharacters` is given, cut like shortenText first: the "found ..." part of a message.
std::string quotedText(std::string_view text, size_t maxCharacters = std::string_view::npos);

// [any] How many terminal columns `text` takes: 2 for East Asian wide and full-width characters and most
// emoji, 0 for combining marks and zero-width characters, 1 for the rest (a stray byte counts 1, as the
// \xNN it would be shown as is cut elsewhere).
size_t displayColumns(std::string_view text) noexcept;

// [any] `text` padded with spaces to `columns` terminal columns (printf's %-Ns, counted in columns,
// not bytes); never cut.
std::string padColumns(std::string_view text, size_t columns);

// [any] `text` cut on a character boundary to at most `columns` terminal columns, then padded to exactly
// `columns` (printf's %-N.Ns, without splitting a character).
std::string fitColumns(std::string_view text, size_t columns);

} // namespace segue
