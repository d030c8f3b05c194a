// MIDI cues through the whole path (scene file -> music engine -> core engine -> an insert node): every
// message reaches the node at the frame the tempo map predicts (0 frames of error) at 44.1, 48 and
// 96 kHz and block sizes 1, 64 and 4096 across a tempo change and a ramp; no note hangs after a cue's
// end, a transition, a fade or a stop; renders are deterministic; scene mistakes name the place.
#include "TestSupport.h"

#include "segue/core/Node.h"
#include "segue/core/Scene.h"
#include "segue/music/MusicScene.h"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

using namespace segue;
using namespace segue::music;

namespace {

struct Received {
    int64_t frame;
    uint8_t bytes[3];
    bool operator==(const Received& o) const {
        return frame == o.frame && bytes[0] == o.bytes[0] && bytes[1] == o.bytes[1] && bytes[2] == o.bytes[2];
    }
};

// A node that records the MIDI it receives, with the engine frame of each message. Storage is reserved
// in prepare(); process() only appends within it.
class MidiRecorder final : public Node {
public:
    Result<void> prepare(const NodePrepare&) override {
        received.reserve(1 << 16);
        return {};
    }
    ProcessStatus process(const ProcessContext& c) noexcept override {
        for (int i = 0; i < c.eventCount; ++i) {
            const NodeEvent& e = c.events[i];
            if (e.type != NodeEventType::Midi || received.size() == received.capacity()) continue;
            received.push_back({c.engineFrame + e.frameOffset, {e.midi[0], e.midi[1], e.midi[2]}});
        }
        return ProcessStatus::Continue;
    }
    void reset() noexcept override {}
    const char* typeName() const noexcept override { return "test_midi_recorder"; }
    std::vector<Received> received;
};

std::vector<std::shared_ptr<MidiRecorder>>& recorders() {
    static std::vector<std::shared_ptr<MidiRecorder>> all;
    return all;
}

void registerRecorder() {
    static const bool once = [] {
        registerNodeType("test_midi_recorder",
                         [](const SceneInsert&, const std::string&) -> Result<std::shared_ptr<Node>> {
                             auto node = std::make_shared<MidiRecorder>();
                             recorders().push_back(node);
                             return std::shared_ptr<Node>(node);
                         });
        return true;
    }();
    (void)once;
    registerSceneExtensions();
}

struct MidiRender {
    std::vector<Received> synth;  // what the node on bus "synth" received
    std::vector<Received> synth2; // bus "synth2"
    std::vector<MusicEvent> events;
};

// Renders `frames` of a scene whose buses "synth" and "synth2" each hold one recorder.
MidiRender renderMidi(const std::string& music, int rate, int64_t frames, int block,
                      const std::string& dir = "/tmp", const std::vector<int>& blocks = {}) {
    registerRecorder();
    const std::string text =
        "{\"segue_scene\": 1, \"sample_rate\": " + std::to_string(rate) +
        ", \"buses\": [{\"id\": \"synth\", \"inserts\": [{\"type\": \"test_midi_recorder\"}]},"
        " {\"id\": \"synth2\", \"inserts\": [{\"type\": \"gain\"}, {\"type\": \"test_midi_recorder\"}]}],"
        " \"music\": " +
        music + "}";
    auto scene = parseScene(text, dir + "/midi-scene.json");
    if (!scene) FAIL(scene.error().describe());
    auto engine = Engine::create(
        EngineConfig{.sampleRate = rate, .blockFrames = 4096, .renderMode = RenderMode::Offline});
    if (!engine) FAIL(engine.error().describe());
    recorders().clear();
    auto instance = applyScene(**engine, *scene);
    if (!instance) FAIL(instance.error().describe());
    REQUIRE(recorders().size() == 2);
    auto synth = recorders()[0], synth2 = recorders()[1];
    SceneTimeline timeline(*scene, *instance);
    MusicEngine* musicEngine = findMusicEngine(*instance);
    REQUIRE(musicEngine != nullptr);
    std::vector<float> out(size_t(4096) * 2);
    MidiRender r;
    size_t i = 0;
    for (int64_t done = 0; done < frames; ++i) {
        const int want = blocks.empty() ? block : blocks[i % blocks.size()];
        const int n = int(std::min<int64_t>(want, frames - done));
        timeline.dispatch(**engine, done + n);
        (*engine)->render(out.data(), n);
        if ((i & 63) == 63) (*engine)->update();
        for (auto& e : musicEngine->takeEvents())
            r.events.push_back(std::move(e));
        done += n;
    }
    (*engine)->update();
    CHECK((*engine)->stats().commandsDropped == 0);
    r.synth = synth->received;
    r.synth2 = synth2->received;
    return r;
}

// Seconds at `beat` of: 120 bpm for beats 0..2, a linear-in-time ramp 100 -> 160 bpm over beats 2..4,
// 160 bpm after. Written out here, independently of TempoMap.
long double secondsAt(long double beat) {
    if (beat <= 2.0L) return beat * 60.0L / 120.0L;
    const long double b0 = 100.0L, b1 = 160.0L, L = 2.0L;
    const long double T = 120.0L * L / (b0 + b1); // seconds the ramp takes
    if (beat <= 4.0L) {
        // beats(t) = (b0 t + (b1 - b0) t^2 / (2T)) / 60 = beat - 2  ->  a t^2 + b t - c = 0
        const long double a = (b1 - b0) / (2.0L * T), b = b0, c = (beat - 2.0L) * 60.0L;
        const long double t = (-b + std::sqrt(b * b + 4.0L * a * c)) / (2.0L * a);
        return 1.0L + t;
    }
    return 1.0L + T + (beat - 4.0L) * 60.0L / 160.0L;
}

int64_t frameOf(long double beat, int rate) {
    return int64_t(std::ceil(secondsAt(beat) * rate - 1e-6L));
}

const char* kTimedCue = R"({
  "cues": [{"id": "m", "categories": ["x"], "length_beats": 6, "tail_beats": 0, "loops": 2,
            "tempo": [{"beat": 0, "bpm": 120}, {"beat": 2, "bpm": 100, "ramp_to_bpm": 160, "ramp_beats": 2}],
            "instrument": "synth",
            "midi": {"notes": [{"beat": 0, "note": 60, "length_beats": 0.5, "velocity": 100},
                               {"beat": 0.75, "note": 62, "length_beats": 1.0, "velocity": 90, "channel": 2},
                               {"at": "1:3.5", "note": 64, "length_beats": 0.3},
                               {"beat": 2.6, "note": 65, "length_beats": 0.6},
                               {"beat": 3.3, "note": 67, "length_beats": 1.2},
                               {"at": "2:2.1", "note": 69, "length_beats": 0.2},
                               {"beat": 5.5, "note": 72, "length_beats": 4}],
                     "cc": [{"beat": 3.9, "cc": 74, "value": 33}],
                     "bend": [{"beat": 4.4, "value": 4096}]}}],
  "initial": {"category": "x"}
})";

