// org.segue.sampler: a polyphonic sampler with key and velocity zones read from audio files.
//
// Zones come from the plug-in's state. The ABI passes no strings to a plug-in, so the zone map travels as
// the extra bytes of the helper layer's state (segue.state/1, see segue_plugin/cpp/Plugin.h: "SGST", format
// 1, the id, the parameter values, then the extra bytes): UTF-8 JSON,
//
//   {"base_dir": "/abs/folder",                         optional: where relative "file"s are; else the
//                                                       current directory
//    "zones": [{"file": "piano-c4.wav",                 WAV/AIFF/FLAC, mono or stereo
//    (segue::decodeAudioFile)
//               "root_key": 60,                         the key at which it plays at its own pitch
//               "lo_key": 0, "hi_key": 127,             key range (inclusive), default all
//               "lo_vel": 1, "hi_vel": 127,             velocity range (inclusive), default all
//               "loop_start": 1000, "loop_end": 41000,  frames of the file, end exclusive: loops between
//                                                       them while the voice sounds (no loop without them)
//               "gain_db": 0, "tune_cents": 0}]}        optional
//
// segue::builtin::samplerState(json) builds such bytes (with no parameter values) for scenes ("state":
// base64 of them) and tests. The files are decoded when the state is loaded ([main]), never in process();
// a bad file or field makes the load fail with a message (through segue.log/1) that names the JSON
// pointer and the file, and the zones that played before stay. Without zones (the default state) the
// sampler plays a built-in tone: a looped A4 (440 Hz) of a few harmonics, so it always sounds.
//
// A note plays the first zone whose key and velocity ranges hold it, at 2^((key - root_key)/12 +
// tune_cents/1200) times the file's own rate (cubic interpolation), with a linear attack (attack_s) and an
// exponential release (release_s to -80 dB). 32 voices; when all sound the quietest released one is stolen,
// else the oldest (sdk::VoiceAllocator).
//
// Threads: a loaded zone set reaches the audio thread through one atomic pointer (m_pending); the audio
// thread swaps it in at its next call (silencing the voices, which point into the old set) and hands the
// old set back through m_retired, which [main] deletes at its next load, activate or destruction.
#include "common/Builtin.h"
#include "segue/core/AudioFile.h"
#include "segue_plugin/cpp/Voices.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace segue::builtin {

namespace {

using sdk::AudioBlock;
using sdk::MidiMessage;

enum : uint32_t { kAttackS, kReleaseS, kGainDb, kVelocityToAmp };

const char* const kFeatures[] = {SEGUE_FEATURE_SAMPLER, SEGUE_FEATURE_STEREO, nullptr};
constexpr int kVoices = 32;

struct Zone {
    int loKey = 0, hiKey = 127, loVel = 1, hiVel = 127, rootKey = 60;
    double gain = 1.0, tuneCents = 0.0;
    double sampleRate = 48000.0;
    int64_t frames = 0;
    bool loop = false;
    int64_t loopStart = 0, loopEnd = 0;
    std::vector<float> left, right; // right empty: mono

    // [audio] Sample `i` of a channel, following the loop once past its end; 0 outside the file.
    float at(const std::vector<float>& channel, int64_t i) const noexcept {
        if (loop && i >= loopEnd) i = loopStart + (i - loopStart) % (loopEnd - loopStart);
        return (i < 0 || i >= frames) ? 0.0f : channel[size_t(i)];
    }
};

struct ZoneSet {
    std::vector<Zone> zones;
    const Zone* find(int key, int velocity) const noexcept {
        for (const Zone& z : zones)
            if (key >= z.loKey && key <= z.hiKey && velocity >= z.loVel && velocity <= z.hiVel) return &z;
        return nullptr;
    }
};

// The zone of the default state: one second of A4 at 44 kHz (100 frames a cycle), looped over whole cycles.
std::unique_ptr<ZoneSet> builtinZones() {
    auto set = std::make_unique<ZoneSet>();
    Zone z;
    z.rootKey = 69, z.sampleRate = 44000.0, z.frames = 44000;
    z.loop = true, z.loopStart = 4400, z.loopEnd = 44000;
    z.left.resize(size_t(z.frames));
    for (int64_t i = 0; i < z.frames; ++i) {
        const double phase = 2.0 * std::numbers::pi * double(i % 100) / 100.0;
        z.left[size_t(i)] =
            float(0.4 * std::sin(phase) + 0.15 * std::sin(2.0 * phase) + 0.08 * std::sin(3.0 * phase));
    }
    set->zones.push_back(std::move(z));
    return set;
}

struct SamplerShared {
    const ZoneSet* zones = nullptr; // audio thread
    double sampleRate = 48000.0;
    double attackStep = 1.0, releaseCoefficient = 0.0, velocityToAmp = 1.0;
};

struct Voice {
    const SamplerShared* shared = nullptr;
    const Zone* zone = nullptr;
    double position = 0.0, step = 1.0, amp = 0.0, level_ = 0.0, velocityGain = 1.0;
    bool releasing = false;

