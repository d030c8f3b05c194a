// `segue plugin validate`'s battery (segue/plugins/Validator.h) against the built-in plug-ins, which must
// pass, and against the test plug-ins of tests/fixtures/plugins, each of which must fail exactly the tests
// that match its defect, while the validator itself survives crashes and hangs.
#include "../support/PluginTestUtil.h"

#include <catch2/catch.hpp>

#include <map>
#include <set>
#include <string>

using namespace segue;
using namespace segue::plugins;

namespace {

// The built-ins run at the highest strictness unless SEGUE_LONG_TESTS is off, where strictness 10 is still
// used: the whole battery of the built-ins stays short (see the report in the test's name).
constexpr int kBuiltinStrictness = 10;
// The test plug-ins run quicker: their defects show at any strictness.
constexpr int kFixtureStrictness = 3;

ValidateReport validate(const std::string& path, int strictness, double timeoutSeconds = 60.0,
                        std::vector<std::string> only = {}) {
    ValidateOptions options;
    options.path = path;
    options.seed = 7;
    options.strictness = strictness;
    options.timeoutSeconds = timeoutSeconds;
    options.only = std::move(only);
    Result<ValidateReport> report = validatePlugins(options);
    REQUIRE(report.ok());
    return std::move(*report);
}

std::string describe(const ValidateReport& report) {
    std::string out;
    for (const TestResult& r : report.results)
        out += std::string(r.passed ? "pass " : "FAIL ") + r.plugin + " " + r.test + ": " + r.reason + "\n";
    return out;
}

// "plugin/test" -> result.
std::map<std::string, const TestResult*> byName(const ValidateReport& report) {
    std::map<std::string, const TestResult*> out;
    for (const TestResult& r : report.results)
        out[r.plugin + "/" + r.test] = &r;
    return out;
}

std::set<std::string> failedTests(const ValidateReport& report, const std::string& plugin) {
    std::set<std::string> out;
    for (const TestResult& r : report.results)
        if (!r.passed && (r.plugin == plugin || plugin.empty())) out.insert(r.test);
    return out;
}

// Every test of the battery ran once for `id` (library-wide ones under the file name), and exactly
// `expectedFailures` failed, each with a reason containing `reasonPart`.
void requireExactFailures(const ValidateReport& report, const std::string& file, const std::string& id,
                          const std::set<std::string>& expectedFailures, const std::string& reasonPart) {
    INFO(describe(report));
    const auto results = byName(report);
    for (const std::string& test : validatorTests()) {
        const bool libraryWide = test == "load" || test == "scan-time" || test == "unknown-ids";
        const auto it = results.find((libraryWide ? file : id) + "/" + test);
        REQUIRE(it != results.end());
        const TestResult& r = *it->second;
        INFO(test << ": " << r.reason);
        if (expectedFailures.count(test)) {
            CHECK_FALSE(r.passed);
            CHECK_THAT(r.reason, Catch::Matchers::Contains(reasonPart));
        } else {
            CHECK(r.passed);
        }
    }
    std::set<std::string> failed;
    for (const TestResult& r : report.results)
        if (!r.passed) failed.insert(r.test);
    CHECK(failed == expectedFailures);
    CHECK_FALSE(report.allPassed());
}

// The tests that call process().
const std::set<std::string> kProcessing{"process", "reset",    "determinism", "midi", "param-fuzz",
                                        "state",   "realtime", "latency",     "tail", "blocks"};

} // namespace

TEST_CASE("Validator: the test binary interposes malloc, so the realtime test counts",
          "[plugins][validator]") {
    CHECK(rt::g_interposed.load());
    rt::t_watching = true;
    const long before = rt::g_allocations.load();
    void* volatile p = std::malloc(64); // volatile: the allocation cannot be optimised away
    rt::t_watching = false;
    std::free(p);
    CHECK(rt::g_allocations.load() - before == 1);
}

TEST_CASE("Validator: every built-in module passes every test at strictness 10", "[plugins][validator]") {
    const std::vector<std::string> modules = test::builtinModules();
    // synth, filter, reverb, drive at least; later built-ins are found by the same glob.
    REQUIRE(modules.size() >= 4);
    for (const std::string& path : modules) {
        DYNAMIC_SECTION(std::filesystem::path(path).filename().string()) {
            const ValidateReport report = validate(path, kBuiltinStrictness);
            INFO(describe(report));
            // One library-wide row per library test, and every per-plug-in test for each plug-in.
            size_t plugins = 0;
            for (const TestResult& r : report.results)
                if (r.test == "descriptor") ++plugins;
            REQUIRE(plugins >= 1);
            CHECK(report.results.size() == 3 + plugins * (validatorTests().size() - 3));
            for (const TestResult& r : report.results) {
                INFO(r.plugin << " " << r.test << ": " << r.reason);
                // scan-time is a wall-clock limit (100 ms at strictness >= 8): on a loaded CI machine it
                // says nothing about the plug-in, so here it only has to report its time.
                if (r.test == "scan-time") {
                    CHECK_THAT(r.reason, Catch::Matchers::Contains("ms"));
                    continue;
                }
                CHECK(r.passed);
            }
            // The realtime test really counted (the interposer is present), it did not skip.
            for (const TestResult& r : report.results)
                if (r.test == "realtime") CHECK_THAT(r.reason, !Catch::Matchers::Contains("not checked"));
        }
    }
}

