// segue bench banks: what short-cue banks cost, each figure next to the proof that nothing was lost
// (every trigger accounted for as a play, a steal-and-play or a rejection; the engine started exactly the
// voices the banks asked for; no command dropped; no bank above its polyphony).
//
// Workloads (48 kHz stereo, 512-frame blocks, cubic; 8 one-shot banks of 4 variations of 0.25 s, pitch
// +-2 semitones, gain -6..0 dB, pan -0.8..0.8, polyphony 32 each, oldest stolen with a 2 ms fade):
//   player       the BankPlayer alone (no audio): 10,000 triggers per simulated second, as fast as it goes
//   sustained    10,000 triggers per second into the engine, rendered: control and render time
//   per voice    the render cost of held bank voices (32 .. 512) against an idle engine
//   report       `segue music bank-report` speed on the slot-machine demo (simulated hours per second)
#include "BenchCheck.h"
#include "BenchClock.h"
#include "Commands.h"
#include "commands/SceneSetup.h"

#include "segue/core/Engine.h"
#include "segue/core/Threading.h"
#include "segue/music/banks/BankPlayer.h"
#include "segue/music/banks/BankReport.h"
#include "segue/music/banks/BankScene.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace segue::cli {

namespace {

struct BanksArgs {
    std::string json;
    std::string scene = "content/slots.json";
    bool quick = false;
};

constexpr int kRate = 48000;
constexpr int kBlock = 512;
constexpr int kBanks = 8;
constexpr int kPolyphony = 32;
constexpr int kTriggersPerSecond = 10000;

// Times are the calling thread's CPU time (BenchClock.h).
struct Clock {
    static double now() { return threadCpuSeconds(); }
};
double since(double t) {
    return Clock::now() - t;
}

std::vector<float> tone(int index, int64_t frames) {
    std::vector<float> out(static_cast<size_t>(frames));
    const double hz = 220.0 * (1.0 + 0.37 * index);
    for (int64_t i = 0; i < frames; ++i) {
        const double env = std::exp(-6.0 * double(i) / double(frames));
        out[size_t(i)] = float(0.2 * env * std::sin(2.0 * std::numbers::pi * hz * double(i) / kRate));
    }
    return out;
}

// The bank set of the workloads; sounds from `engine` (or made-up handles when null).
std::shared_ptr<const music::BankSet> makeBanks(Engine* engine, int64_t soundFrames, int polyphony) {
    auto set = std::make_shared<music::BankSet>();
    set->sampleRate = kRate;
    set->seed = 42;
    uint32_t fake = 1;
    for (int b = 0; b < kBanks; ++b) {
        music::BankDesc bank;
        bank.id = "bank" + std::to_string(b);
        for (int v = 0; v < 4; ++v) {
            music::SoundRef sound{
                .id = bank.id + "-" + std::to_string(v), .frames = soundFrames, .sampleRate = kRate};
            if (engine) {
                auto handle = engine->loadSoundFromMemory(tone(b * 4 + v, soundFrames), 1, kRate, sound.id);
                if (!handle) {
                    std::fprintf(stderr, "segue bench banks: %s\n", handle.error().describe().c_str());
                    std::exit(2);
                }
                sound.handle = *handle;
            } else {
                sound.handle = SoundHandle{fake++};
            }
            bank.variations.push_back({.sound = sound});
        }
        bank.selection = b % 2 ? music::SelectionMode::Shuffle : music::SelectionMode::Random;
        bank.avoidLastN = 2;
        bank.pitchSemitones = {-2.0, 2.0};
        bank.gainDb = {-6.0, 0.0};
        bank.pan = {-0.8, 0.8};
        bank.maxVoices = polyphony;
        bank.steal = StealPolicy::Oldest;
        bank.stealFadeFrames = 96;
        set->banks.push_back(std::move(bank));
    }
    return set;
}

struct Accounting {
    int64_t triggers = 0, plays = 0, rejected = 0, dropped = 0, stolen = 0, immediateRepeats = 0;
    int peakVoices = 0;
    bool balanced() const { return triggers == plays + rejected + dropped; }
};

Accounting account(const music::BankPlayer& player) {
    Accounting a;
    for (int b = 0; b < int(player.set().banks.size()); ++b) {
        const music::BankStats& s = player.stats(b);
        a.triggers += s.triggers, a.plays += s.plays, a.rejected += s.rejected;
        a.dropped += s.droppedCooldown + s.droppedRate, a.stolen += s.stolen;
        a.immediateRepeats += s.immediateRepeats;
        a.peakVoices = std::max(a.peakVoices, s.peakVoices);
    }
    return a;
}

// Triggers in game-time order: trigger i at frame i * rate / 10,000 on bank (i * 5) % 8, emitter i % 4.
void sendTriggers(music::BankPlayer& player, int64_t& next, int64_t total, int64_t untilFrame) {
    while (next < total) {
        const int64_t frame = next * kRate / kTriggersPerSecond;
        if (frame >= untilFrame) break;
        player.trigger(int((next * 5) % kBanks), uint32_t(next % 4), frame);
        ++next;
    }
}

int runBenchBanks(const BanksArgs& args) {
    // A bad --scene fails before the workloads run (its report reads it again, below).
    if (std::filesystem::exists(args.scene) && !readScene(args.scene, "bench banks")) return 2;
    nlohmann::json report = {{"sample_rate", kRate},
                             {"block_frames", kBlock},
                             {"banks", kBanks},
                             {"polyphony_per_bank", kPolyphony},
                             {"triggers_per_second", kTriggersPerSecond}};
    std::printf(
        "segue bench banks: 48 kHz stereo, %d-frame blocks, %d banks x polyphony %d, %d triggers/s%s\n\n",
        kBlock, kBanks, kPolyphony, kTriggersPerSecond, args.quick ? " (quick)" : "");
    std::printf("%-40s %16s %18s   %s\n", "workload", "cpu time", "rate", "check");
    int status = 0;

    // 1. The player alone: 1,000,000 triggers (200,000 with --quick) at 10,000 per simulated second.
    {
        const int64_t total = args.quick ? 200000 : 1000000;
        music::NullBankOutput output;
        auto player = music::BankPlayer::create(makeBanks(nullptr, kRate / 4, kPolyphony), output,
                                                music::BankPlayerConfig{.recordPlays = false});
        if (!player)
            return std::fprintf(stderr, "segue bench banks: %s\n", player.error().describe().c_str()), 2;
        const auto start = Clock::now();
        int64_t next = 0;
        for (int64_t frame = 0; next < total; frame += kBlock) {
            sendTriggers(**player, next, total, frame + kBlock);
            (*player)->dispatch(frame + kBlock);
        }
        (*player)->dispatch((*player)->now() + kRate);
        const double seconds = since(start);
        const Accounting a = account(**player);
        const bool ok = a.balanced() && a.triggers == total && a.plays == total &&
                        a.peakVoices <= kPolyphony && a.immediateRepeats == 0;
        status |= ok ? 0 : 1;
        char check[256];
        std::snprintf(check, sizeof check,
                      "%s: %lld triggers = %lld plays (%lld steals) + %lld rejected, peak %d/%d",
                      ok ? "ok" : "FAILED", (long long)a.triggers, (long long)a.plays, (long long)a.stolen,
                      (long long)a.rejected, a.peakVoices, kPolyphony);
        char name[64];
        std::snprintf(name, sizeof name, "player alone, %lldk triggers", (long long)(total / 1000));
        std::printf("%-40s %13.3f s %12.2f M/s   %s\n", name, seconds, double(total) / seconds / 1e6, check);
        report["player"] = {{"triggers", total},
                            {"cpu_s", seconds},
                            {"triggers_per_s", double(total) / seconds},
                            {"ns_per_trigger", seconds / double(total) * 1e9},
                            {"plays", a.plays},
                            {"stolen", a.stolen},
                            {"rejected", a.rejected},
                            {"peak_voices", a.peakVoices},
                            {"ok", ok}};
    }

    // 2. 10,000 triggers per second into the engine, rendered.
    {
        const int seconds = args.quick ? 3 : 10;
        auto created = Engine::create(EngineConfig{.sampleRate = kRate,
                                                   .blockFrames = kBlock,
                                                   .outputChannels = 2,
                                                   .voiceCapacity = 1024,
                                                   .commandQueueCapacity = 16384,
                                                   .eventQueueCapacity = 16384,
                                                   .renderMode = RenderMode::Offline});
        if (!created)
            return std::fprintf(stderr, "segue bench banks: %s\n", created.error().describe().c_str()), 2;
        Engine& engine = **created;
        music::EngineBankOutput output(engine);
        auto player = music::BankPlayer::create(makeBanks(&engine, kRate / 4, kPolyphony), output,
                                                music::BankPlayerConfig{.recordPlays = false});
        if (!player)
            return std::fprintf(stderr, "segue bench banks: %s\n", player.error().describe().c_str()), 2;
        const int64_t frames = int64_t(kRate) * seconds;
        const int64_t total = int64_t(kTriggersPerSecond) * seconds;
        std::vector<float> out(size_t(kBlock) * 2);
        double control = 0.0, render = 0.0;
        int64_t next = 0;
        int peakEngine = 0;
        for (int64_t frame = 0; frame < frames; frame += kBlock) {
            const auto c0 = Clock::now();
            sendTriggers(**player, next, total, frame + kBlock);
            (*player)->dispatch(frame + kBlock);
            engine.update();
            control += since(c0);
            const auto r0 = Clock::now();
            {
                ScopedAudioThread audio;
                engine.render(out.data(), kBlock);
            }
            render += since(r0);
        }
        engine.update();
        peakEngine = engine.stats().peakVoices;
        const Accounting a = account(**player);
        const EngineStats es = engine.stats();
        const bool ok = a.balanced() && a.triggers == total && es.voicesStarted == a.plays &&
                        es.commandsDropped == 0 && es.voicesRejected == 0 && a.peakVoices <= kPolyphony;
        status |= ok ? 0 : 1;
        const double blocks = double(frames) / kBlock;
        const double wall = control + render;
        char check[320];
        std::snprintf(check, sizeof check,
                      "%s: %lld triggers, %lld plays = %lld engine voices started, %lld dropped commands, "
                      "bank peak %d/%d",
                      ok ? "ok" : "FAILED", (long long)a.triggers, (long long)a.plays,
                      (long long)es.voicesStarted, (long long)es.commandsDropped, a.peakVoices, kPolyphony);
        std::printf("%-40s %13.3f s %12.1f x RT   %s\n", "10,000 triggers/s, rendered", wall,
                    double(seconds) / wall, check);
        std::printf("%-40s %11.2f us/b %13.0f ns/tr   control: trigger + dispatch + update per block\n",
                    "  of which control", control / blocks * 1e6, control / double(total) * 1e9);
        std::printf("%-40s %11.2f us/b %14d vc   render; most engine voices at once\n", "  of which render",
                    render / blocks * 1e6, peakEngine);
        report["sustained"] = {{"audio_s", seconds},
                               {"triggers", total},
                               {"cpu_s", wall},
                               {"real_time_factor", double(seconds) / wall},
                               {"control_us_per_block", control / blocks * 1e6},
                               {"control_ns_per_trigger", control / double(total) * 1e9},
                               {"render_us_per_block", render / blocks * 1e6},
                               {"plays", a.plays},
                               {"stolen", a.stolen},
                               {"engine_voices_started", es.voicesStarted},
                               {"commands_dropped", es.commandsDropped},
                               {"peak_engine_voices", peakEngine},
                               {"ok", ok}};
    }

    // 3. Cost per active voice: N held voices (10 s sounds, no stealing) against an idle engine.
    {
        const int blocks = args.quick ? 100 : 400;
        nlohmann::json rows = nlohmann::json::array();
        double idle = 0.0;
        for (int voices : {0, 32, 128, 256, 512}) {
            auto created = Engine::create(EngineConfig{.sampleRate = kRate,
                                                       .blockFrames = kBlock,
                                                       .outputChannels = 2,
                                                       .voiceCapacity = 1024,
                                                       .renderMode = RenderMode::Offline});
            if (!created) return 2;
            Engine& engine = **created;
            music::EngineBankOutput output(engine);
            auto player = music::BankPlayer::create(makeBanks(&engine, int64_t(kRate) * 10, 64), output,
                                                    music::BankPlayerConfig{.recordPlays = false});
            if (!player) return 2;
            for (int i = 0; i < voices; ++i)
                (*player)->trigger(i % kBanks, uint32_t(i), i);
            (*player)->dispatch(kBlock);
            std::vector<float> out(size_t(kBlock) * 2);
            for (int b = 0; b < 4; ++b)
                engine.render(out.data(), kBlock); // warm-up: starts applied
            engine.update();
            const int active = engine.stats().activeVoices;
            const int virtualVoices = engine.stats().virtualVoices;
            const auto t0 = Clock::now();
            {
                ScopedAudioThread audio;
                for (int b = 0; b < blocks; ++b)
                    engine.render(out.data(), kBlock);
            }
            const double perBlock = since(t0) / blocks;
            if (voices == 0) idle = perBlock;
            const double perVoiceFrame = voices ? (perBlock - idle) / voices / kBlock * 1e9 : 0.0;
            const bool ok = active == voices && virtualVoices == 0; // every one mixed, none virtual
            status |= ok ? 0 : 1;
            char name[64], check[128];
            std::snprintf(name, sizeof name, "%d held bank voices", voices);
            std::snprintf(check, sizeof check, "%s: %d voices active, %d virtual", ok ? "ok" : "FAILED",
                          active, virtualVoices);
            std::printf("%-40s %11.2f us/b %11.2f ns/vf   %s\n", name, perBlock * 1e6, perVoiceFrame, check);
            rows.push_back({{"voices", voices},
                            {"us_per_block", perBlock * 1e6},
                            {"ns_per_voice_frame", perVoiceFrame},
                            {"active", active},
                            {"ok", ok}});
        }
        report["per_voice"] = rows;
    }

    // 4. The bank report on the slot-machine demo.
    if (std::filesystem::exists(args.scene)) {
        auto scene = loadScene(
            args.scene,
            SceneOverrides{.mode = RenderMode::Offline, .noStreaming = true, .command = "bench banks"});
        if (!scene) return 2;
        auto set = music::parseBanks(scene->desc, scene->instance, *scene->engine);
        if (!set) return std::fprintf(stderr, "segue bench banks: %s\n", set.error().describe().c_str()), 2;
        const double hours = args.quick ? 2.0 : 20.0;
        const auto t0 = Clock::now();
        auto r = music::simulateBanks(std::make_shared<const music::BankSet>(std::move(*set)),
                                      music::BankReportOptions{.hours = hours});
        const double wall = since(t0);
        if (!r) return std::fprintf(stderr, "segue bench banks: %s\n", r.error().describe().c_str()), 2;
        int64_t plays = 0, repeats = 0;
        for (const auto& b : r->banks) {
            plays += b.stats.plays;
            if (b.repetitionApplies) repeats += b.stats.immediateRepeats;
        }
        const bool ok = repeats == 0 && plays > 0;
        status |= ok ? 0 : 1;
        char name[96], check[160];
        std::snprintf(name, sizeof name, "bank-report %s, %.0f h",
                      std::filesystem::path(args.scene).filename().c_str(), hours);
        std::snprintf(check, sizeof check, "%s: %lld plays, %lld immediate repeats", ok ? "ok" : "FAILED",
                      (long long)plays, (long long)repeats);
        std::printf("%-40s %13.3f s %11.0f h/s   %s\n", name, wall, hours / wall, check);
        report["report"] = {{"scene", args.scene},
                            {"hours", hours},
                            {"cpu_s", wall},
                            {"simulated_hours_per_s", hours / wall},
                            {"plays", plays},
                            {"immediate_repeats", repeats},
                            {"ok", ok}};
    } else {
        std::printf("%-40s %16s %18s   skipped: %s not found\n", "bank-report", "-", "-", args.scene.c_str());
    }
    if (!args.json.empty()) {
        std::ofstream out(args.json);
        out << report.dump(2) << "\n";
        if (!out)
            return std::fprintf(stderr, "segue bench banks: --json: cannot write %s\n", args.json.c_str()), 2;
    }
    if (status != 0) {
        std::fprintf(stderr, "segue bench banks: a check FAILED (see the check column): the figures above "
                             "measure the wrong work\n");
        return BenchChecks::kFailedStatus;
    }
    std::printf("segue bench banks: all checks passed\n");
    return 0;
}

void addBenchBanksCommand(CLI::App& bench, int& exitCode) {
    auto args = std::make_shared<BanksArgs>();
    CLI::App* cmd =
        bench.add_subcommand("banks", "Short-cue banks: triggers per second sustained, cost per voice");
    cmd->add_option("--json", args->json, "Write every number to this JSON file");
    cmd->add_option("--scene", args->scene, "Scene for the bank-report row (default content/slots.json)");
    cmd->add_flag("--quick", args->quick, "Smaller workloads");
    cmd->callback([args, &exitCode] { exitCode = runBenchBanks(*args); });
}

const CommandRegistration kBenchBanksRegistration{"bench", 60, addBenchBanksCommand};

} // namespace

} // namespace segue::cli
