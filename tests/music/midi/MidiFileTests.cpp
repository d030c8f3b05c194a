// The Standard MIDI File reader: a hand-built file (exact ticks, tempo, time signature, running status,
// sysex skipped), and hostile files rejected with the byte offset, never read out of bounds.
#include "segue/music/midi/MidiClip.h"
#include "segue/music/midi/MidiFile.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

using namespace segue;
using namespace segue::music::midi;

namespace {

using Bytes = std::vector<uint8_t>;

void put32(Bytes& b, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8)
        b.push_back(uint8_t(v >> s));
}

Bytes header(int format, int tracks, uint16_t division) {
    Bytes b{'M', 'T', 'h', 'd'};
    put32(b, 6);
    b.push_back(uint8_t(format >> 8));
    b.push_back(uint8_t(format));
    b.push_back(uint8_t(tracks >> 8));
    b.push_back(uint8_t(tracks));
    b.push_back(uint8_t(division >> 8));
    b.push_back(uint8_t(division));
    return b;
}

void track(Bytes& file, const Bytes& body) {
    file.insert(file.end(), {'M', 'T', 'r', 'k'});
    put32(file, uint32_t(body.size()));
    file.insert(file.end(), body.begin(), body.end());
}

// Format 1, 96 ticks per quarter. Track 0: tempo 500000 us at 0, 3/4 at 0, tempo 400000 us at tick 192,
// end at 384. Track 1 (running status throughout): notes, a sysex, a 2-byte-delta, program changes.
Bytes handBuilt() {
    Bytes file = header(1, 2, 96);
    track(file, {0x00, 0xFF, 0x51, 0x03, 0x07, 0xA1, 0x20,       // tempo 500000
                 0x00, 0xFF, 0x58, 0x04, 0x03, 0x02, 0x18, 0x08, // 3/4
                 0x81, 0x40, 0xFF, 0x51, 0x03, 0x06, 0x1A, 0x80, // delta 192: tempo 400000
                 0x81, 0x40, 0xFF, 0x2F, 0x00});                 // delta 192: end of track (384)
    track(file, {0x00, 0x90, 60,   100,                          // 0: note on 60
                 0x30, 64,   90,                                 // 48: running status note on 64
                 0x30, 60,   0,                                  // 96: velocity 0 = note off 60
                 0x00, 0xF0, 0x03, 0x7E, 0x00, 0xF7,             // 96: sysex (skipped)
                 0x10, 0x80, 64,   0x40,                         // 112: note off 64
                 0x00, 0xB0, 7,    100,                          // 112: CC 7
                 0x81, 0x00, 0xE0, 0x00, 0x50,                   // 240: pitch bend (delta 128)
                 0x08, 0xC1, 5,                                  // 248: program change ch 2
                 0x00, 6,                                        // 248: running status program 6
                 0x00, 0xFF, 0x2F, 0x00});
    return file;
}

Result<MidiFile> parse(const Bytes& b) {
    return parseMidiFile(b.data(), b.size(), "hostile.mid");
}

std::string failure(const Bytes& b) {
    auto r = parse(b);
    REQUIRE_FALSE(r);
    return r.error().message;
}

} // namespace

