// BankReport: hours of a scene's banks simulated without audio, and the repetition measures.
#include "segue/music/banks/BankReport.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace segue::music {

namespace {

const char* kindName(BankKind kind) {
    switch (kind) {
    case BankKind::OneShot:
        return "one_shot";
    case BankKind::MultiPart:
        return "multi_part";
    case BankKind::Scatter:
        return "scatter";
    }
    return "one_shot";
}

} // namespace

Result<BankReport> simulateBanks(std::shared_ptr<const BankSet> set, const BankReportOptions& options) {
    if (!set) return makeError(ErrorCode::InvalidArgument, "bank report: no bank set");
    if (!(options.hours > 0.0) || options.hours > 10000.0)
        return makeError(ErrorCode::InvalidArgument, "bank report: --hours: expected 0 < hours <= 10000");
    auto seeded = std::make_shared<BankSet>(*set);
    if (options.overrideSeed) seeded->seed = options.seed;
    NullBankOutput output;
    auto player = BankPlayer::create(seeded, output, BankPlayerConfig{.recordPlays = false});
    if (!player) return std::move(player).error();
    BankPlayer& p = **player;

    const int rate = seeded->sampleRate;
    const int64_t lastEvent = seeded->events.empty() ? 0 : seeded->events.back().frame;
    const int64_t period =
        std::max<int64_t>({int64_t(std::llround(seeded->scriptDurationSeconds * rate)), lastEvent + rate, 1});
    const int64_t total = int64_t(std::llround(options.hours * 3600.0 * rate));
    std::vector<uint32_t> emitters;
    for (const auto& e : seeded->events)
        emitters.push_back(p.emitter(e.emitter));

    BankReport report;
    report.seed = seeded->seed;
    constexpr int64_t kStepFrames = 4096;
    for (int64_t passStart = 0; passStart < total; passStart += period) {
        ++report.scriptPasses;
        size_t next = 0;
        const int64_t passEnd = std::min(total, passStart + period);
        for (int64_t frame = passStart; frame < passEnd; frame = std::min(passEnd, frame + kStepFrames)) {
            const int64_t until = std::min(passEnd, frame + kStepFrames);
            while (next < seeded->events.size() && passStart + seeded->events[next].frame < until) {
                const auto& e = seeded->events[next];
                if (e.release)
                    p.release(e.bank, emitters[next], passStart + e.frame);
                else
                    p.trigger(e.bank, emitters[next], passStart + e.frame);
                ++next;
            }
            p.dispatch(until);
        }
    }
    report.simulatedSeconds = double(total) / rate;

    for (size_t b = 0; b < seeded->banks.size(); ++b) {
        const BankDesc& desc = seeded->banks[b];
        BankReportEntry entry;
        entry.id = desc.id;
        entry.kind = kindName(desc.kind);
        entry.stats = p.stats(int(b));
        // Transitions between consecutive picks: picks minus one per stream (approximated by one stream
        // for global memory; per-emitter streams make the rate slightly conservative).
        const int64_t transitions = std::max<int64_t>(1, entry.stats.picks - 1);
        entry.repetitionApplies = desc.variations.size() >= 2;
        entry.immediateRepeatRate =
            entry.stats.picks > 1 ? double(entry.stats.immediateRepeats) / double(transitions) : 0.0;
        double weightSum = 0.0;
        for (const auto& v : desc.variations)
            weightSum += v.weight;
        for (size_t i = 0; i < desc.variations.size(); ++i) {
            BankVariationReport variation;
            variation.sound = desc.variations[i].sound.id;
            variation.plays = entry.stats.playsPerVariation[i];
            variation.share =
                entry.stats.picks > 0 ? double(variation.plays) / double(entry.stats.picks) : 0.0;
            variation.targetShare = weightSum > 0.0 ? desc.variations[i].weight / weightSum : 0.0;
            entry.variations.push_back(variation);
        }
        report.banks.push_back(std::move(entry));
    }
    return report;
}

std::string formatBankReport(const BankReport& report) {
    std::string out;
    char line[512];
    std::snprintf(line, sizeof line, "simulated  %.2f h (%lld passes of the trigger list), seed %llu\n",
                  report.simulatedSeconds / 3600.0, (long long)report.scriptPasses,
                  (unsigned long long)report.seed);
    out += line;
    std::snprintf(line, sizeof line, "%-14s %-10s %9s %9s %8s %8s %8s %8s %8s %9s %7s\n", "bank", "kind",
                  "triggers", "plays", "cooldown", "rate", "queued", "stolen", "rejected", "repeat%",
                  "min gap");
    out += line;
    for (const auto& b : report.banks) {
        const BankStats& s = b.stats;
        char repeat[32] = "-";
        if (b.repetitionApplies) std::snprintf(repeat, sizeof repeat, "%.4f", 100.0 * b.immediateRepeatRate);
        const std::string gap = b.repetitionApplies && s.minGap >= 0 ? std::to_string(s.minGap) : "-";
        std::snprintf(line, sizeof line, "%-14s %-10s %9lld %9lld %8lld %8lld %8lld %8lld %8lld %9s %7s\n",
                      b.id.c_str(), b.kind.c_str(), (long long)s.triggers, (long long)s.plays,
                      (long long)s.droppedCooldown, (long long)s.droppedRate, (long long)s.queued,
                      (long long)s.stolen, (long long)s.rejected, repeat, gap.c_str());
        out += line;
    }
    out += "\nplays per variation (share of the bank's plays / share of its weights)\n";
    for (const auto& b : report.banks) {
        if (b.variations.empty()) continue;
        out += "  " + b.id + ":";
        for (const auto& v : b.variations) {
            std::snprintf(line, sizeof line, " %s %lld (%.1f%%/%.1f%%)", v.sound.c_str(), (long long)v.plays,
                          100.0 * v.share, 100.0 * v.targetShare);
            out += line;
        }
        out += "\n";
    }
    return out;
}

std::string bankReportJson(const BankReport& report) {
    nlohmann::json banks = nlohmann::json::array();
    for (const auto& b : report.banks) {
        nlohmann::json variations = nlohmann::json::array();
        for (const auto& v : b.variations)
            variations.push_back({{"sound", v.sound},
                                  {"plays", v.plays},
                                  {"share", v.share},
                                  {"target_share", v.targetShare}});
        const BankStats& s = b.stats;
        banks.push_back({{"id", b.id},
                         {"kind", b.kind},
                         {"triggers", s.triggers},
                         {"plays", s.plays},
                         {"dropped_cooldown", s.droppedCooldown},
                         {"dropped_rate", s.droppedRate},
                         {"queued", s.queued},
                         {"stolen", s.stolen},
                         {"rejected", s.rejected},
                         {"ignored", s.ignored},
                         {"peak_voices", s.peakVoices},
                         {"picks", s.picks},
                         {"immediate_repeats", s.immediateRepeats},
                         {"immediate_repeat_rate", b.immediateRepeatRate},
                         {"min_gap", s.minGap},
                         {"variations", variations}});
    }
    return nlohmann::json{{"simulated_s", report.simulatedSeconds},
                          {"seed", report.seed},
                          {"script_passes", report.scriptPasses},
                          {"banks", banks}}
               .dump(2) +
           "\n";
}

} // namespace segue::music
