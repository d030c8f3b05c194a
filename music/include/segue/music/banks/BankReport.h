#pragma once
// BankReport: runs a scene's banks for hours of simulated time (no audio: NullBankOutput) by repeating
// the section's trigger list, and measures repetition and voice management per bank: immediate-repeat
// rate, the least gap between two picks of one variation, plays per variation against the weights,
// drops, steals and rejections. `segue music bank-report` prints it.
//
// Threads: [control].

#include "segue/core/Error.h"
#include "segue/music/banks/Bank.h"
#include "segue/music/banks/BankPlayer.h"

#include <string>
#include <vector>

namespace segue::music {

struct BankReportOptions {
    double hours = 1.0;
    uint64_t seed = 0;
    bool overrideSeed = false; // false: the set's seed
};

struct BankVariationReport {
    std::string sound;
    int64_t plays = 0;
    double share = 0.0;       // of the bank's plays
    double targetShare = 0.0; // from the weights
};

struct BankReportEntry {
    std::string id;
    std::string kind; // "one_shot" | "multi_part" | "scatter"
    BankStats stats;
    bool repetitionApplies = false;   // two or more variations
    double immediateRepeatRate = 0.0; // immediate repeats / (picks - 1)
    std::vector<BankVariationReport> variations;
};

struct BankReport {
    double simulatedSeconds = 0.0;
    uint64_t seed = 0;
    int64_t scriptPasses = 0;
    std::vector<BankReportEntry> banks;
};

// [control] The set's events repeat every max(scriptDurationSeconds, last event + 1 s).
Result<BankReport> simulateBanks(std::shared_ptr<const BankSet> set, const BankReportOptions& options);
std::string formatBankReport(const BankReport& report); // a table for a terminal
std::string bankReportJson(const BankReport& report);   // JSON text

} // namespace segue::music