struct Expected {
    long double beat;
    uint8_t status, d1, d2;
};

} // namespace

TEST_CASE("MIDI cue: messages land on the tempo map's frame at any rate and block size", "[music][midi]") {
    const int rate = GENERATE(44100, 48000, 96000);
    const int block = GENERATE(1, 64, 4096);
    INFO("rate " << rate << ", block " << block);
    // The note at 5.5 is cut at the cue's end (beat 6), where
    // the next pass starts with its first note-on; the bend is re-centred there.
    const std::vector<Expected> pass{
        {0.0L, 0x90, 60, 100}, {0.5L, 0x80, 60, 0},   {0.75L, 0x91, 62, 90}, {1.75L, 0x81, 62, 0},
        {2.5L, 0x90, 64, 100}, {2.6L, 0x90, 65, 100}, {2.8L, 0x80, 64, 0},   {3.2L, 0x80, 65, 0},
        {3.3L, 0x90, 67, 100}, {3.9L, 0xB0, 74, 33},  {4.4L, 0xE0, 0, 96},   {4.5L, 0x80, 67, 0},
        {5.1L, 0x90, 69, 100}, {5.3L, 0x80, 69, 0},   {5.5L, 0x90, 72, 100},
    };
    const int64_t exit = frameOf(6.0L, rate);
    const MidiRender r = renderMidi(kTimedCue, rate, exit + 1, block);
    std::vector<Received> expected;
    for (const Expected& e : pass)
        expected.push_back({frameOf(e.beat, rate), {e.status, e.d1, e.d2}});
    expected.push_back({exit, {0x80, 72, 0}});   // cut at the end of the cue
    expected.push_back({exit, {0xE0, 0, 64}});   // the bend re-centred
    expected.push_back({exit, {0x90, 60, 100}}); // the second pass
    REQUIRE(r.synth.size() == expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
        INFO("message " << i << " expected frame " << expected[i].frame << " got " << r.synth[i].frame);
        CHECK(r.synth[i] == expected[i]);
    }
    CHECK(r.synth2.empty());
}

