// The plug-in validator: see segue/plugins/Validator.h for the tests. The rooms
// (plugins/host/src/validator/): ValidatorRegistry.cpp lists the tests, one line each; ChildProcess.cpp runs
// each in a forked child that loads the library itself (the parent never does), writes one line "P|F reason"
// to a pipe and exits, under the parent's timeout; ValidatorSupport.h is the child's small host; one file per
// test group.
#include "segue/plugins/Validator.h"

#include "segue/plugins/Lv2Host.h"
#include "segue/plugins/PluginHost.h"
#include "validator/ChildProcess.h"
#include "validator/ValidatorRegistry.h"
#include "validator/ValidatorSupport.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace segue::plugins {

using namespace validator;

const std::vector<std::string>& validatorTests() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> all;
        for (const ValidatorTest& t : registeredTests())
            all.push_back(t.name);
        return all;
    }();
    return names;
}

// An LV2 plug-in ("lv2:<URI>"): the battery runs on the bridge library segue-lv2.so with SEGUE_LV2_ONLY set,
// so each child loads the bridge, which lists that plug-in alone (and its `load` test dlopens the plug-in's
// binary with RTLD_NOW in the probe's clean process).
static Result<ValidateReport> validateLv2(const ValidateOptions& options) {
    ValidateOptions bridged = options;
    bridged.id = options.path;
    bridged.path.clear();
    std::error_code ec;
    for (const std::string& folder : PluginRegistry::searchPaths())
        if (bridged.path.empty() && std::filesystem::is_regular_file(folder + "/" + lv2::kModuleName, ec))
            bridged.path = folder + "/" + lv2::kModuleName;
    if (bridged.path.empty())
        return makeError(ErrorCode::FileNotFound, options.path + ": the LV2 bridge " + lv2::kModuleName +
                                                      " is not on the plug-in search path");
    const char* previous = std::getenv(lv2::kOnlyEnv);
    const std::string saved = previous ? previous : "";
    setenv(lv2::kOnlyEnv, options.path.c_str(), 1);
    Result<ValidateReport> report = validatePlugins(bridged);
    if (previous)
        setenv(lv2::kOnlyEnv, saved.c_str(), 1);
    else
        unsetenv(lv2::kOnlyEnv);
    if (report)
        for (TestResult& r : report->results)
            r.plugin = options.path;
    return report;
}

Result<ValidateReport> validatePlugins(const ValidateOptions& options) {
    if (options.path.rfind(lv2::kIdPrefix, 0) == 0) return validateLv2(options);
    if (options.strictness < 1 || options.strictness > 10)
        return makeError(ErrorCode::InvalidArgument,
                         "--strictness: expected 1..10, found " + std::to_string(options.strictness));
    for (const std::string& t : options.only)
        if (!findTest(t)) return makeError(ErrorCode::InvalidArgument, "unknown test '" + t + "'");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(options.path, ec))
        return makeError(ErrorCode::FileNotFound,
                         options.path + ": expected a plug-in library (a file), found none");
    const auto wanted = [&](const std::string& t) {
        return options.only.empty() ||
               std::find(options.only.begin(), options.only.end(), t) != options.only.end();
    };
    const std::string label = std::filesystem::path(options.path).filename().string();
    ValidateReport report;
    if (wanted("load")) {
        report.results.push_back(runLoad(options, label));
        if (!report.results.back().passed) return report; // nothing else can run
    }
    const auto contextFor = [&](const std::string& id, const std::string& test) {
        Context c;
        c.path = options.path;
        c.id = id;
        c.strictness = options.strictness;
        c.random.seed(fnv(id + "/" + test, fnv(std::to_string(options.seed))));
        return c;
    };
    const auto run = [&](const std::string& plugin, const std::string& id, const std::string& test) {
        report.results.push_back(runInChild(plugin, test, options.timeoutSeconds, [&]() -> std::string {
            Context c = contextFor(id, test);
            findTest(test)->run(c);
            return "P " + c.note;
        }));
    };
    for (const ValidatorTest& test : registeredTests())
        if (test.scope == TestScope::Library && wanted(test.name)) run(label, "", test.name);
    // The ids, listed by a child (the parent never loads the library).
    std::vector<std::string> ids;
    TestResult listing = runInChild(label, "list", options.timeoutSeconds, [&]() -> std::string {
        Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(options.path);
        if (!library) fail(library.error().message);
        std::string line = "P";
        for (const PluginInfo& info : (*library)->describe())
            line += " " + info.id;
        return line;
    });
    if (!listing.passed) {
        report.results.push_back(listing);
        return report;
    }
    std::istringstream words(listing.reason);
    for (std::string id; words >> id;)
        if (options.id.empty() || id == options.id) ids.push_back(id);
    if (ids.empty()) {
        TestResult r;
        r.plugin = label;
        r.test = "descriptor";
        r.reason =
            options.id.empty() ? "the library lists no plug-in" : "no plug-in with id '" + options.id + "'";
        report.results.push_back(r);
        return report;
    }
    for (const std::string& id : ids)
        for (const ValidatorTest& test : registeredTests())
            if (test.scope == TestScope::Plugin && wanted(test.name)) run(id, id, test.name);
    return report;
}

} // namespace segue::plugins
