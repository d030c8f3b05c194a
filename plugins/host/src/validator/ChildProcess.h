#pragma once
// The validator's parent side: runs one test in a forked child with a timeout; the child writes one line
// "P note" or "F why" to a pipe and exits. Also finds the probe program the `load` test executes.
//
// Threads: [control] (the process running the validator).
#include "segue/plugins/Validator.h"

#include <functional>
#include <string>

namespace segue::plugins::validator {

// Runs `body` in a child; its result line comes back through a pipe. `body` returns "P note" or "F why"
// (or throws Failure).
TestResult runInChild(const std::string& plugin, const std::string& test, double timeoutSeconds,
                      const std::function<std::string()>& body);
// The segue-plugin-probe program (options.probeExecutable, next to this program, or the build's), or "".
std::string findProbe(const ValidateOptions& options);
// The `load` test (LoadScanTests.cpp): the probe dlopens the library in a process of its own.
TestResult runLoad(const ValidateOptions& options, const std::string& label);

} // namespace segue::plugins::validator
