// The C API's buses (capi/src/CApiBuses.cpp): the game's own buses, routing, sends, mute and solo, insert
// chains written as in a scene file, and their parameters by name; every bad argument with its code and
// message. Levels are exact ratios against a reference render on the same engine.
#include "segue/segue.h"

#include "TestSupport.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using segue::test::makeTempDir;
using segue::test::writeBytes;
using segue::test::writeWav;

namespace {

constexpr int kRate = 48000;

struct Offline {
    segue_engine* engine = nullptr;
    segue_sound tone{};
    Offline() {
        segue_engine_config config = segue_engine_config_default();
        config.output = SEGUE_OUTPUT_OFFLINE;
        config.sample_rate = kRate;
        config.block_frames = 256;
        REQUIRE(segue_engine_create(&config, &engine) == SEGUE_OK);
        // A constant 0.25 (exact in every format), long enough for every render below.
        const std::string dir = makeTempDir("capi-buses");
        writeWav(dir + "/dc.wav", std::vector<float>(size_t(kRate) * 4, 0.25f), 1, kRate);
        REQUIRE(segue_sound_load(engine, (dir + "/dc.wav").c_str(), &tone) == SEGUE_OK);
    }
    ~Offline() { segue_engine_destroy(engine); }
    Offline(const Offline&) = delete;
    Offline& operator=(const Offline&) = delete;

    segue_bus create(const char* name, segue_bus parent = {0}, double gainDb = 0.0) {
        segue_bus_desc desc = segue_bus_desc_default();
        desc.name = name;
        desc.parent = parent;
        desc.gain_db = gainDb;
        segue_bus bus{};
        REQUIRE(segue_bus_create(engine, &desc, &bus) == SEGUE_OK);
        return bus;
    }
    segue_voice play(segue_bus bus) {
        segue_play_params p = segue_play_params_default();
        p.bus = bus;
        segue_voice v{};
        REQUIRE(segue_voice_play(engine, tone, &p, &v) == SEGUE_OK);
        return v;
    }
    // The left channel of the next `frames` frames.
    std::vector<float> render(int64_t frames) {
        std::vector<float> out(size_t(frames) * 2);
        REQUIRE(segue_engine_render(engine, out.data(), frames) == SEGUE_OK);
        std::vector<float> left(static_cast<size_t>(frames));
        for (int64_t i = 0; i < frames; ++i)
            left[size_t(i)] = out[size_t(i) * 2];
        return left;
    }
    int64_t now() {
        int64_t frames = 0;
        REQUIRE(segue_engine_rendered_frames(engine, &frames) == SEGUE_OK);
        return frames;
    }
};

std::string lastError() {
    return segue_last_error();
}

} // namespace