    void start(int note, int velocity, int) noexcept {
        zone = shared->zones ? shared->zones->find(note, velocity) : nullptr;
        if (!zone) return;
        position = 0.0;
        step = zone->sampleRate / shared->sampleRate *
               std::exp2((note - zone->rootKey) / 12.0 + zone->tuneCents / 1200.0);
        const double v = velocity / 127.0;
        velocityGain = (1.0 - shared->velocityToAmp + shared->velocityToAmp * v) * zone->gain;
        amp = 0.0, releasing = false;
        level_ = 1e-3; // sounding from now on, even before the attack has risen
    }
    void release() noexcept { releasing = true; }
    void kill() noexcept { zone = nullptr, level_ = 0.0, amp = 0.0; }
    bool active() const noexcept { return zone != nullptr; }
    float level() const noexcept { return float(level_); }

    // [audio] Adds `frames` frames to left/right; ends the voice at the end of an unlooped file or of the
    // release.
    void render(float* left, float* right, uint32_t frames) noexcept {
        const Zone& z = *zone;
        const bool stereo = !z.right.empty();
        for (uint32_t i = 0; i < frames; ++i) {
            if (releasing) {
                amp *= shared->releaseCoefficient;
                if (amp < 1e-4) return kill();
            } else if (amp < 1.0) {
                amp = std::min(1.0, amp + shared->attackStep);
            }
            const int64_t n = int64_t(position);
            if (!z.loop && n >= z.frames) return kill();
            const double t = position - double(n);
            const double g = amp * velocityGain;
            const double l = interpolate(z, z.left, n, t);
            left[i] += float(g * l);
            right[i] += float(g * (stereo ? interpolate(z, z.right, n, t) : l));
            position += step;
            if (z.loop && position >= double(z.loopEnd)) position -= double(z.loopEnd - z.loopStart);
        }
        level_ = std::max(amp * velocityGain, 1e-6);
    }
    static double interpolate(const Zone& z, const std::vector<float>& c, int64_t n, double t) noexcept {
        const double y1 = z.at(c, n);
        if (t == 0.0) return y1;
        const double y0 = z.at(c, n - 1), y2 = z.at(c, n + 1), y3 = z.at(c, n + 2);
        const double c1 = 0.5 * (y2 - y0);
        const double c2 = y0 - 2.5 * y1 + 2.0 * y2 - 0.5 * y3;
        const double c3 = 0.5 * (y3 - y0) + 1.5 * (y1 - y2);
        return ((c3 * t + c2) * t + c1) * t + y1;
    }
};

// [main] Reads the zone map; the error names the JSON pointer (and the file).
Result<std::unique_ptr<ZoneSet>> parseZones(const nlohmann::json& root) {
    auto bad = [](const std::string& where, const std::string& what) {
        return makeError(ErrorCode::InvalidArgument, "sampler state " + where + ": " + what);
    };
    if (!root.is_object()) return bad("/", "expected an object");
    std::filesystem::path base;
    if (auto b = root.find("base_dir"); b != root.end()) {
        if (!b->is_string()) return bad("/base_dir", "expected a folder (string)");
        base = b->get<std::string>();
    }
    auto zonesIt = root.find("zones");
    if (zonesIt == root.end() || (zonesIt->is_array() && zonesIt->empty())) return builtinZones();
    if (!zonesIt->is_array()) return bad("/zones", "expected an array of zones");
    auto set = std::make_unique<ZoneSet>();
    for (size_t i = 0; i < zonesIt->size(); ++i) {
        const nlohmann::json& j = (*zonesIt)[i];
        const std::string where = "/zones/" + std::to_string(i);
        if (!j.is_object()) return bad(where, "expected an object");
        Zone z;
        auto integer = [&](const char* key, int& out, int lo, int hi) -> Result<void> {
            auto v = j.find(key);
            if (v == j.end()) return {};
            if (!v->is_number_integer() || v->get<int64_t>() < lo || v->get<int64_t>() > hi)
                return bad(where + "/" + key, "expected an integer " + std::to_string(lo) + ".." +
                                                  std::to_string(hi) + ", found " + v->dump());
            out = int(v->get<int64_t>());
            return {};
        };
        for (auto [key, out, lo, hi] :
             {std::tuple{"root_key", &z.rootKey, 0, 127}, std::tuple{"lo_key", &z.loKey, 0, 127},
              std::tuple{"hi_key", &z.hiKey, 0, 127}, std::tuple{"lo_vel", &z.loVel, 1, 127},
              std::tuple{"hi_vel", &z.hiVel, 1, 127}})
            if (Result<void> r = integer(key, *out, lo, hi); !r) return r.error();
        if (z.loKey > z.hiKey) return bad(where + "/hi_key", "expected hi_key >= lo_key");
        if (z.loVel > z.hiVel) return bad(where + "/hi_vel", "expected hi_vel >= lo_vel");
        for (auto [key, out, lo, hi] : {std::tuple{"gain_db", &z.gain, -96.0, 24.0},
                                        std::tuple{"tune_cents", &z.tuneCents, -2400.0, 2400.0}}) {
            auto v = j.find(key);
            if (v == j.end()) continue;
            if (!v->is_number() || !(v->get<double>() >= lo && v->get<double>() <= hi))
                return bad(where + "/" + key, "expected a number " + std::to_string(int(lo)) + ".." +
                                                  std::to_string(int(hi)) + ", found " + v->dump());
            *out = v->get<double>();
        }
        if (j.contains("gain_db")) z.gain = dbToGain(z.gain);
        auto file = j.find("file");
        if (file == j.end() || !file->is_string() || file->get<std::string>().empty())
            return bad(where + "/file", "expected the path of an audio file (string)");
        std::filesystem::path path = file->get<std::string>();
        if (path.is_relative() && !base.empty()) path = base / path;
        Result<DecodedAudio> audio = decodeAudioFile(path.string());
        if (!audio) return bad(where + "/file", "'" + path.string() + "': " + audio.error().message);
        z.sampleRate = audio->info.sampleRate;
        z.frames = audio->info.frames;
        const int channels = audio->info.channels;
        if (z.frames < 1) return bad(where + "/file", "'" + path.string() + "' has no audio");
        z.left.resize(size_t(z.frames));
        if (channels > 1) z.right.resize(size_t(z.frames));
        for (int64_t f = 0; f < z.frames; ++f) {
            z.left[size_t(f)] = audio->samples[size_t(f * channels)];
            if (channels > 1) z.right[size_t(f)] = audio->samples[size_t(f * channels + 1)];
        }
        const bool hasStart = j.contains("loop_start"), hasEnd = j.contains("loop_end");
        if (hasStart != hasEnd)
            return bad(where + (hasEnd ? "/loop_start" : "/loop_end"),
                       "expected both loop_start and loop_end");
        if (hasEnd) {
            const nlohmann::json &s = j["loop_start"], &e = j["loop_end"];
            if (!s.is_number_integer() || !e.is_number_integer() || s.get<int64_t>() < 0 ||
                e.get<int64_t>() <= s.get<int64_t>() || e.get<int64_t>() > z.frames)
                return bad(where + "/loop_end",
                           "expected frames 0 <= loop_start < loop_end <= " + std::to_string(z.frames) +
                               " (the file's length), found " + s.dump() + ", " + e.dump());
            z.loop = true, z.loopStart = s.get<int64_t>(), z.loopEnd = e.get<int64_t>();
        }
        set->zones.push_back(std::move(z));
    }
    return set;
}

class SamplerPlugin final : public sdk::Plugin {
public:
    static const segue_plugin_descriptor descriptor;

