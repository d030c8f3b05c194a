// [loops] metadata: acid / basc / smpl reading, derived tempo, validation messages, tagging round trip.
#include "LoopTestUtil.h"
#include "TestSupport.h"

#include "segue/core/AudioFile.h"
#include "segue/music/loops/LoopMetadata.h"
#include "segue/music/loops/LoopStretch.h"

#include <catch2/catch.hpp>
#include <sndfile.h>

#include <cmath>
#include <limits>

using namespace segue;
using namespace segue::music;
using namespace segue::test::loops;

namespace {

std::string writeFile(const std::string& dir, const std::string& name, const std::string& bytes) {
    const std::string path = dir + "/" + name;
    segue::test::writeBytes(path, bytes);
    return path;
}

} // namespace

TEST_CASE("acid chunk fields are read and the tempo is derived from beats and length", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-acid");
    // 4 beats of 4/4 in 44100 frames at 22050 Hz = 120 bpm; the chunk claims 97 bpm.
    const std::string path = writeFile(
        dir, "a.wav", wavBytes(22050, 44100, "acid", acidBody(0x02 | 0x04 | 0x08, 0x39, 4, 4, 4, 97.0f)));
    auto m = readLoopMetadata(path);
    REQUIRE(m.ok());
    CHECK(m->chunk == LoopChunk::Acid);
    CHECK(m->kind == LoopKind::Loop);
    CHECK(m->beats == 4);
    CHECK(m->meterNumerator == 4);
    CHECK(m->meterDenominator == 4);
    CHECK(m->storedBpm == Approx(97.0));
    CHECK(m->bpm == 120.0); // derived, exactly
    REQUIRE(m->rootNote);
    CHECK(*m->rootNote == 57); // A3
    CHECK(m->flags.stretch);
    CHECK(m->flags.diskBased);
    CHECK_FALSE(m->flags.highOctave);
    CHECK(m->loopFrames() == 44100);
}

TEST_CASE("acid high-octave flag, meter in eighths and one-shots", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-acid2");
    // 7/8, 7 eighth-note beats in 22050 frames at 22050 Hz: 3.5 quarter notes per second = 210 bpm.
    auto m = readLoopMetadata(writeFile(
        dir, "b.wav", wavBytes(22050, 22050, "acid", acidBody(0x02 | 0x10, 0x32, 7, 8, 7, 210.0f))));
    REQUIRE(m.ok());
    CHECK(m->bpm == Approx(210.0).epsilon(1e-12));
    REQUIRE(m->rootNote);
    CHECK(*m->rootNote == 62); // D4: 0x32 + 12
    CHECK(m->flags.highOctave);

    auto shot = readLoopMetadata(
        writeFile(dir, "c.wav", wavBytes(22050, 22050, "acid", acidBody(0x01, 0x3C, 0, 4, 4, 120.0f))));
    REQUIRE(shot.ok());
    CHECK(shot->kind == LoopKind::OneShot); // zero beats are fine for a one-shot
    CHECK_FALSE(shot->rootNote);
}

TEST_CASE("malformed acid chunks are rejected with the file and the field", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-bad");
    struct Case {
        const char* name;
        std::string body;
        const char* field;
    };
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const Case cases[] = {
        {"zero-beats.wav", acidBody(0x00, 0x3C, 0, 4, 4, 120.0f),
         "acid chunk: beats: expected 1..65535 beats for a loop, found 0"},
        {"nan-tempo.wav", acidBody(0x00, 0x3C, 4, 4, 4, nan),
         "acid chunk: tempo: expected a tempo in (0, 1000] bpm, found nan"},
        {"absurd-tempo.wav", acidBody(0x00, 0x3C, 4, 4, 4, 5000.0f),
         "acid chunk: tempo: expected a tempo in (0, 1000] bpm, found 5000"},
        {"too-many-beats.wav", acidBody(0x00, 0x3C, 64, 4, 4, 120.0f),
         "acid chunk: beats: expected beats that fit the length (20..400 bpm), found 64 beats in 44100 "
         "frames at 22050 Hz = 1920 bpm"},
        {"bad-meter.wav", acidBody(0x00, 0x3C, 4, 3, 4, 120.0f), "acid chunk: meter"},
        {"short.wav", std::string(10, '\0'), "acid chunk: expected 24 bytes, found 10 bytes"},
    };
    for (const Case& c : cases) {
        INFO(c.name);
        const std::string path = writeFile(dir, c.name, wavBytes(22050, 44100, "acid", c.body));
        auto m = readLoopMetadata(path);
        REQUIRE_FALSE(m.ok());
        CHECK(m.error().code == ErrorCode::CorruptFile);
        CHECK_THAT(m.error().message, Catch::Contains(path) && Catch::Contains(c.field));
    }
}