TEST_CASE("SMF: a hand-built format 1 file parses to exact ticks, tempi and messages", "[music][midi]") {
    const Bytes bytes = handBuilt();
    auto file = parse(bytes);
    REQUIRE(file);
    CHECK(file->format == 1);
    CHECK(file->trackCount == 2);
    CHECK(file->ticksPerQuarter == 96);
    CHECK(file->endTick == 384);
    REQUIRE(file->tempi.size() == 2);
    CHECK(file->tempi[0].tick == 0);
    CHECK(file->tempi[0].microsPerQuarter == 500000);
    CHECK(file->tempi[1].tick == 192);
    CHECK(file->tempi[1].microsPerQuarter == 400000);
    REQUIRE(file->timeSignatures.size() == 1);
    CHECK(file->timeSignatures[0].numerator == 3);
    CHECK(file->timeSignatures[0].denominator == 4);

    struct Expect {
        int64_t tick;
        uint8_t status, d1, d2;
    };
    const std::vector<Expect> expected{{0, 0x90, 60, 100},    {48, 0x90, 64, 90},  {96, 0x80, 60, 0},
                                       {112, 0x80, 64, 0x40}, {112, 0xB0, 7, 100}, {240, 0xE0, 0, 0x50},
                                       {248, 0xC1, 5, 0},     {248, 0xC1, 6, 0}};
    REQUIRE(file->events.size() == expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
        INFO("event " << i);
        CHECK(file->events[i].tick == expected[i].tick);
        CHECK(file->events[i].bytes[0] == expected[i].status);
        CHECK(file->events[i].bytes[1] == expected[i].d1);
        CHECK(file->events[i].bytes[2] == expected[i].d2);
        CHECK(file->events[i].track == 1);
    }
    CHECK(file->events[6].size == 2);

    // In beats: 96 ticks = 1 quarter; with a 1-beat pickup, tick 0 is beat -1.
    const MidiClip clip = clipFromFile(*file, 4, -1.0);
    REQUIRE(clip.events.size() == 8);
    CHECK(clip.events[0].beat == -1.0);
    CHECK(clip.events[1].beat == -0.5);
    CHECK(clip.events[2].beat == 0.0);
    CHECK(clip.endBeat == 3.0);
    // In eighths (a x/8 meter) every beat count doubles.
    CHECK(clipFromFile(*file, 8, 0.0).events[1].beat == 1.0);

    music::TempoMap tempo;
    REQUIRE(tempoFromFile(*file, 4, 0.0, tempo));
    REQUIRE(tempo.points().size() == 2);
    CHECK(tempo.points()[0].bpm == 120.0);
    CHECK(tempo.points()[1].beat == 2.0);
    CHECK(tempo.points()[1].bpm == 150.0);
    CHECK(double(tempo.secondsAtBeat(4.0L)) == Approx(1.0 + 0.8).margin(1e-12));
}

TEST_CASE("SMF: format 0, unknown chunks skipped, a track without end of track", "[music][midi]") {
    Bytes file = header(0, 1, 480);
    file.insert(file.end(), {'X', 'y', 'z', 'w', 0, 0, 0, 2, 0xAA, 0xBB}); // an unknown chunk
    track(file, {0x00, 0x91, 72, 80, 0x83, 0x60, 0x81, 72, 0}); // delta 480: note off (no end of track)
    auto parsed = parse(file);
    REQUIRE(parsed);
    REQUIRE(parsed->events.size() == 2);
    CHECK(parsed->events[1].tick == 480);
    CHECK(parsed->events[1].bytes[0] == 0x81);
    CHECK(parsed->endTick == 480);
    CHECK(parsed->tempi.empty());
}

