#pragma once
// The validator's tests, in the order they run and are reported. Adding a test is one file (its function,
// `void testName(Context&)` in namespace segue::plugins::validator) and one line in ValidatorRegistry.cpp.
//
// Threads: [any] (the table is immutable).
#include <string>
#include <vector>

namespace segue::plugins::validator {

struct Context;
using TestFunction = void (*)(Context&);

enum class TestScope : unsigned char {
    Parent,  // run by the parent itself (`load`: it forks the probe)
    Library, // once for the library, before its plug-ins are listed
    Plugin,  // once for each plug-in the library lists
};

struct ValidatorTest {
    std::string name;
    TestScope scope;
    TestFunction run; // null for TestScope::Parent
};

const std::vector<ValidatorTest>& registeredTests();
const ValidatorTest* findTest(const std::string& name);

} // namespace segue::plugins::validator
