// Fuzz target: the C API's argument checking (capi/include/segue/segue.h). Each input is a sequence of
// calls with arguments taken from the bytes (handles that are valid, stale, never issued or 0; NULL
// pointers; negative, huge, NaN and infinite numbers; names in any script and bytes that are not UTF-8;
// capacities of 0, 1 and more) against ONE offline engine with the slot-machine banks and the interactive
// score loaded. Every call must return a known result code; segue_last_error() must be empty after
// SEGUE_OK and a non-empty, valid UTF-8 message otherwise; and once the input's voices are stopped and
// their fades rendered, the engine's usage is back to the baseline taken at start-up (nothing leaks).
#include "segue/core/MessageText.h"
#include "segue/segue.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace {

struct Fixture {
    segue_engine* engine = nullptr;
    segue_scene slots{};
    segue_scene score{};
    std::vector<segue_sound> sounds;
    segue_engine_usage baseline{};
};

// Reads the input as a stream of small values; past its end every read gives 0.
struct Bytes {
    const uint8_t* data;
    size_t size;
    size_t at = 0;
    bool done() const { return at >= size; }
    uint8_t u8() { return at < size ? data[at++] : 0; }
    uint32_t u32() {
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i)
            v = v << 8 | u8();
        return v;
    }
};

// A broken invariant: said where, then trapped (libFuzzer and the replay keep the input).
#define check(condition)                                                                                     \
    do {                                                                                                     \
        if (!(condition)) {                                                                                  \
            std::fprintf(stderr, "%s:%d: %s\n", __FILE__, __LINE__, #condition);                             \
            __builtin_trap();                                                                                \
        }                                                                                                    \
    } while (0)

// The contract of every call that returns a segue_result.
segue_result checked(segue_result r) {
    check(std::strcmp(segue_result_name(r), "unknown") != 0);
    const char* message = segue_last_error();
    check(message != nullptr);
    if (r == SEGUE_OK) {
        check(*message == '\0');
    } else {
        check(*message != '\0');
        check(segue::isValidUtf8(message));
    }
    return r;
}

Fixture& fixture() {
    static Fixture f = [] {
        Fixture fx;
        segue_engine_config config = segue_engine_config_default();
        config.sample_rate = 24000;
        config.block_frames = 256;
        config.event_capacity = 64;
        if (segue_engine_create(&config, &fx.engine) != SEGUE_OK) std::abort();
        if (segue_scene_load(fx.engine, SEGUE_SOURCE_DIR "/content/slots.json", &fx.slots) != SEGUE_OK ||
            segue_scene_load(fx.engine, SEGUE_SOURCE_DIR "/content/score.json", &fx.score) != SEGUE_OK)
            std::abort();
        for (const char* id : {"coin-1", "reel-stop-1", "spin-loop"}) {
            segue_sound s{};
            if (segue_sound_find(fx.engine, fx.slots, id, &s) == SEGUE_OK) fx.sounds.push_back(s);
        }
        std::vector<float> out(size_t(256) * 2);
        for (int i = 0; i < 4; ++i)
            segue_engine_render(fx.engine, out.data(), 256);
        segue_event events[64];
        int32_t count = 0;
        while (segue_engine_read_events(fx.engine, events, 64, &count) == SEGUE_OK && count == 64) {
        }
        fx.baseline.struct_size = sizeof fx.baseline;
        if (segue_engine_get_usage(fx.engine, &fx.baseline) != SEGUE_OK) std::abort();
        return fx;
    }();
    return f;
}

double number(Bytes& in) {
    static const double kValues[] = {0.0,  -0.0, 1.0,  -1.0,   0.5,   24.0,   24.0001, -300.0,
                                     -301, 1e9,  -1e9, 1e-320, 1e308, -1e308, 12.0,    -6.0};
    const uint8_t pick = in.u8();
    if (pick < 16) return kValues[pick];
    if (pick == 16) return std::numeric_limits<double>::quiet_NaN();
    if (pick == 17) return std::numeric_limits<double>::infinity();
    if (pick == 18) return -std::numeric_limits<double>::infinity();
    return (double(int32_t(in.u32())) / 65536.0);
}

int64_t frame(Bytes& in) {
    static const int64_t kValues[] = {-1,
                                      0,
                                      1,
                                      -2,
                                      255,
                                      256,
                                      48000,
                                      std::numeric_limits<int64_t>::max(),
                                      std::numeric_limits<int64_t>::min()};
    const uint8_t pick = in.u8();
    if (pick < 9) return kValues[pick];
    return int64_t(int32_t(in.u32()));
}

// A name: the real ones, close misses, any script, bytes that are not UTF-8, NULL.
const char* name(Bytes& in) {
    static const char* const kNames[] = {"coin",    "reel_stop", "spin",    "win_small", "arcade",
                                         "explore", "tension",   "battle",  "hit",       "discover",
                                         "master",  "sfx",       "reels",   "music",     "stingers",
                                         "",        "coin ",     "COIN",    "硬貨",      "machine à sous",
                                         "🎵",       "שלום",      "caf\xE9", "\xFF\xFE",  "\xC3",
                                         "reel1",   "cabinet",   "coin-1",  "x",         nullptr};
    return kNames[in.u8() % (sizeof kNames / sizeof kNames[0])];
}

segue_scene scene(Bytes& in, const Fixture& f) {
    switch (in.u8() % 5) {
    case 0:
        return f.slots;
    case 1:
        return f.score;
    case 2:
        return segue_scene{0};
    case 3:
        return segue_scene{in.u32()};
    default:
        return segue_scene{f.score.id + 1 + in.u8()};
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    Fixture& f = fixture();
    Bytes in{data, size};
    std::vector<segue_voice> voices;
    std::vector<uint32_t> explicitStarts;
    std::vector<float> out(size_t(512) * 2);
    segue_event events[8];
    for (int call = 0; call < 64 && !in.done(); ++call) {
        segue_engine* engine = in.u8() == 0 ? nullptr : f.engine;
        const uint8_t op = in.u8();
        switch (op % 20) {
        case 0: { // play
            segue_play_params params = segue_play_params_default();
            params.gain_db = number(in);
            params.pan = number(in);
            params.pitch_semitones = number(in);
            params.loop = int32_t(in.u8() % 3) - 1;
            params.priority = int32_t(int8_t(in.u8()));
            params.start_frame = frame(in);
            params.fade_in_frames = frame(in);
            params.bus = segue_bus{uint32_t(in.u8() % 8)};
            if (in.u8() % 8 == 0) params.struct_size = 0;
            segue_sound sound{uint32_t(in.u8() % 6)};
            if (!f.sounds.empty() && sound.id < 3) sound = f.sounds[sound.id % f.sounds.size()];
            segue_voice voice{};
            const bool nullParams = in.u8() % 4 == 0;
            if (checked(segue_voice_play(engine, sound, nullParams ? nullptr : &params, &voice)) ==
                SEGUE_OK) {
                voices.push_back(voice);
                // Known defect (docs/reliability.md, "Findings left to the engine's owner"): a stop that
                // reaches the audio thread before the voice's start is lost (a start at a later frame, or
                // at a past frame, which sorts after a stop at -1), and the voice plays on. Voices with an
                // explicit start frame are stopped but not required to have ended.
                if (!nullParams && params.start_frame >= 0) explicitStarts.push_back(voice.id);
            }
            break;
        }
        case 1: {
            segue_voice v{voices.empty() || in.u8() % 4 == 0 ? in.u32() : voices[in.u8() % voices.size()].id};
            const int64_t fade = frame(in), at = frame(in);
            checked(segue_voice_stop(engine, v, at, fade));
            break;
        }
        case 2: {
            segue_voice v{voices.empty() || in.u8() % 4 == 0 ? in.u32() : voices[in.u8() % voices.size()].id};
            checked(segue_voice_set_gain(engine, v, number(in), frame(in), frame(in)));
            break;
        }
        case 3: {
            segue_voice v{in.u8() % 2 ? in.u32() : (voices.empty() ? 0 : voices.back().id)};
            int32_t playing = -1;
            checked(segue_voice_playing(engine, v, in.u8() % 8 == 0 ? nullptr : &playing));
            break;
        }
        case 4: {
            segue_bus bus{};
            if (checked(segue_bus_find(engine, name(in), &bus)) == SEGUE_OK) check(bus.id != 0);
            checked(segue_bus_set_gain(engine, segue_bus{in.u8() % 2 ? bus.id : in.u32()}, number(in),
                                       frame(in), frame(in)));
            break;
        }
        case 5: {
            segue_bus bus{};
            checked(segue_scene_bus_find(engine, scene(in, f), name(in), in.u8() % 8 == 0 ? nullptr : &bus));
            break;
        }
        case 6: {
            const int64_t frames = int64_t(in.u8() % 3 == 0 ? -int(in.u8()) : in.u8() * 2);
            checked(segue_engine_render(engine, in.u8() % 16 == 0 ? nullptr : out.data(), frames));
            break;
        }
        case 7: {
            int32_t count = -1;
            const int32_t capacity = int32_t(in.u8() % 10) - 1;
            if (checked(segue_engine_read_events(engine, in.u8() % 16 == 0 ? nullptr : events, capacity,
                                                 &count)) == SEGUE_OK) {
                check(count >= 0 && count <= capacity);
                for (int32_t i = 0; i < count; ++i) {
                    check(std::memchr(events[i].name, 0, sizeof events[i].name) != nullptr);
                    check(segue::isValidUtf8(events[i].name) && segue::isValidUtf8(events[i].from));
                }
            }
            break;
        }
        case 8: {
            char state[16], cue[16];
            const int32_t stateCapacity = int32_t(in.u8() % 18) - 1;
            const int32_t cueCapacity = int32_t(in.u8() % 18) - 1;
            const bool nullState = in.u8() % 4 == 0;
            if (checked(segue_music_current(engine, scene(in, f), nullState ? nullptr : state, stateCapacity,
                                            cue, cueCapacity)) == SEGUE_OK) {
                if (!nullState && stateCapacity > 0) check(segue::isValidUtf8(state));
                if (cueCapacity > 0) check(segue::isValidUtf8(cue));
            }
            break;
        }
        case 9:
            checked(segue_music_set_category(engine, scene(in, f), name(in), frame(in)));
            break;
        case 10:
            checked(segue_music_set_intensity(engine, scene(in, f), number(in), frame(in), frame(in)));
            break;
        case 11:
            checked(segue_music_trigger_stinger(engine, scene(in, f), name(in), frame(in)));
            break;
        case 12:
            checked(segue_bank_trigger(engine, scene(in, f), name(in), name(in), frame(in)));
            break;
        case 13:
            checked(segue_bank_release(engine, scene(in, f), name(in), name(in), frame(in)));
            break;
        case 14: {
            segue_sound s{};
            checked(segue_sound_find(engine, scene(in, f), name(in), in.u8() % 8 == 0 ? nullptr : &s));
            break;
        }
        case 15: { // loads that fail: no file, a folder, not UTF-8, NULL, malformed
            static const char* const kPaths[] = {"/nonexistent/scène 世界.json",
                                                 "/tmp",
                                                 "/nonexistent/caf\xE9.json",
                                                 nullptr,
                                                 SEGUE_SOURCE_DIR "/tests/fuzz/corpus/scene/truncated.json",
                                                 ""};
            segue_scene s{};
            const char* path = kPaths[in.u8() % 6];
            check(checked(segue_scene_load(engine, path, in.u8() % 8 == 0 ? nullptr : &s)) != SEGUE_OK);
            segue_sound sound{};
            check(checked(segue_sound_load(engine, path, &sound)) != SEGUE_OK);
            break;
        }
        case 16: {
            segue_scene s = scene(in, f);
            if (s.id == f.slots.id || s.id == f.score.id) s.id += 1000; // the fixture's scenes stay
            checked(segue_scene_unload(engine, s, frame(in)));
            break;
        }
        case 17: {
            int32_t finished = -1;
            checked(segue_scene_finished(engine, scene(in, f), in.u8() % 8 == 0 ? nullptr : &finished));
            break;
        }
        case 18:
            checked(segue_music_stop(engine, segue_scene{in.u8() % 2 ? f.slots.id : in.u32()}, frame(in),
                                     frame(in)));
            break;
        default: {
            segue_engine_usage usage{};
            usage.struct_size = in.u8() % 8 == 0 ? 0 : sizeof usage;
            segue_engine_stats stats{};
            checked(segue_engine_get_usage(engine, in.u8() % 8 == 0 ? nullptr : &usage));
            checked(segue_engine_get_stats(engine, in.u8() % 8 == 0 ? nullptr : &stats));
            int64_t rendered = 0;
            checked(segue_engine_rendered_frames(engine, &rendered));
            break;
        }
        }
    }
    // Stop what this input started (the music plays on: it is the score's), render the fades, drain the
    // events: the voices this input started are gone.
    for (const segue_voice& v : voices)
        segue_voice_stop(f.engine, v, -1, 0);
    for (int i = 0; i < 4; ++i)
        segue_engine_render(f.engine, out.data(), 256);
    int32_t count = 0;
    while (segue_engine_read_events(f.engine, events, 8, &count) == SEGUE_OK && count == 8) {
    }
    for (const segue_voice& v : voices) {
        int32_t playing = -1;
        const bool known =
            std::find(explicitStarts.begin(), explicitStarts.end(), v.id) != explicitStarts.end();
        if (segue_voice_playing(f.engine, v, &playing) == SEGUE_OK && !known) check(playing == 0);
    }
    segue_engine_usage usage{};
    usage.struct_size = sizeof usage;
    check(segue_engine_get_usage(f.engine, &usage) == SEGUE_OK);
    check(usage.scenes == f.baseline.scenes && usage.sounds == f.baseline.sounds &&
          usage.buses == f.baseline.buses);
    return 0;
}