TEST_CASE("MIDI cue: a file's tempo map and ticks drive the frames, and a pickup plays before the entry",
          "[music][midi]") {
    // 96 ticks per quarter: tempo 120 at 0, 150 at tick 192 (2 beats into the file, 1 beat after the entry).
    static const char kHeader[] = "MThd\0\0\0\6\0\0\0\1\0\x60";
    static const char kBody[] = "\x00\xFF\x51\x03\x07\xA1\x20" // tempo 500000
                                "\x00\x90\x3C\x64"             // 0: note on 60 (the pickup)
                                "\x60\x80\x3C\x00"             // 96: off 60 (the entry)
                                "\x00\x90\x3E\x50"             // 96: on 62
                                "\x60\xFF\x51\x03\x06\x1A\x80" // 192: tempo 400000
                                "\x30\x80\x3E\x00"             // 240: off 62
                                "\x81\x00\xFF\x2F\x00";        // 368: end of track
    const std::string body(kBody, sizeof kBody - 1);
    std::string bytes(kHeader, sizeof kHeader - 1);
    bytes += std::string("MTrk\0\0\0", 7) + char(body.size()) + body;
    const std::string dir = segue::test::makeTempDir("midi-file-cue");
    segue::test::writeBytes(dir + "/clip.mid", bytes);
    const std::string music =
        R"({"cues": [{"id": "f", "categories": ["x"], "length_beats": 3, "pickup_beats": 1, "tail_beats": 0,
                                  "instrument": {"bus": "synth2", "insert": 1}, "midi": "clip.mid"}],
                                  "initial": {"category": "x"}})";
    const int rate = 48000;
    const MidiRender r = renderMidi(music, rate, rate * 3, 64, dir);
    // Entry at frame 0.5 s (the pickup: 1 beat at 120 bpm); beat 1 after the entry at +0.5 s; then 150 bpm.
    const int64_t entry = rate / 2;
    REQUIRE(r.synth2.size() >= 4);
    CHECK(r.synth2[0] == Received{0, {0x90, 60, 100}});
    CHECK(r.synth2[1] == Received{entry, {0x80, 60, 0}});
    CHECK(r.synth2[2] == Received{entry, {0x90, 62, 80}});
    CHECK(r.synth2[3] ==
          Received{entry + rate / 2 + int64_t(std::ceil(0.5 * 0.4 * rate - 1e-6)), {0x80, 62, 0}});
    CHECK(r.synth.empty());
}

