// The registry of validator tests: one line a test (name, scope, function), in the order they run.
//
// Threads: [any].
#include "validator/ValidatorRegistry.h"

#define SEGUE_VALIDATOR_TESTS(X)                                                                             \
    X("scan-time", Library, testScanTime)                                                                    \
    X("unknown-ids", Library, testUnknownIds)                                                                \
    X("descriptor", Plugin, testDescriptor)                                                                  \
    X("params", Plugin, testParams)                                                                          \
    X("process", Plugin, testProcess)                                                                        \
    X("reset", Plugin, testReset)                                                                            \
    X("determinism", Plugin, testDeterminism)                                                                \
    X("midi", Plugin, testMidi)                                                                              \
    X("param-fuzz", Plugin, testParamFuzz)                                                                   \
    X("state", Plugin, testState)                                                                            \
    X("realtime", Plugin, testRealtime)                                                                      \
    X("latency", Plugin, testLatency)                                                                        \
    X("tail", Plugin, testTail)                                                                              \
    X("blocks", Plugin, testBlocks)

namespace segue::plugins::validator {

#define SEGUE_DECLARE_TEST(name, scope, function) void function(Context&);
SEGUE_VALIDATOR_TESTS(SEGUE_DECLARE_TEST)
#undef SEGUE_DECLARE_TEST

const std::vector<ValidatorTest>& registeredTests() {
#define SEGUE_TEST_ROW(name, scope, function) {name, TestScope::scope, &function},
    static const std::vector<ValidatorTest> tests{
        {"load", TestScope::Parent, nullptr}, // LoadScanTests.cpp: runLoad()
        SEGUE_VALIDATOR_TESTS(SEGUE_TEST_ROW)};
#undef SEGUE_TEST_ROW
    return tests;
}

const ValidatorTest* findTest(const std::string& name) {
    for (const ValidatorTest& t : registeredTests())
        if (t.name == name) return &t;
    return nullptr;
}

} // namespace segue::plugins::validator