TEST_CASE("overrides win over the chunk and are named in messages", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-over");
    const std::string path =
        writeFile(dir, "a.wav", wavBytes(22050, 44100, "acid", acidBody(0x02, 0x3C, 4, 4, 4, 120.0f)));
    auto m = readLoopMetadata(path, LoopOverrides{.beats = 8, .clearRootNote = true});
    REQUIRE(m.ok());
    CHECK(m->bpm == 240.0);
    CHECK_FALSE(m->rootNote);
    auto bad = readLoopMetadata(path, LoopOverrides{.beats = 0});
    REQUIRE_FALSE(bad.ok());
    CHECK_THAT(bad.error().message, Catch::Contains("overrides: beats"));
    // A plain WAV is a one-shot until an override makes it a loop.
    const std::string plain = writeFile(dir, "plain.wav", wavBytes(22050, 44100));
    auto p = readLoopMetadata(plain);
    REQUIRE(p.ok());
    CHECK(p->chunk == LoopChunk::None);
    CHECK(p->kind == LoopKind::OneShot);
    auto q = readLoopMetadata(plain, LoopOverrides{.kind = LoopKind::Loop, .beats = 2});
    REQUIRE(q.ok());
    CHECK(q->kind == LoopKind::Loop);
    CHECK(q->bpm == 60.0);
}

TEST_CASE("AIFF basc chunk: beats, meter, root, tempo from the length", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-basc");
    const std::string path = writeFile(dir, "a.aiff", aiffWithBasc(22050, 33075, 6, 55, 3, 4, 0));
    auto m = readLoopMetadata(path);
    REQUIRE(m.ok());
    CHECK(m->chunk == LoopChunk::Basc);
    CHECK(m->kind == LoopKind::Loop);
    CHECK(m->beats == 6);
    CHECK(m->meterNumerator == 3);
    CHECK(m->meterDenominator == 4);
    CHECK(m->bpm == Approx(240.0).epsilon(1e-12)); // 6 beats in 1.5 s
    REQUIRE(m->rootNote);
    CHECK(*m->rootNote == 55);
    auto shot = readLoopMetadata(writeFile(dir, "b.aiff", aiffWithBasc(22050, 33075, 6, 55, 3, 4, 1)));
    REQUIRE(shot.ok());
    CHECK(shot->kind == LoopKind::OneShot);
}

TEST_CASE("smpl loop points select the loop region", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-smpl");
    const std::string path = dir + "/smpl.wav";
    SF_INFO info{};
    info.samplerate = 22050;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
    REQUIRE(f);
    SF_INSTRUMENT inst{};
    inst.basenote = 45;
    inst.loop_count = 1;
    inst.loops[0].mode = SF_LOOP_FORWARD;
    inst.loops[0].start = 1000;
    inst.loops[0].end = 23050;
    inst.loops[0].count = 0;
    REQUIRE(sf_command(f, SFC_SET_INSTRUMENT, &inst, sizeof inst) == SF_TRUE);
    std::vector<short> samples(30000, 100);
    sf_writef_short(f, samples.data(), 30000);
    sf_close(f);
    auto m = readLoopMetadata(path, LoopOverrides{.kind = LoopKind::Loop, .beats = 2});
    REQUIRE(m.ok());
    REQUIRE(m->sampleLoops.size() == 1);
    CHECK(m->loopStartFrame == 1000);
    CHECK(m->loopFrames() == m->sampleLoops[0].endFrame - 1000);
    CHECK(std::abs(m->loopFrames() - 22050) <= 1); // libsndfile's end convention
    REQUIRE(m->sampleBaseNote);
    CHECK(*m->sampleBaseNote == 45);
}

