#pragma once
// BenchChecks: a benchmark checks its own workload before it reports a figure (voices really mixed, output
// at the expected level, plug-ins really processed...). Each check prints one line; a failed one also goes
// to stderr, and the bench exits with status 3, so a row that measured nothing cannot pass for a result.
// `ctest -L bench` runs every bench in its quick form and asserts these checks (never times).
//
// Threads: [control], the CLI's thread.

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace segue::cli {

class BenchChecks {
public:
    static constexpr int kFailedStatus = 3;

    explicit BenchChecks(std::string bench) : m_bench(std::move(bench)) {}

    // [control] Records one check; `what` says what was expected and what was found.
    bool expect(bool ok, const std::string& what) {
        ++m_count;
        if (!ok) ++m_failed;
        std::printf("  check %s  %s\n", ok ? "ok    " : "FAILED", what.c_str());
        if (!ok) std::fprintf(stderr, "segue bench %s: check failed: %s\n", m_bench.c_str(), what.c_str());
        m_json.push_back({{"check", what}, {"ok", ok}});
        return ok;
    }

    // [control] |value - expected| <= relative * |expected|.
    bool expectNear(double value, double expected, double relative, const std::string& what) {
        const bool ok = std::isfinite(value) && std::abs(value - expected) <= relative * std::abs(expected);
        char text[160];
        std::snprintf(text, sizeof text, ": %.6g, expected %.6g within %.3g %%", value, expected,
                      100.0 * relative);
        return expect(ok, what + text);
    }

    bool allPassed() const { return m_failed == 0; }
    const nlohmann::json& json() const { return m_json; }

    // [control] Prints the verdict; the exit status of the bench (0, or kFailedStatus).
    int finish() const {
        if (m_failed == 0) {
            std::printf("segue bench %s: all %d checks passed\n", m_bench.c_str(), m_count);
            return 0;
        }
        std::fprintf(stderr,
                     "segue bench %s: %d of %d checks FAILED: the figures above measure the wrong work\n",
                     m_bench.c_str(), m_failed, m_count);
        return kFailedStatus;
    }

private:
    std::string m_bench;
    int m_count = 0;
    int m_failed = 0;
    nlohmann::json m_json = nlohmann::json::array();
};

} // namespace segue::cli