TEST_CASE("Validator: NaN output fails exactly the process test", "[plugins][validator]") {
    const ValidateReport report = validate(test::testPlugin("nan"), kFixtureStrictness);
    requireExactFailures(report, "segue-test-nan.so", "org.segue.test.nan", {"process"}, "NaN or Inf output");
}

TEST_CASE("Validator: allocation inside process fails exactly the realtime test", "[plugins][validator]") {
    const ValidateReport report = validate(test::testPlugin("alloc"), kFixtureStrictness);
    requireExactFailures(report, "segue-test-alloc.so", "org.segue.test.alloc", {"realtime"},
                         "allocations and 0 lock calls inside process()");
}

TEST_CASE("Validator: a crash in process fails the processing tests, not the validator",
          "[plugins][validator]") {
    const ValidateReport report = validate(test::testPlugin("crash"), kFixtureStrictness);
    requireExactFailures(report, "segue-test-crash.so", "org.segue.test.crash", kProcessing,
                         "crashed: signal 11 (Segmentation fault)");
}

TEST_CASE("Validator: a hang in process times out the processing tests, not the validator",
          "[plugins][validator]") {
    // A plug-in in plain C without parameters or state: param-fuzz and state have nothing to drive and
    // pass without calling process(); every other processing test is killed after the timeout.
    const ValidateReport report = validate(test::testPlugin("hang"), kFixtureStrictness, 1.0);
    std::set<std::string> hanging = kProcessing;
    hanging.erase("param-fuzz");
    hanging.erase("state");
    requireExactFailures(report, "segue-test-hang.so", "org.segue.test.hang", hanging, "timed out after 1 s");
    for (const TestResult& r : report.results)
        if (!r.passed) CHECK(r.seconds >= 1.0);
}

TEST_CASE("Validator: an exception across the ABI fails exactly the midi test", "[plugins][validator]") {
    // It throws on a program change: only the random-MIDI test sends one to an effect.
    const ValidateReport report = validate(test::testPlugin("throw"), kFixtureStrictness);
    requireExactFailures(report, "segue-test-throw.so", "org.segue.test.throw", {"midi"},
                         "process() returned SEGUE_PROCESS_ERROR");
}

TEST_CASE("Validator: reading memory it never wrote fails exactly the determinism test",
          "[plugins][validator]") {
    // The fixtures read their uninitialised tables only with every parameter at its minimum ("worn"), not at
    // the defaults: the test finds them through its parameter sets. org.segue.test.uninit reads a 2 KB
    // block (filled by malloc's M_PERTURB) and a 24-byte one, org.segue.test.uninit-cached the 24-byte
    // one alone (filled only by the validator's refill of the per-thread cache).
    const ValidateReport report = validate(test::testPlugin("uninit"), kFixtureStrictness);
#ifdef __GLIBC__
    for (const char* id : {"org.segue.test.uninit", "org.segue.test.uninit-cached"})
        requireExactFailures(report, "segue-test-uninit.so", id, {"determinism"},
                             "(parameters: all minimum): the plug-in reads memory it never wrote");
    const auto results = byName(report);
    REQUIRE(results.count("org.segue.test.uninit/determinism"));
    REQUIRE(results.count("org.segue.test.uninit-cached/determinism"));
    // A heap of 0x00 reads as no offset, one of 0x40 as 4 bits set per table read, times 1.5e-5, on every
    // frame (gain 0: the offset alone): the first frame is the worst.
    CHECK_THAT(results.at("org.segue.test.uninit/determinism")->reason,
               Catch::Matchers::StartsWith(
                   "two instances on differently filled heaps and stacks (0x00 and 0x40) differ "
                   "by 0.00012 at frame 0 of channel 0 (parameters: all minimum)"));
    CHECK_THAT(results.at("org.segue.test.uninit-cached/determinism")->reason,
               Catch::Matchers::StartsWith(
                   "two instances on differently filled heaps and stacks (0x00 and 0x40) differ "
                   "by 6e-05 at frame 0 of channel 0 (parameters: all minimum)"));
#else
    INFO(describe(report)); // without glibc the heap is not filled: their defect does not show
    CHECK(failedTests(report, "").empty());
#endif
}