TEST_CASE("note names and the smallest interval", "[loops]") {
    CHECK(*parseNoteName("C") == 48);
    CHECK(*parseNoteName("a") == 57);
    CHECK(*parseNoteName("F#") == 54);
    CHECK(*parseNoteName("Bb") == 58);
    CHECK(*parseNoteName("C4") == 60);
    CHECK(*parseNoteName("A-1") == 9);
    CHECK_FALSE(parseNoteName("H").ok());
    CHECK_FALSE(parseNoteName("C#x").ok());
    CHECK(noteName(57) == "A3");
    CHECK(smallestInterval(57, 60) == 3);  // A -> C: up 3
    CHECK(smallestInterval(60, 57) == -3); // C -> A: down 3
    CHECK(smallestInterval(48, 55) == -5); // C -> G: down 5, not up 7
    CHECK(smallestInterval(48, 54) == -6); // tritone: down
    CHECK(smallestInterval(50, 50 + 24) == 0);
}

TEST_CASE("tag round trip copies the audio bit-exact and writes the acid chunk", "[loops]") {
    const std::string dir = segue::test::makeTempDir("loops-tag");
    const std::string in = dir + "/in.wav";
    segue::test::writeWav(in, segue::test::sine(441.0, 22050, 44100, 2, 0.4), 2, 22050, true);
    const std::string out = dir + "/out.wav";
    auto tagged = tagLoopFile(in, out, AcidTag{.beats = 8, .rootNote = 48, .bpm = 240.0});
    REQUIRE(tagged.ok());
    CHECK(tagged->chunk == LoopChunk::Acid);
    CHECK(tagged->beats == 8);
    CHECK(tagged->storedBpm == 240.0);
    CHECK(tagged->bpm == 240.0);
    REQUIRE(tagged->rootNote);
    CHECK(*tagged->rootNote == 48);
    CHECK(tagged->flags.stretch);
    CHECK(tagged->flags.rootNoteSet);
    auto a = decodeAudioFile(in);
    auto b = decodeAudioFile(out);
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    CHECK(b->info.encoding == a->info.encoding);
    REQUIRE(a->samples.size() == b->samples.size());
    CHECK(std::memcmp(a->samples.data(), b->samples.data(), a->samples.size() * sizeof(float)) == 0);

    // Without --bpm the stored tempo is the derived one; one-shots keep their flag; no root stays unset.
    auto derived = tagLoopFile(in, dir + "/d.wav", AcidTag{.beats = 4});
    REQUIRE(derived.ok());
    CHECK(derived->storedBpm == Approx(120.0));
    CHECK_FALSE(derived->rootNote);
    auto shot = tagLoopFile(in, dir + "/s.wav", AcidTag{.beats = 4, .kind = LoopKind::OneShot});
    REQUIRE(shot.ok());
    CHECK(shot->kind == LoopKind::OneShot);
    CHECK(shot->flags.oneShot);
    // Beats that do not fit are refused before anything is written.
    auto bad = tagLoopFile(in, dir + "/bad.wav", AcidTag{.beats = 100});
    REQUIRE_FALSE(bad.ok());
    CHECK_THAT(bad.error().message, Catch::Contains("beats") && Catch::Contains("3000 bpm"));
    // Retagging a tagged file replaces the chunk.
    auto again = tagLoopFile(out, dir + "/again.wav", AcidTag{.beats = 2, .rootNote = 62});
    REQUIRE(again.ok());
    CHECK(again->beats == 2);
    CHECK(*again->rootNote == 62);
    CHECK(again->flags.highOctave);
}