namespace {

// Two MIDI cues on two instruments; a transition at the next bar; A holds long notes across it.
std::string transitionScore(const std::string& rule) {
    return R"({
  "tempo_bpm": 132, "meter": "4/4",
  "cues": [
    {"id": "a", "categories": ["calm"], "length_bars": 4, "instrument": "synth",
     "midi": {"notes": [{"beat": 0, "note": 48, "length_beats": 16}, {"beat": 1.5, "note": 55, "length_beats": 6},
                        {"beat": 3.75, "note": 60, "length_beats": 0.5}, {"beat": 5.25, "note": 63, "length_beats": 3},
                        {"beat": 9, "note": 67, "length_beats": 2}],
              "cc": [{"beat": 2, "cc": 64, "value": 127}]}},
    {"id": "b", "categories": ["fight"], "length_bars": 2, "instrument": {"bus": "synth2", "insert": 1},
     "midi": {"notes": [{"beat": 0, "note": 36, "length_beats": 1}, {"beat": 2, "note": 38, "length_beats": 4}]}}
  ],
  "transitions": [)" +
           rule + R"(],
  "initial": {"category": "calm"},
  "script": [{"time_s": 2.3, "category": "fight"}, {"time_s": 4.9, "stop": {"fade": {"beats": 1}}}]
})";
}

// Note and sustain state after replaying `messages`.
struct Held {
    int notes = 0;
    int sustained = 0;
    int64_t lastOff = -1;
};
Held replay(const std::vector<Received>& messages) {
    std::array<int, 16 * 128> on{};
    std::array<int, 16> pedal{};
    Held h;
    for (const Received& m : messages) {
        const int type = m.bytes[0] & 0xF0, ch = m.bytes[0] & 0x0F;
        if (type == 0x90) ++on[size_t(ch * 128 + m.bytes[1])];
        if (type == 0x80 && on[size_t(ch * 128 + m.bytes[1])] > 0)
            --on[size_t(ch * 128 + m.bytes[1])], h.lastOff = m.frame;
        if (type == 0xB0 && m.bytes[1] == 64) pedal[size_t(ch)] = m.bytes[2] >= 64;
    }
    for (int v : on)
        h.notes += v;
    for (int v : pedal)
        h.sustained += v;
    return h;
}

int64_t eventFrame(const MidiRender& r, MusicEventType type) {
    for (const auto& e : r.events)
        if (e.type == type) return e.frame;
    return -1;
}

} // namespace

TEST_CASE("MIDI cue: no hanging notes after a transition, a fade or a stop", "[music][midi]") {
    const int rate = 48000;
    const int64_t frames = rate * 7;
    SECTION("cut at the next bar") {
        const MidiRender r =
            renderMidi(transitionScore(R"({"from": "*", "to": "*", "exit": "next_bar"})"), rate, frames, 64);
        const int64_t sync = eventFrame(r, MusicEventType::TransitionPerformed);
        // 132 bpm: bar 2 starts at beat 8; the request at 2.3 s is at beat 5.06, so the next bar line is
        // beat 8.
        CHECK(sync == int64_t(std::ceil(8 * 60.0 / 132.0 * rate - 1e-6)));
        const Held h = replay(r.synth);
        CHECK(h.notes == 0);
        CHECK(h.sustained == 0);
        // A's notes 48, 55 (held) and the pedal are released exactly at the sync frame; 67 (beat 9) never
        // starts.
        int offsAtSync = 0;
        for (const Received& m : r.synth) {
            CHECK(m.frame <= sync);
            if (m.frame == sync && ((m.bytes[0] & 0xF0) == 0x80 || (m.bytes[0] == 0xB0 && m.bytes[1] == 64)))
                ++offsAtSync;
            CHECK_FALSE((m.bytes[0] == 0x90 && m.bytes[1] == 67));
        }
        CHECK(offsAtSync == 3); // 48, 63 (5.25 + 3 > 8) and the pedal; 55 ended at 7.5
        // B starts at the sync; the stop at 4.9 s fades over one beat and releases what B holds (38) at its
        // end.
        REQUIRE_FALSE(r.synth2.empty());
        CHECK(r.synth2.front() == Received{sync, {0x90, 36, 100}});
        const Held b = replay(r.synth2);
        CHECK(b.notes == 0);
        CHECK(b.lastOff == int64_t(std::ceil(235200 + 60.0 / 132.0 * rate - 1e-6)));
        CHECK(r.synth2.back() == Received{b.lastOff, {0x80, 38, 0}});
    }
    SECTION("fade out: the notes are released at the end of the fade") {
        const MidiRender r = renderMidi(
            transitionScore(
                R"({"from": "*", "to": "*", "exit": "next_bar", "fade_out": {"beats": 2, "curve": "equal_power"}})"),
            rate, frames, 4096);
        const int64_t sync = eventFrame(r, MusicEventType::TransitionPerformed);
        // Two beats from the sync frame (which is a little after beat 8's exact position).
        const int64_t fadeEnd = int64_t(std::ceil(double(sync) + 2 * 60.0 / 132.0 * rate - 1e-6));
        CHECK(sync == int64_t(std::ceil(8 * 60.0 / 132.0 * rate - 1e-6)));
        const Held h = replay(r.synth);
        CHECK(h.notes == 0);
        CHECK(h.lastOff == fadeEnd);
        for (const Received& m : r.synth)
            CHECK(m.frame <= fadeEnd);
        bool played67 = false;
        for (const Received& m : r.synth)
            played67 = played67 || (m.bytes[0] == 0x90 && m.bytes[1] == 67);
        CHECK(played67); // beat 9 is inside the fade
    }
}