TEST_CASE("C API buses: a bus of the game's own, with gain, parent and mute", "[capi]") {
    Offline o;
    // The level of one voice on the master, after the engine's 5 ms smoothing has settled.
    const segue_voice first = o.play({0});
    const float reference = o.render(4800).back();
    REQUIRE(reference > 0.1f);
    REQUIRE(segue_voice_stop(o.engine, first, -1, 0) == SEGUE_OK);
    o.render(512);

    const segue_bus group = o.create("vehicle", {0}, -6.0);
    const segue_bus child = o.create("engine-loop", group, -6.0);
    o.play(child);
    const float twelveDown = o.render(4800).back();
    CHECK(std::fabs(twelveDown / reference - std::pow(10.0, -12.0 / 20.0)) < 1e-6);

    // Re-parented to the master: only its own -6 dB is left.
    REQUIRE(segue_bus_set_parent(o.engine, child, segue_bus{0}) == SEGUE_ERROR_INVALID_HANDLE);
    segue_bus master{};
    REQUIRE(segue_bus_master(o.engine, &master) == SEGUE_OK);
    REQUIRE(segue_bus_set_parent(o.engine, child, master) == SEGUE_OK);
    const float sixDown = o.render(4800).back();
    CHECK(std::fabs(sixDown / reference - std::pow(10.0, -6.0 / 20.0)) < 1e-6);
    // A cycle: the group under its former child, and the child under the group again.
    REQUIRE(segue_bus_set_parent(o.engine, group, child) == SEGUE_OK);
    CHECK(segue_bus_set_parent(o.engine, child, group) == SEGUE_ERROR_ROUTING_CYCLE);
    CHECK(segue_bus_set_parent(o.engine, master, group) == SEGUE_ERROR_INVALID_ARGUMENT);

    // Mute at an exact frame: silence once the smoothing is over, from that frame on.
    const int64_t at = o.now() + 1000;
    REQUIRE(segue_bus_set_mute(o.engine, child, 1, at) == SEGUE_OK);
    const std::vector<float> muted = o.render(4800);
    CHECK(std::fabs(muted[999] / reference - std::pow(10.0, -6.0 / 20.0)) < 1e-6);
    CHECK(muted.back() == 0.0f);
    CHECK(segue_bus_set_mute(o.engine, child, 2, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_set_mute: expected 0 or 1, found 2");
    REQUIRE(segue_bus_set_mute(o.engine, child, 0, -1) == SEGUE_OK);
    CHECK(std::fabs(o.render(4800).back() / reference - std::pow(10.0, -6.0 / 20.0)) < 1e-6);
}

TEST_CASE("C API buses: solo silences the buses outside the soloed path", "[capi]") {
    Offline o;
    const segue_bus a = o.create("a");
    const segue_bus b = o.create("b");
    o.play(a);
    o.play(b);
    const float both = o.render(4800).back();
    REQUIRE(segue_bus_set_solo(o.engine, a, 1, -1) == SEGUE_OK);
    const float soloed = o.render(4800).back();
    CHECK(std::fabs(soloed / both - 0.5) < 1e-6); // only a's voice is heard
    REQUIRE(segue_bus_set_solo(o.engine, a, 0, -1) == SEGUE_OK);
    CHECK(std::fabs(o.render(4800).back() / both - 1.0) < 1e-6);
}

TEST_CASE("C API buses: sends pre and post fader, replaced and removed", "[capi]") {
    Offline o;
    o.play({0});
    const float reference = o.render(4800).back();
    segue_engine_destroy(o.engine);
    o.engine = nullptr;

    Offline s;
    const segue_bus quiet = s.create("quiet", {0}, -300.0);
    const segue_bus reverb = s.create("reverb-return");
    s.play(quiet);
    // Post-fader: the send follows quiet's -300 dB, so nothing is heard.
    REQUIRE(segue_bus_set_send(s.engine, quiet, reverb, 0.0, SEGUE_SEND_POST_FADER) == SEGUE_OK);
    CHECK(std::fabs(s.render(4800).back()) < 1e-9f);
    // Pre-fader at -6 dB (the same send, replaced): the voice comes back through the return alone.
    REQUIRE(segue_bus_set_send(s.engine, quiet, reverb, -6.0, SEGUE_SEND_PRE_FADER) == SEGUE_OK);
    CHECK(std::fabs(s.render(4800).back() / reference - std::pow(10.0, -6.0 / 20.0)) < 1e-6);
    REQUIRE(segue_bus_remove_send(s.engine, quiet, reverb) == SEGUE_OK);
    CHECK(std::fabs(s.render(4800).back()) < 1e-9f);
    CHECK(segue_bus_remove_send(s.engine, quiet, reverb) == SEGUE_ERROR_NOT_FOUND);
    CHECK(segue_bus_set_send(s.engine, quiet, quiet, 0.0, SEGUE_SEND_POST_FADER) ==
          SEGUE_ERROR_ROUTING_CYCLE);
    REQUIRE(segue_bus_set_send(s.engine, quiet, reverb, 0.0, SEGUE_SEND_POST_FADER) == SEGUE_OK);
    CHECK(segue_bus_set_send(s.engine, reverb, quiet, 0.0, SEGUE_SEND_POST_FADER) ==
          SEGUE_ERROR_ROUTING_CYCLE);
    CHECK(segue_bus_set_send(s.engine, quiet, reverb, 0.0, 7) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() ==
          "segue_bus_set_send: tap: expected SEGUE_SEND_POST_FADER (0) or SEGUE_SEND_PRE_FADER (1), found 7");
    CHECK(segue_bus_set_send(s.engine, quiet, reverb, 30.0, SEGUE_SEND_POST_FADER) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_set_send: gain_db: expected -300..24 dB, found 30");
}

TEST_CASE("C API buses: insert chains from scene-format JSON, parameters by name with their ranges",
          "[capi]") {
    Offline o;
    const segue_bus fx = o.create("fx");
    o.play(fx);
    const float reference = o.render(4800).back();

    REQUIRE(segue_bus_set_inserts(o.engine, fx,
                                  R"({"inserts": [{"type": "gain", "params": {"gain_db": -12}},
                                                  {"type": "filter", "params": {"mode": 0, "cutoff_hz": 18000}}]})") ==
            SEGUE_OK);
    const float inserted = o.render(9600).back();
    // DC through a low-pass is unchanged: only the gain stage's -12 dB remains.
    CHECK(std::fabs(inserted / reference - std::pow(10.0, -12.0 / 20.0)) < 1e-5);

    segue_parameter_info info{};
    info.struct_size = sizeof info;
    REQUIRE(segue_bus_get_parameter_info(o.engine, fx, 0, "gain_db", &info) == SEGUE_OK);
    CHECK(info.min_value == -144.0);
    CHECK(info.max_value == 24.0);
    CHECK(info.default_value == 0.0);
    CHECK(std::string(info.unit) == "dB");

    // By name, at a frame; the gain node smooths the change.
    REQUIRE(segue_bus_set_parameter(o.engine, fx, 0, "gain_db", -6.0, o.now() + 100) == SEGUE_OK);
    CHECK(std::fabs(o.render(9600).back() / reference - std::pow(10.0, -6.0 / 20.0)) < 1e-5);

    CHECK(segue_bus_set_parameter(o.engine, fx, 0, "gain_db", 30.0, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_set_parameter: 'gain_db' of insert 0: expected -144..24 dB, found 30");
    CHECK(segue_bus_set_parameter(o.engine, fx, 0, "gain_db", std::nan(""), -1) ==
          SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_bus_set_parameter(o.engine, fx, 0, "volume", 0.0, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(lastError() ==
          "segue_bus_set_parameter: bus 'fx': insert 0 (gain): no parameter 'volume'; expected one "
          "of gain_db");
    CHECK(segue_bus_set_parameter(o.engine, fx, 2, "gain_db", 0.0, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() ==
          "segue_bus_set_parameter: bus 'fx': insert 2: expected 0..1 (the bus has 2 inserts)");
    CHECK(segue_bus_set_parameter(o.engine, fx, 0, nullptr, 0.0, -1) == SEGUE_ERROR_NULL_POINTER);
    CHECK(segue_bus_set_parameter(o.engine, fx, 0, "gain_db", 0.0, -2) == SEGUE_ERROR_INVALID_ARGUMENT);

    // Bad chains leave the chain as it was, with the pointer of the fault.
    CHECK(segue_bus_set_inserts(o.engine, fx, R"({"inserts": [{"type": "filtr"}]})") ==
          SEGUE_ERROR_SCENE_SCHEMA);
    CHECK(lastError().rfind("segue_bus_set_inserts: inserts_json: /inserts/0/type: unknown node type 'filtr'",
                            0) == 0);
    CHECK(segue_bus_set_inserts(o.engine, fx,
                                R"({"inserts": [{"type": "gain", "params": {"gain_db": 99}}]})") ==
          SEGUE_ERROR_SCENE_SCHEMA);
    CHECK(lastError().rfind("segue_bus_set_inserts: inserts_json: /inserts/0/params/gain_db: expected", 0) ==
          0);
    CHECK(segue_bus_set_inserts(o.engine, fx, R"({"inserts": [)") == SEGUE_ERROR_SCENE_SYNTAX);
    CHECK(segue_bus_set_inserts(o.engine, fx, R"({"chain": []})") == SEGUE_ERROR_SCENE_SCHEMA);
    CHECK(segue_bus_set_inserts(o.engine, fx, nullptr) == SEGUE_ERROR_NULL_POINTER);
    CHECK(std::fabs(o.render(4800).back() / reference - std::pow(10.0, -6.0 / 20.0)) < 1e-5);

    // A Segue plug-in by id, its parameter by name and range, then an empty chain.
    REQUIRE(segue_bus_set_inserts(o.engine, fx,
                                  R"({"inserts": [{"type": "plugin", "id": "org.segue.drive",
                                                   "params": {"drive_db": 6}}]})") == SEGUE_OK);
    REQUIRE(segue_bus_get_parameter_info(o.engine, fx, 0, "drive_db", &info) == SEGUE_OK);
    CHECK(info.min_value == 0.0);
    CHECK(info.max_value == 48.0);
    CHECK(std::string(info.unit) == "dB");
    CHECK(segue_bus_set_parameter(o.engine, fx, 0, "drive_db", 49.0, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_set_parameter: 'drive_db' of insert 0: expected 0..48 dB, found 49");
    REQUIRE(segue_bus_set_parameter(o.engine, fx, 0, "drive_db", 24.0, -1) == SEGUE_OK);
    o.render(4800);
    REQUIRE(segue_bus_set_inserts(o.engine, fx, R"({"inserts": []})") == SEGUE_OK);
    CHECK(std::fabs(o.render(4800).back() / reference - 1.0) < 1e-6);
}

TEST_CASE("C API buses: create and destroy, with every refusal", "[capi]") {
    Offline o;
    segue_bus_desc desc = segue_bus_desc_default();
    segue_bus bus{};
    desc.struct_size = 0;
    CHECK(segue_bus_create(o.engine, &desc, &bus) == SEGUE_ERROR_INVALID_ARGUMENT);
    desc = segue_bus_desc_default();
    CHECK(segue_bus_create(o.engine, &desc, &bus) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_create: desc.name: a bus needs a name");
    desc.name = "fx";
    desc.gain_db = 25.0;
    CHECK(segue_bus_create(o.engine, &desc, &bus) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_create: desc.gain_db: expected -300..24 dB, found 25");
    desc.gain_db = 0.0;
    desc.parent = segue_bus{0xFFFFu};
    CHECK(segue_bus_create(o.engine, &desc, &bus) == SEGUE_ERROR_STALE_HANDLE);
    desc.parent = segue_bus{0};
    REQUIRE(segue_bus_create(o.engine, &desc, &bus) == SEGUE_OK);
    CHECK(segue_bus_create(o.engine, &desc, &bus) == SEGUE_ERROR_INVALID_ARGUMENT); // the name is taken
    CHECK(segue_bus_create(o.engine, nullptr, &bus) == SEGUE_ERROR_NULL_POINTER);

    // A voice on a destroyed bus ends with its reason, and the handle goes stale.
    const segue_voice v = o.play(bus);
    o.render(512);
    REQUIRE(segue_bus_destroy(o.engine, bus) == SEGUE_OK);
    o.render(512);
    segue_event events[32];
    int32_t n = 0;
    REQUIRE(segue_engine_read_events(o.engine, events, 32, &n) == SEGUE_OK);
    const auto ended = std::find_if(events, events + n, [&](const segue_event& e) {
        return e.type == SEGUE_EVENT_VOICE_ENDED && e.voice.id == v.id;
    });
    REQUIRE(ended != events + n);
    CHECK(ended->reason == SEGUE_END_BUS_DESTROYED);
    CHECK(segue_bus_destroy(o.engine, bus) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_bus_set_gain(o.engine, bus, 0.0, -1, -1) == SEGUE_ERROR_STALE_HANDLE);
    CHECK(segue_bus_destroy(o.engine, segue_bus{0}) == SEGUE_ERROR_INVALID_HANDLE);
    segue_bus master{};
    REQUIRE(segue_bus_master(o.engine, &master) == SEGUE_OK);
    CHECK(segue_bus_destroy(o.engine, master) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_destroy: bus " + std::to_string(master.id) +
                             " is the master bus: only buses of segue_bus_create are destroyed here");

    // Every slot of bus_capacity (64, the master's included), then the slots come back.
    std::vector<segue_bus> made;
    for (int i = 0; i < 100; ++i) {
        desc.name = nullptr;
        const std::string name = "b" + std::to_string(i);
        desc.name = name.c_str();
        segue_bus b{};
        if (segue_bus_create(o.engine, &desc, &b) != SEGUE_OK) {
            CHECK(lastError() == "segue_bus_create: all 64 bus slots are in use (the master's, every loaded "
                                 "scene's and the game's own)");
            break;
        }
        made.push_back(b);
    }
    CHECK(made.size() == 63);
    for (const segue_bus b : made)
        REQUIRE(segue_bus_destroy(o.engine, b) == SEGUE_OK);
    desc.name = "again";
    CHECK(segue_bus_create(o.engine, &desc, &bus) == SEGUE_OK);
}

TEST_CASE("C API buses: a scene's buses are its own", "[capi]") {
    Offline o;
    const std::string dir = makeTempDir("capi-scene-bus");
    writeWav(dir + "/dc.wav", std::vector<float>(4800, 0.25f), 1, kRate);
    writeBytes(dir + "/level.json", R"({"segue_scene": 1, "sample_rate": 48000, "channels": 2,
  "sounds": [{"id": "dc", "file": "dc.wav"}], "buses": [{"id": "music"}]})");
    segue_scene scene{};
    REQUIRE(segue_scene_load(o.engine, (dir + "/level.json").c_str(), &scene) == SEGUE_OK);
    segue_bus music{};
    REQUIRE(segue_scene_bus_find(o.engine, scene, "music", &music) == SEGUE_OK);
    CHECK(segue_bus_destroy(o.engine, music) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(lastError() == "segue_bus_destroy: bus " + std::to_string(music.id) + " is a bus of scene " +
                             std::to_string(scene.id) +
                             " (unload the scene): only buses of segue_bus_create are destroyed here");
    // Its mix is the game's to set, though.
    CHECK(segue_bus_set_inserts(o.engine, music, R"({"inserts": [{"type": "gain"}]})") == SEGUE_OK);
    CHECK(segue_bus_set_mute(o.engine, music, 1, -1) == SEGUE_OK);
}

TEST_CASE("C API send levels: a frame-exact ramp, and a send that does not exist", "[capi]") {
    Offline o;
    segue_bus fx = o.create("fx");
    segue_bus dry = o.create("dry", {0}, -300.0); // only the pre-fader send is heard
    REQUIRE(segue_bus_set_send(o.engine, dry, fx, 0.0, SEGUE_SEND_PRE_FADER) == SEGUE_OK);
    o.play(dry);
    const std::vector<float> before = o.render(2048);
    const double full = before[2047];
    REQUIRE(full > 0.1);
    // To -20 dB over 1,000 frames from frame 3,000: linear in amplitude per sample.
    REQUIRE(segue_bus_set_send_gain(o.engine, dry, fx, -20.0, 3000, 1000) == SEGUE_OK);
    const std::vector<float> out = o.render(4096); // frames 2,048 .. 6,144
    const auto at = [&](int64_t frame) { return double(out[size_t(frame - 2048)]) / full; };
    CHECK(at(3000) == Approx(1.0).margin(1e-6));
    CHECK(at(3500) == Approx(1.0 + (0.1 - 1.0) * 0.5).margin(1e-6));
    CHECK(at(4000) == Approx(0.1).margin(1e-6));
    CHECK(at(6000) == Approx(0.1).margin(1e-6));

    segue_bus other = o.create("other");
    CHECK(segue_bus_set_send_gain(o.engine, dry, other, -6.0, -1, -1) == SEGUE_ERROR_NOT_FOUND);
    CHECK(std::string(segue_last_error()) == "segue_bus_set_send_gain: bus " + std::to_string(dry.id) +
                                                 " has no send to bus " + std::to_string(other.id));
    CHECK(segue_bus_set_send_gain(o.engine, dry, fx, 30.0, -1, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_bus_set_send_gain(o.engine, dry, fx, -6.0, -2, -1) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_bus_set_send_gain(o.engine, dry, segue_bus{0}, -6.0, -1, -1) == SEGUE_ERROR_INVALID_HANDLE);
}

TEST_CASE("C API ducking rules: a voice on the dialogue bus ducks the music on its frame, and every refusal",
          "[capi]") {
    Offline o;
    segue_bus music = o.create("music");
    segue_bus dialogue = o.create("dialogue", {0}, -300.0); // its own signal is not heard
    o.play(music);
    segue_duck_rule rule = segue_duck_rule_default();
    CHECK(rule.depth_db == -12.0);
    CHECK(rule.trigger == SEGUE_DUCK_ON_VOICES);
    rule.target = music;
    rule.source = dialogue;
    rule.attack_frames = 0; // at once: the duck is -12 dB from the voice's first frame
    rule.release_frames = 0;
    segue_duck_rule_handle handle{};
    REQUIRE(segue_duck_rule_add(o.engine, &rule, &handle) == SEGUE_OK);
    CHECK(handle.id != 0);
    const std::vector<float> before = o.render(2048);
    const double full = before[2047];
    REQUIRE(full > 0.1);
    segue_play_params p = segue_play_params_default();
    p.bus = dialogue;
    p.start_frame = 3000;
    segue_voice line{};
    REQUIRE(segue_voice_play(o.engine, o.tone, &p, &line) == SEGUE_OK);
    const std::vector<float> out = o.render(2048); // frames 2,048 .. 4,096
    CHECK(double(out[2999 - 2048]) / full == Approx(1.0).margin(1e-6));
    CHECK(double(out[3000 - 2048]) / full == Approx(std::pow(10.0, -12.0 / 20.0)).margin(1e-6));

    segue_duck_rule bad = rule;
    bad.struct_size = 0;
    CHECK(segue_duck_rule_add(o.engine, &bad, &handle) == SEGUE_ERROR_INVALID_ARGUMENT);
    bad = rule;
    bad.trigger = 7;
    CHECK(segue_duck_rule_add(o.engine, &bad, &handle) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(std::string(segue_last_error()) ==
          "segue_duck_rule_add: rule.trigger: expected SEGUE_DUCK_ON_VOICES (0) or "
          "SEGUE_DUCK_ON_LEVEL (1), found 7");
    bad = rule;
    bad.depth_db = -200.0;
    CHECK(segue_duck_rule_add(o.engine, &bad, &handle) == SEGUE_ERROR_INVALID_ARGUMENT);
    bad = rule;
    bad.source = music;
    CHECK(segue_duck_rule_add(o.engine, &bad, &handle) == SEGUE_ERROR_INVALID_ARGUMENT);
    bad = rule;
    bad.attack_frames = -1;
    CHECK(segue_duck_rule_add(o.engine, &bad, &handle) == SEGUE_ERROR_INVALID_ARGUMENT);
    CHECK(segue_duck_rule_add(o.engine, nullptr, &handle) == SEGUE_ERROR_NULL_POINTER);
    REQUIRE(segue_duck_rule_remove(o.engine, handle) == SEGUE_OK);
    CHECK(segue_duck_rule_remove(o.engine, handle) == SEGUE_ERROR_NOT_FOUND);
    REQUIRE(segue_bus_destroy(o.engine, dialogue) == SEGUE_OK);
    CHECK(segue_duck_rule_add(o.engine, &rule, &handle) == SEGUE_ERROR_STALE_HANDLE);
}
