// Validator tests "load", "scan-time" and "unknown-ids": the library loads in a clean process (the probe),
// scans fast, and refuses ids it does not have.
//
// Threads: "load" runs in the parent (it forks the probe); the others in the test's child process.
#include "validator/ChildProcess.h"
#include "validator/ValidatorRegistry.h"
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

// The raw entry of a library, for the tests that call it directly.
const segue_plugin_entry_t* rawEntry(const std::string& path) {
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        fail(std::string("dlopen(RTLD_NOW): ") + (why ? why : "?"));
    }
    const auto* entry = static_cast<const segue_plugin_entry_t*>(dlsym(handle, SEGUE_PLUGIN_ENTRY_SYMBOL));
    if (!entry) fail("no symbol segue_plugin_entry");
    return entry; // the child exits soon: never closed
}

void testUnknownIds(Context& c) {
    const segue_plugin_entry_t* entry = rawEntry(c.path);
    if (!segue_version_is_compatible(entry->abi) || !entry->init(c.path.c_str())) fail("entry init failed");
    if (entry->get_factory("segue.no-such-factory/1")) fail("get_factory of an unknown id is not NULL");
    if (entry->get_factory("segue.plugin-factory/999"))
        fail("get_factory of an unknown revision is not NULL");
    const auto* f = static_cast<const segue_plugin_factory*>(entry->get_factory(SEGUE_PLUGIN_FACTORY_ID));
    if (!f) fail("no plug-in factory");
    const uint32_t count = f->get_plugin_count(f);
    if (f->get_plugin_descriptor(f, count)) fail("get_plugin_descriptor(count) is not NULL");
    if (f->get_plugin_descriptor(f, count + 1000)) fail("get_plugin_descriptor(count + 1000) is not NULL");
    segue_host host{};
    host.abi = SEGUE_PLUGIN_VERSION_INIT;
    host.name = host.vendor = host.version = "validator";
    host.get_extension = [](const segue_host*, const char*) -> const void* { return nullptr; };
    host.request_restart = [](const segue_host*) {};
    host.request_process = [](const segue_host*) {};
    if (f->create_plugin(f, &host, "org.segue.validator.no-such-plugin"))
        fail("create_plugin of an unknown id is not NULL");
    if (f->create_plugin(f, &host, "")) fail("create_plugin of \"\" is not NULL");
    for (uint32_t i = 0; i < count; ++i) {
        const segue_plugin_descriptor* d = f->get_plugin_descriptor(f, i);
        const segue_plugin* p = d ? f->create_plugin(f, &host, d->id) : nullptr;
        if (!p) fail(std::string("create_plugin of its own id '") + (d ? d->id : "?") + "' gave NULL");
        if (!p->init(p)) fail("init failed");
        for (const char* id : {"segue.no-such-extension/1", "segue.params/999", "", "segue.params"})
            if (p->get_extension(p, id)) fail(std::string("get_extension(\"") + id + "\") is not NULL");
        p->destroy(p);
    }
    entry->deinit();
}

void testScanTime(Context& c) {
    const auto start = Clock::now();
    {
        Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(c.path);
        if (!library) fail(library.error().message);
        (void)(*library)->describe();
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const double limit = c.strictness >= 8 ? 100.0 : 250.0;
    if (ms > limit) fail("load, list and unload took " + fmt(ms) + " ms (limit " + fmt(limit) + " ms)");
    c.note = fmt(ms, 3) + " ms";
}

// `load`: the probe program dlopens the library in a process of its own (exec: nothing else loaded).
TestResult runLoad(const ValidateOptions& options, const std::string& label) {
    const std::string probe = findProbe(options);
    if (probe.empty()) {
        TestResult r = runInChild(label, "load", options.timeoutSeconds, [&] {
            (void)rawEntry(options.path);
            return std::string("P in a forked child (segue-plugin-probe not found)");
        });
        return r;
    }
    return runInChild(label, "load", options.timeoutSeconds, [&]() -> std::string {
        int fds[2];
        if (pipe(fds) != 0) return "F pipe() failed";
        const pid_t pid = fork();
        if (pid == 0) {
            dup2(fds[1], STDOUT_FILENO);
            dup2(fds[1], STDERR_FILENO);
            close(fds[0]);
            execl(probe.c_str(), probe.c_str(), options.path.c_str(), static_cast<char*>(nullptr));
            _exit(127);
        }
        close(fds[1]);
        std::string out;
        char buffer[1024];
        ssize_t n;
        while ((n = read(fds[0], buffer, sizeof buffer)) > 0)
            out.append(buffer, size_t(n));
        close(fds[0]);
        int status = 0;
        waitpid(pid, &status, 0);
        while (!out.empty() && (out.back() == '\n' || out.back() == '\r'))
            out.pop_back();
        if (WIFSIGNALED(status)) return "F " + signalDescription(WTERMSIG(status)) + " while loading";
        if (WEXITSTATUS(status) != 0) return "F " + (out.empty() ? "the probe failed" : out);
        return "P " + out;
    });
}
} // namespace segue::plugins::validator