    explicit SamplerPlugin(const segue_host* host) : Plugin(host, &descriptor) {
        addParam(sdk::numberParam(kAttackS, "attack_s", "s", 0.0, 5.0, 0.002));
        addParam(sdk::numberParam(kReleaseS, "release_s", "s", 0.001, 10.0, 0.3));
        addParam(sdk::numberParam(kGainDb, "gain_db", "dB", -48.0, 12.0, 0.0));
        addParam(sdk::numberParam(kVelocityToAmp, "velocity_to_amp", "", 0.0, 1.0, 1.0));
        setAudioPorts(0, 2, false);
        m_current = builtinZones().release();
        m_shared.zones = m_current;
        for (int i = 0; i < kVoices; ++i)
            m_voices.voice(i).shared = &m_shared;
    }
    ~SamplerPlugin() override {
        delete m_current;
        delete m_pending.exchange(nullptr);
        delete m_retired.exchange(nullptr);
    }

private:
    bool activate(double sampleRate, uint32_t, uint32_t) override {
        // Not processing: adopt a set loaded while inactive, free the one handed back.
        delete m_retired.exchange(nullptr);
        if (ZoneSet* p = m_pending.exchange(nullptr)) {
            delete m_current;
            m_current = p;
        }
        m_shared.zones = m_current;
        m_shared.sampleRate = sampleRate;
        m_gain.setLength(sampleRate, 0.010);
        m_active.store(true, std::memory_order_release);
        return true;
    }
    void deactivate() override { m_active.store(false, std::memory_order_release); }
    void reset() noexcept override {
        m_voices.reset();
        m_gain.snap();
    }
    void paramChanged(uint32_t id, double value) noexcept override {
        const double rate = m_shared.sampleRate = sampleRate();
        switch (id) {
        case kAttackS:
            m_shared.attackStep = value <= 0.0 ? 1.0 : 1.0 / (value * rate);
            break;
        case kReleaseS:
            m_shared.releaseCoefficient = std::exp(std::log(1e-4) / (value * rate));
            break;
        case kGainDb:
            m_gain.setTarget(dbToGain(value));
            break;
        case kVelocityToAmp:
            m_shared.velocityToAmp = value;
            break;
        default:
            break;
        }
    }