TEST_CASE("MIDI cue: the same scene renders the same messages at every block size", "[music][midi]") {
    const std::string music = transitionScore(R"({"from": "*", "to": "*", "exit": "next_beat"})");
    const MidiRender a = renderMidi(music, 44100, 44100 * 6, 4096);
    const MidiRender b = renderMidi(music, 44100, 44100 * 6, 0, "/tmp", {1, 7, 64, 1000, 4096, 3});
    const MidiRender c = renderMidi(music, 44100, 44100 * 6, 4096);
    CHECK(a.synth.size() > 8);
    CHECK(a.synth2.size() >= 2);
    CHECK(a.synth == b.synth);
    CHECK(a.synth2 == b.synth2);
    CHECK(a.synth == c.synth);
    CHECK(a.synth2 == c.synth2);
}

TEST_CASE("MIDI cue: intensity curves gate and scale note velocities", "[music][midi]") {
    const std::string music = R"({"tempo_bpm": 120,
      "cues": [{"id": "s", "categories": ["x"], "length_bars": 1, "tail_beats": 0,
                "stems": [{"id": "lead", "instrument": "synth", "change_at": "beat", "intensity_curve": [[0, -144], [0.5, -144], [1, -6.0206]],
                           "midi": {"notes": [{"beat": 0, "note": 60}, {"beat": 1, "note": 61}, {"beat": 2.5, "note": 62, "velocity": 120}]}}]}],
      "initial": {"category": "x", "intensity": 0},
      "script": [{"time_s": 0.25, "intensity": 1}]})";
    const MidiRender r = renderMidi(music, 48000, 48000 * 2, 64);
    // Beat 0 at intensity 0: silent, left out (with its note-off). Beat 1 (0.5 s): 100 at -6.02 dB -> 50.
    // Beat 2.5 reads the curve at its beat (2): 120 -> 60.
    REQUIRE(r.synth.size() >= 4);
    CHECK(r.synth[0] == Received{24000, {0x90, 61, 50}});
    CHECK(r.synth[1] == Received{48000, {0x80, 61, 0}});
    CHECK(r.synth[2] == Received{60000, {0x90, 62, 60}});
    CHECK(r.synth[3] == Received{84000, {0x80, 62, 0}});
}