TEST_CASE("Validator: the determinism test renders every parameter set on every heap fill",
          "[plugins][validator]") {
    for (int strictness : {1, 5}) {
        const ValidateReport report = validate(test::testPlugin("nan"), strictness, 60.0, {"determinism"});
        REQUIRE(report.results.size() == 1);
        const TestResult& r = report.results[0];
        INFO(r.reason);
        CHECK(r.passed);
        // Its one parameter (gain, default 1): the defaults, all minimum, all maximum (no set of one
        // parameter alone: those are the same) and 1 + strictness / 3 random sets.
        const std::string sets = std::to_string(3 + 1 + strictness / 3) + " parameter sets, bit-identical ";
        const std::string fills = strictness >= 5 ? " filled with 0x00 (twice), 0x40 and 0xc0"
                                                  : " filled with 0x00 (twice) and 0x40";
#ifdef __GLIBC__
        CHECK(r.reason == sets + "on heaps and stacks" + fills);
#else
        CHECK(r.reason == sets + "on stacks" + fills + " (filling the heap needs glibc)");
#endif
    }
}

TEST_CASE("Validator: a wrong latency declaration fails exactly the latency test", "[plugins][validator]") {
    const ValidateReport report = validate(test::testPlugin("latency"), kFixtureStrictness);
    INFO(describe(report));
    // Two plug-ins in one library: the correct one passes everything, the wrong one only fails latency.
    CHECK(failedTests(report, "org.segue.test.latency").empty());
    CHECK(failedTests(report, "org.segue.test.latency-wrong") == std::set<std::string>{"latency"});
    const auto results = byName(report);
    REQUIRE(results.count("org.segue.test.latency/latency"));
    CHECK(results.at("org.segue.test.latency/latency")->reason == "48 frames");
    REQUIRE(results.count("org.segue.test.latency-wrong/latency"));
    CHECK(results.at("org.segue.test.latency-wrong/latency")->reason ==
          "declared latency 64 frames, measured impulse delay 48");
    CHECK(failedTests(report, "segue-test-latency.so").empty());
}

TEST_CASE("Validator: a control updated once per block fails exactly the blocks test",
          "[plugins][validator]") {
    // Its gain moves a quarter of the way to a new value per render() call: the blocks test's parameter
    // changes show it, at any strictness, as the first pattern that splits the frames otherwise.
    for (int strictness : {kFixtureStrictness, 10}) {
        const ValidateReport report = validate(test::testPlugin("blockrate"), strictness);
        requireExactFailures(report, "segue-test-blockrate.so", "org.segue.test.blockrate", {"blocks"},
                             ": the output depends on how frames are split into blocks");
        const auto results = byName(report);
        REQUIRE(results.count("org.segue.test.blockrate/blocks"));
        CHECK_THAT(results.at("org.segue.test.blockrate/blocks")->reason,
                   Catch::Matchers::StartsWith("blocks of 37 and of 512 differ by "));
    }
}

TEST_CASE("Validator: the blocks test sleeps between bursts and reports its patterns",
          "[plugins][validator]") {
    // A plain gain with no tail: it sleeps in every silence between the bursts (3 + strictness / 5) and its
    // renders are bit-identical at every pattern.
    const ValidateReport report = validate(test::testPlugin("nan"), 5, 60.0, {"blocks"});
    REQUIRE(report.results.size() == 1);
    const TestResult& r = report.results[0];
    INFO(r.reason);
    CHECK(r.passed);
    CHECK_THAT(r.reason,
               Catch::Matchers::StartsWith("blocks of 512, 37, random sizes 1..512 and 1 around the "
                                           "second onset and 512 elsewhere: 4 bursts over "));
    CHECK_THAT(r.reason, Catch::Matchers::EndsWith(" s, asleep 4 times; bit-identical"));
}

TEST_CASE("Validator: reproducible for a seed, and bad options are errors", "[plugins][validator]") {
    const ValidateReport a = validate(test::testPlugin("nan"), 2, 60.0, {"process"});
    const ValidateReport b = validate(test::testPlugin("nan"), 2, 60.0, {"process"});
    REQUIRE(a.results.size() == 1);
    REQUIRE(b.results.size() == 1);
    CHECK(a.results[0].reason == b.results[0].reason);

    ValidateOptions options;
    options.path = test::testPlugin("nan");
    options.strictness = 11;
    CHECK_FALSE(validatePlugins(options).ok());
    options.strictness = 5;
    options.only = {"no-such-test"};
    CHECK_FALSE(validatePlugins(options).ok());
    options.only = {};
    options.path = test::testPluginDir() + "/no-such-plugin.so";
    Result<ValidateReport> missing = validatePlugins(options);
    REQUIRE_FALSE(missing.ok());
    CHECK_THAT(missing.error().message, Catch::Matchers::Contains("no-such-plugin.so"));
}