    // [main] The zone map (canonical JSON, "" for the default) and its loading.
    void saveExtra(std::string& out) const override { out = m_configText; }
    bool loadExtra(const std::string& in) override {
        std::unique_ptr<ZoneSet> set;
        std::string canonical;
        if (in.empty()) {
            set = builtinZones();
        } else {
            const nlohmann::json root = nlohmann::json::parse(in, nullptr, false);
            if (root.is_discarded()) {
                log(SEGUE_LOG_ERROR, "sampler state: the zone map is not valid JSON");
                return false;
            }
            Result<std::unique_ptr<ZoneSet>> parsed = parseZones(root);
            if (!parsed) {
                log(SEGUE_LOG_ERROR, parsed.error().message.c_str());
                return false;
            }
            set = std::move(*parsed);
            canonical = root.dump();
        }
        delete m_retired.exchange(nullptr);
        if (m_active.load(std::memory_order_acquire)) {
            delete m_pending.exchange(set.release(), std::memory_order_acq_rel);
        } else {
            delete m_pending.exchange(nullptr); // published while active but never taken: older than this one
            delete m_current;
            m_current = set.release();
            m_shared.zones = m_current;
        }
        m_configText = std::move(canonical);
        return true;
    }

    // [audio] Takes a zone set published by loadExtra (once [main] has taken back the previous old one).
    void adoptPending() noexcept {
        if (m_pending.load(std::memory_order_relaxed) == nullptr ||
            m_retired.load(std::memory_order_acquire) != nullptr)
            return;
        ZoneSet* next = m_pending.exchange(nullptr, std::memory_order_acq_rel);
        if (!next) return;
        m_voices.killAll();
        ZoneSet* old = m_current;
        m_current = next;
        m_shared.zones = next;
        m_retired.store(old, std::memory_order_release);
    }

    void midi(const MidiMessage& m, uint32_t) noexcept override {
        adoptPending();
        m_voices.handle(m);
    }
    bool quiet() const noexcept override { return !m_voices.anyActive(); }

    void render(const AudioBlock& block) override {
        adoptPending();
        float* left = block.out(0);
        float* right = block.out(1);
        std::fill(left, left + block.frames, 0.0f);
        std::fill(right, right + block.frames, 0.0f);
        m_voices.forEachActive([&](Voice& v) { v.render(left, right, block.frames); });
        if (m_gain.settled() && m_gain.current() == 1.0) return;
        for (uint32_t i = 0; i < block.frames; ++i) {
            const float g = float(m_gain.next());
            left[i] *= g, right[i] *= g;
        }
    }

    // [main]
    std::string m_configText;
    std::atomic<bool> m_active{false};
    // Handed between [main] and [audio] (see the file's comment).
    std::atomic<ZoneSet*> m_pending{nullptr};
    std::atomic<ZoneSet*> m_retired{nullptr};
    // [audio] while active, [main] otherwise.
    ZoneSet* m_current = nullptr;
    SamplerShared m_shared;
    sdk::VoiceAllocator<Voice, kVoices> m_voices;
    sdk::LinearSmoother m_gain;
};

const segue_plugin_descriptor SamplerPlugin::descriptor = {
    SEGUE_PLUGIN_VERSION_INIT,
    "org.segue.sampler",
    "Segue Sampler",
    kVendor,
    kVersion,
    "Sampler: key and velocity zones from audio files, loop points, release (zones in the state as JSON)",
    SEGUE_PLUGIN_INSTRUMENT,
    kFeatures};

} // namespace

const segue_plugin_factory* samplerFactory() {
    return sdk::factoryOf<SamplerPlugin>();
}

} // namespace segue::builtin