TEST_CASE("MIDI cue: scene mistakes name the file and the place", "[music][midi]") {
    registerRecorder();
    const std::string dir = segue::test::makeTempDir("midi-scene-errors");
    segue::test::writeBytes(dir + "/bad.mid", std::string("MThd\0\0\0\6\0\1\0\1\xE7\x28", 14));
    auto load = [&](const std::string& cue) {
        const std::string text =
            R"({"segue_scene": 1, "buses": [{"id": "synth", "inserts": [{"type": "gain"}]}],
                                     "music": {"cues": [)" +
            cue + "]}}";
        // The music section's check refuses the scene when it is parsed (all or nothing), with the
        // message parseScore gives.
        auto scene = parseScene(text, dir + "/s.json");
        REQUIRE_FALSE(scene);
        SceneRegistry core; // the core format alone: the section is kept as text, parseScore reads it
        core.registerSection("music");
        auto unchecked = parseScene(text, dir + "/s.json", 0, core);
        REQUIRE(unchecked);
        auto score = parseScore(*unchecked);
        REQUIRE_FALSE(score);
        CHECK(score.error().message == scene.error().message);
        return scene.error().message;
    };
    CHECK(load(R"({"id": "c", "length_bars": 1, "instrument": "synth", "midi": "bad.mid"})") ==
          dir + "/s.json: /music/cues/0/midi: " + dir +
              "/bad.mid: byte 12: SMPTE time division (frames per second and ticks per frame) "
              "is not supported; expected ticks per quarter note");
    CHECK(load(R"({"id": "c", "length_bars": 1, "instrument": "synth", "midi": "missing.mid"})")
              .find("/music/cues/0/midi: ") != std::string::npos);
    CHECK(load(R"({"id": "c", "length_bars": 1, "midi": {"notes": [{"beat": 0, "note": 60}]}})")
              .find("/music/cues/0/instrument: expected the instrument") != std::string::npos);
    CHECK(
        load(
            R"({"id": "c", "length_bars": 1, "instrument": "synht", "midi": {"notes": [{"beat": 0, "note": 60}]}})")
            .find("/music/cues/0/instrument: expected a bus id") != std::string::npos);
    CHECK(
        load(
            R"({"id": "c", "length_bars": 1, "instrument": {"bus": "synth", "insert": 1}, "midi": {"notes": [{"beat": 0, "note": 60}]}})")
            .find("/music/cues/0/instrument/insert: expected the index of an insert of bus \"synth\" (it has "
                  "1), found integer 1") != std::string::npos);
    CHECK(
        load(
            R"({"id": "c", "length_bars": 1, "instrument": "synth", "midi": {"notes": [{"beat": 0, "note": 128}]}})")
            .find("/music/cues/0/midi/notes/0/note") != std::string::npos);
    CHECK(
        load(
            R"({"id": "c", "length_bars": 1, "instrument": "synth", "midi": {"notes": [{"at": "1:0", "note": 60}]}})")
            .find("/music/cues/0/midi/notes/0/at: expected a position \"bar:beat\"") != std::string::npos);
    CHECK(load(R"({"id": "c", "length_bars": 1, "sound": "x", "midi": {"notes": [{"beat": 0, "note": 60}]}})")
              .find("/music/cues/0: expected exactly one of 'sound', 'stems' or 'midi'") !=
          std::string::npos);
    // A key the transposition cannot read is refused where it is written, not ignored.
    CHECK(load(R"({"id": "c", "length_bars": 1, "key": "Cx major", "instrument": "synth",
                   "midi": {"notes": [{"beat": 0, "note": 60}]}})") ==
          dir + "/s.json: /music/cues/0/key: expected a key such as \"A minor\", \"F# major\" or \"Bb\", "
                "found string \"Cx major\"");
    // A reference to nothing: the one style of every section (segue/core/scene/SceneReference.h).
    CHECK(
        load(
            R"({"id": "c", "length_bars": 1, "instrument": "synht", "midi": {"notes": [{"beat": 0, "note": 60}]}})") ==
        dir + "/s.json: /music/cues/0/instrument: expected a bus id (one of synth), found string \"synht\" "
              "(did you mean 'synth'?)");
}

