// Text in messages (segue/core/MessageText.h): cuts on character boundaries, escapes of bytes that are
// not UTF-8, terminal columns.
#include "segue/core/Error.h"
#include "segue/core/MessageText.h"

#include <catch2/catch.hpp>

#include <string>

using namespace segue;

namespace {

const std::string kE = "\xC3\xA9";            // é (2 bytes)
const std::string kKan = "\xE6\xBC\xA2";      // 漢 (3 bytes, 2 columns)
const std::string kNote = "\xF0\x9F\x8E\xB5"; // 🎵 (4 bytes, 2 columns)
const std::string kShin = "\xD7\xA9";         // ש (Hebrew, 2 bytes)

} // namespace

TEST_CASE("message text: well-formed and ill-formed UTF-8 sequences", "[messages]") {
    CHECK(utf8SequenceLength("a", 0) == 1);
    CHECK(utf8SequenceLength(kE, 0) == 2);
    CHECK(utf8SequenceLength(kKan, 0) == 3);
    CHECK(utf8SequenceLength(kNote, 0) == 4);
    CHECK(utf8SequenceLength(kE, 1) == 0);                 // a continuation byte alone
    CHECK(utf8SequenceLength("\xC0\x80", 0) == 0);         // overlong NUL
    CHECK(utf8SequenceLength("\xE0\x80\x80", 0) == 0);     // overlong
    CHECK(utf8SequenceLength("\xED\xA0\x80", 0) == 0);     // a UTF-16 surrogate
    CHECK(utf8SequenceLength("\xF4\x90\x80\x80", 0) == 0); // beyond U+10FFFF
    CHECK(utf8SequenceLength("\xE6\xBC", 0) == 0);         // cut short
    CHECK(utf8SequenceLength("\xFF", 0) == 0);
    CHECK(isValidUtf8("musique-" + kE + kKan + kNote + kShin));
    CHECK_FALSE(isValidUtf8("caf\xE9")); // Latin-1
}

TEST_CASE("message text: cuts never split a character", "[messages]") {
    const std::string text = "ab" + kE + kKan + kNote; // 2 + 2 + 3 + 4 = 11 bytes
    CHECK(utf8PrefixBytes(text, 11) == 11);
    CHECK(utf8PrefixBytes(text, 10) == 7);
    CHECK(utf8PrefixBytes(text, 6) == 4);
    CHECK(utf8PrefixBytes(text, 3) == 2);
    CHECK(utf8PrefixBytes("a\xFF"
                          "b",
                          2) == 2); // a stray byte counts one
    CHECK(utf8SuffixStart(text, 4) == 7);
    CHECK(utf8SuffixStart(text, 6) == 7);
    CHECK(utf8SuffixStart(text, 7) == 4);
    CHECK(utf8SuffixStart(text, 20) == 0);
    CHECK(utf8Length(text) == 5);

    // 60 characters at most, the last 3 of them "...": 57 characters of the text are kept.
    const std::string e40 = [] {
        std::string s;
        for (int i = 0; i < 60; ++i)
            s += kE;
        return s;
    }();
    const std::string cut = shortenText("musique-" + e40, 60);
    CHECK(cut.size() == 8 + 49 * 2 + 3);
    CHECK(cut.substr(0, 10) == "musique-" + kE);
    CHECK(cut.substr(cut.size() - 5) == kE + "...");
    CHECK(isValidUtf8(cut));
    CHECK(shortenText("short", 60) == "short");
    CHECK(shortenText(kKan + kKan + kKan, 3) == kKan + kKan + kKan);
    CHECK(shortenText(kKan + kKan + kKan + kKan, 3) == "...");
}

TEST_CASE("message text: printable and quoted forms escape what cannot be shown", "[messages]") {
    CHECK(printableText("caf\xE9.wav") == "caf\\xE9.wav");
    CHECK(printableText("a\x1B[31m\tb\n") == "a\\x1B[31m\tb\n");
    CHECK(printableText("\x7F") == "\\x7F");
    CHECK(printableText(std::string("a\0b", 3)) == "a\\x00b");
    CHECK(printableText(kKan + kNote + kShin) == kKan + kNote + kShin);
    CHECK(printableText("\xE6\xBC") == "\\xE6\\xBC"); // a character cut short

    CHECK(quotedText("kick") == "\"kick\"");
    CHECK(quotedText("say \"hi\"\\\n") == "\"say \\\"hi\\\"\\\\\\n\"");
    CHECK(quotedText(std::string("\x01", 1)) == "\"\\u0001\"");
    CHECK(quotedText("caf\xE9") == "\"caf\\xE9\"");
    CHECK(quotedText(kKan + "/" + kNote) == "\"" + kKan + "/" + kNote + "\"");
    CHECK(quotedText("abcdefgh", 6) == "\"abc...\"");

    // Every Error's message is printable, whoever wrote it.
    const Error error = makeError(ErrorCode::FileNotFound, "sons/caf\xE9/" + kKan + ".wav: no such file");
    CHECK(error.message == "sons/caf\\xE9/" + kKan + ".wav: no such file");
    CHECK(isValidUtf8(error.message));
}

TEST_CASE("message text: columns count terminal cells, not bytes", "[messages]") {
    CHECK(displayColumns("kick") == 4);
    CHECK(displayColumns(kE) == 1);
    CHECK(displayColumns(kKan + kKan) == 4);
    CHECK(displayColumns(kNote) == 2);
    CHECK(displayColumns(kShin + kShin) == 2);
    CHECK(displayColumns("e\xCC\x81") == 1); // e + combining acute
    CHECK(padColumns(kKan, 4) == kKan + "  ");
    CHECK(padColumns("toolong", 3) == "toolong");
    CHECK(fitColumns(kKan + kKan + kKan, 5) == kKan + kKan + " ");
    CHECK(fitColumns("caf" + kE + "-bus", 5) == "caf" + kE + "-");
}