TEST_CASE("SMF: hostile files are rejected with the file name and the byte offset", "[music][midi]") {
    SECTION("not a MIDI file") {
        CHECK(failure({'R', 'I', 'F', 'F', 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}).find("hostile.mid: byte 0:") == 0);
    }
    SECTION("empty") {
        CHECK(failure({}).find("hostile.mid: byte 0:") == 0);
    }
    SECTION("SMPTE division") {
        const std::string m = failure(header(1, 1, 0xE728));
        CHECK(m.find("hostile.mid: byte 12:") == 0);
        CHECK(m.find("SMPTE") != std::string::npos);
    }
    SECTION("format 2") {
        CHECK(failure(header(2, 1, 96)).find("byte 8: format 2") != std::string::npos);
    }
    SECTION("zero ticks per quarter") {
        CHECK(failure(header(0, 1, 0)).find("byte 12:") != std::string::npos);
    }
    SECTION("a track chunk longer than the file") {
        Bytes b = header(0, 1, 96);
        b.insert(b.end(), {'M', 'T', 'r', 'k', 0x7F, 0xFF, 0xFF, 0xFF, 0x00, 0x90, 60, 100});
        const std::string m = failure(b);
        CHECK(m.find("hostile.mid: byte 18: chunk 'MTrk' claims 2147483647 bytes, only 4 remain") == 0);
    }
    SECTION("fewer tracks than declared") {
        Bytes b = header(1, 3, 96);
        track(b, {0x00, 0xFF, 0x2F, 0x00});
        CHECK(failure(b).find("byte 26: the header declares 3 tracks, found 1") != std::string::npos);
    }
    SECTION("header length absurd") {
        Bytes b = header(0, 1, 96);
        b[4] = 0xFF;
        CHECK(failure(b).find("byte 4: the header chunk claims") != std::string::npos);
    }
    SECTION("a delta time of 5 bytes") {
        Bytes b = header(0, 1, 96);
        track(b, {0x81, 0x81, 0x81, 0x81, 0x01, 0x90, 60, 100});
        CHECK(
            failure(b).find("byte 22: expected a delta time (variable-length quantity of at most 4 bytes)") !=
            std::string::npos);
    }
    SECTION("running status with no status") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 60, 100});
        CHECK(failure(b).find("byte 23: expected a status byte") != std::string::npos);
    }
    SECTION("a data byte with the top bit set") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 0x90, 60, 0xC8});
        CHECK(failure(b).find("byte 25: expected a data byte (0..127)") != std::string::npos);
    }
    SECTION("a meta event longer than its track") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 0xFF, 0x01, 0x8F, 0xFF, 0xFF, 0x7F, 'a'});
        CHECK(failure(b).find("byte 23: meta event claims") != std::string::npos);
    }
    SECTION("a sysex longer than its track") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 0xF0, 0x20, 0x01});
        CHECK(failure(b).find("byte 23: sysex event claims 32 bytes, only 1 remain") != std::string::npos);
    }
    SECTION("a system message in a track") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 0xF8});
        CHECK(failure(b).find("byte 23: expected a channel, meta or sysex event") != std::string::npos);
    }
    SECTION("a tempo of 0") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 0xFF, 0x51, 0x03, 0, 0, 0});
        CHECK(failure(b).find("byte 26: expected a tempo of at least 1") != std::string::npos);
    }
    SECTION("a message cut by the end of its chunk") {
        Bytes b = header(0, 1, 96);
        track(b, {0x00, 0x90, 60});
        CHECK(failure(b).find("byte 25: expected a data byte of a channel message, found the end") !=
              std::string::npos);
    }
}

TEST_CASE("SMF: every truncation and 20,000 random corruptions end in a result, never a crash",
          "[music][midi]") {
    const Bytes good = handBuilt();
    int rejected = 0;
    for (size_t n = 0; n < good.size(); ++n) {
        const Bytes cut(good.begin(), good.begin() + long(n));
        auto r = parse(cut);
        if (!r) {
            ++rejected;
            CHECK(r.error().message.find("hostile.mid: byte ") == 0);
        }
    }
    // Every prefix that stops before the last track's end of track is missing a declared track or bytes.
    CHECK(rejected == int(good.size()));
    std::mt19937 random(7);
    int ok = 0;
    for (int i = 0; i < 20000; ++i) {
        Bytes b = good;
        const int edits = 1 + int(random() % 4);
        for (int e = 0; e < edits; ++e)
            b[random() % b.size()] = uint8_t(random());
        auto r = parse(b);
        if (r) {
            ++ok;
            for (const MidiFileEvent& ev : r->events) {
                REQUIRE(ev.bytes[0] >= 0x80);
                REQUIRE(ev.bytes[0] < 0xF0);
                REQUIRE(ev.bytes[1] < 0x80);
                REQUIRE(ev.bytes[2] < 0x80);
            }
        } else {
            REQUIRE(r.error().message.find("hostile.mid: ") == 0);
        }
    }
    CHECK(ok > 0);
    CHECK(ok < 20000);
}