TEST_CASE("MIDI cue: after an hour of loops every note is on its pass's frame", "[music][midi]") {
    registerRecorder();
    const int rate = 44100;
    // 123 bpm, one bar of 4/4: 86048.78 frames, so each pass is anchored at the previous pass's exit
    // frame (86049 frames later by the rounding rule) and nothing may accumulate inside a pass.
    const std::string text = R"({"segue_scene": 1, "sample_rate": 44100,
      "buses": [{"id": "synth", "inserts": [{"type": "gain"}]}],
      "music": {"cues": [{"id": "l", "categories": ["x"], "length_bars": 1, "tail_beats": 0, "loops": 0, "tempo_bpm": 123,
                          "instrument": "synth",
                          "midi": {"notes": [{"beat": 0.37, "note": 60, "length_beats": 0.2}, {"beat": 3.91, "note": 62, "length_beats": 1}]}}],
                "initial": {"category": "x"}}})";
    auto scene = parseScene(text, "/tmp/midi-hour.json");
    REQUIRE(scene);
    auto score = parseScore(*scene);
    REQUIRE(score);
    RecordingMusicOutput output;
    auto engine = MusicEngine::create(std::make_shared<const Score>(std::move(*score)),
                                      MusicEngineConfig{.sampleRate = rate, .seed = 1, .beatEvents = false},
                                      {}, {{"master", BusHandle{1}}, {"synth", BusHandle{2}}}, output);
    REQUIRE(engine);
    const int64_t hour = int64_t(rate) * 3600;
    for (int64_t f = 0; f < hour; f += 4096)
        (*engine)->advance(f + 4096);
    const int64_t pass = int64_t(std::ceil(4 * 60.0L / 123.0L * rate - 1e-6L));
    auto at = [&](long double beat) { return int64_t(std::ceil(beat * 60.0L / 123.0L * rate - 1e-6L)); };
    const int64_t passes = (hour + 4096) / pass;
    REQUIRE(output.midi.size() >= size_t(passes * 4 - 4));
    int64_t checked = 0;
    for (const auto& m : output.midi) {
        CHECK(m.bus == BusHandle{2});
        CHECK(m.insert == 0);
        // The pass of the frame; 62 is cut at its cue's end, which is the next pass's first frame.
        const int64_t k = m.frame / pass;
        const int64_t offset = m.frame - k * pass;
        const int64_t want = m.bytes[1] == 60 ? (m.bytes[0] == 0x90 ? at(0.37L) : at(0.57L))
                                              : (m.bytes[0] == 0x90 ? at(3.91L) : 0);
        if (offset != want)
            FAIL("frame " << m.frame << " pass " << k << " offset " << offset << " expected " << want);
        ++checked;
    }
    CHECK(checked > 5000);
}

TEST_CASE("MIDI cue: a MIDI stinger lands on the next beat and a stop releases it", "[music][midi]") {
    const std::string music = R"({"tempo_bpm": 120,
      "cues": [{"id": "main", "categories": ["x"], "length_bars": 1, "loops": 0, "instrument": "synth",
                "midi": {"notes": [{"beat": 0, "note": 40, "length_beats": 0.5}]}},
               {"id": "st", "length_beats": 1, "instrument": {"bus": "synth2", "insert": 1},
                "midi": {"notes": [{"beat": 0, "note": 80, "length_beats": 0.5, "velocity": 70},
                                   {"beat": 1, "note": 81, "length_beats": 4}]}}],
      "stingers": [{"id": "hit", "cue": "st", "sync": "next_beat", "gain_db": 6.0206}],
      "initial": {"category": "x"},
      "script": [{"time_s": 1.01, "stinger": "hit"}, {"time_s": 3, "stop": true}]})";
    const MidiRender r = renderMidi(music, 48000, 48000 * 5, 512);
    // 120 bpm at 48 kHz: a beat is 24000 frames; 1.01 s -> the next beat is beat 3 (72000). The stinger's
    // +6.02 dB doubles the velocity (70 -> 140, capped at 127; 100 -> 127). The stop at 3 s cuts 81.
    const std::vector<Received> expected{
        {72000, {0x90, 80, 127}}, {84000, {0x80, 80, 0}}, {96000, {0x90, 81, 127}}, {144000, {0x80, 81, 0}}};
    CHECK(r.synth2 == expected);
    // The main cue: one note per bar (96000 frames) until the stop, so at 0 and 96000 only.
    const Held h = replay(r.synth);
    CHECK(h.notes == 0);
    REQUIRE(r.synth.size() == 4);
    CHECK(r.synth[2] == Received{96000, {0x90, 40, 100}});
}
