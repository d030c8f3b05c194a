// The plug-in host (segue/plugins/PluginHost.h): discovery on SEGUE_PLUGIN_PATH, unknown ids, and the
// state rules of segue.state/1 (save, load, save is byte-identical; garbage is rejected) for every plug-in
// the host knows, built-ins included.
#include "../support/PluginTestUtil.h"

#include <catch2/catch.hpp>

#include <random>

using namespace segue;
using namespace segue::plugins;

namespace {

const PluginInfo* findIn(const std::vector<PluginInfo>& list, const std::string& id) {
    for (const PluginInfo& p : list)
        if (p.id == id) return &p;
    return nullptr;
}

// Segue's own plug-ins: the built-ins and the test plug-ins (LV2 plug-ins hosted through segue-lv2.so,
// "lv2:<URI>", have tests of their own in tests/plugins/lv2).
std::vector<PluginInfo> seguePlugins(PluginRegistry& registry) {
    std::vector<PluginInfo> out;
    for (const PluginInfo& p : registry.plugins())
        if (p.id.rfind("org.segue.", 0) == 0) out.push_back(p);
    return out;
}

const std::vector<std::string> kBuiltinIds{"org.segue.synth", "org.segue.filter", "org.segue.reverb",
                                           "org.segue.drive"};

} // namespace

TEST_CASE("PluginRegistry: finds the libraries on SEGUE_PLUGIN_PATH, built-ins first", "[plugins][host]") {
    PluginRegistry& registry = test::registryWithTestPlugins();
    const std::vector<std::string> paths = PluginRegistry::searchPaths();
    REQUIRE_FALSE(paths.empty());
    CHECK(paths.front() == test::testPluginDir()); // SEGUE_PLUGIN_PATH first, then the default folders
    CHECK(std::find(paths.begin(), paths.end(), test::builtinPluginDir()) != paths.end());

    const std::vector<PluginInfo>& list = registry.plugins();
    // Every test plug-in, from its library in the test folder.
    for (const char* id :
         {"org.segue.test.nan", "org.segue.test.alloc", "org.segue.test.crash", "org.segue.test.hang",
          "org.segue.test.throw", "org.segue.test.latency", "org.segue.test.latency-wrong",
          "org.segue.test.probe", "org.segue.test.counter"}) {
        INFO(id);
        const PluginInfo* info = findIn(list, id);
        REQUIRE(info != nullptr);
        CHECK(info->path.rfind(test::testPluginDir() + "/segue-test-", 0) == 0);
        CHECK(info->vendor == "Segue tests");
    }
    CHECK(findIn(list, "org.segue.test.probe")->kind == PluginKind::Instrument);
    CHECK(findIn(list, "org.segue.test.throw")->kind == PluginKind::Transformer);
    CHECK(findIn(list, "org.segue.test.latency")->path == test::testPlugin("latency"));
    // The built-ins are linked in (no path) and listed first; their modules in the default folder are
    // the same ids again, so they are listed as shadowed.
    for (size_t i = 0; i < kBuiltinIds.size(); ++i) {
        INFO(kBuiltinIds[i]);
        const PluginInfo* info = findIn(list, kBuiltinIds[i]);
        REQUIRE(info != nullptr);
        CHECK(info->path.empty());
        const PluginInfo* shadow = findIn(registry.shadowed(), kBuiltinIds[i]);
        REQUIRE(shadow != nullptr);
        CHECK(shadow->path.rfind(test::builtinPluginDir(), 0) == 0);
    }
    size_t firstFromPath = list.size();
    for (size_t i = 0; i < list.size(); ++i)
        if (!list[i].path.empty() && firstFromPath == list.size()) firstFromPath = i;
    for (size_t i = firstFromPath; i < list.size(); ++i)
        CHECK_FALSE(list[i].path.empty());
    CHECK(firstFromPath >= kBuiltinIds.size());
    // No id twice.
    for (size_t i = 0; i < list.size(); ++i)
        for (size_t j = i + 1; j < list.size(); ++j)
            CHECK(list[i].id != list[j].id);
    for (const ScanProblem& problem : registry.problems())
        CHECK(problem.path.rfind(test::testPluginDir(), 0) != 0);
}

TEST_CASE("PluginRegistry: a folder without plug-ins, and a library that is not one, are reported",
          "[plugins][host]") {
    const std::string dir = test::makeTempDir("plugin-path");
    test::writeBytes(dir + "/broken.so", "this is not an ELF file");
    const std::string saved = std::getenv("SEGUE_PLUGIN_PATH") ? std::getenv("SEGUE_PLUGIN_PATH") : "";
    ::setenv("SEGUE_PLUGIN_PATH", (dir + ":/no/such/folder").c_str(), 1);
    PluginRegistry& registry = PluginRegistry::global();
    registry.scan();
    REQUIRE(registry.problems().size() == 1);
    CHECK(registry.problems()[0].path == dir + "/broken.so");
    CHECK_THAT(registry.problems()[0].message,
               Catch::Matchers::StartsWith(dir + "/broken.so: cannot load the plug-in library"));
    CHECK(registry.find("org.segue.test.probe") == nullptr);
    CHECK(registry.find("org.segue.synth") != nullptr); // built-ins stay
    ::setenv("SEGUE_PLUGIN_PATH", saved.c_str(), 1);
    registry.scan();
    (void)test::registryWithTestPlugins();
}

TEST_CASE("PluginRegistry and factories: unknown ids give null", "[plugins][host]") {
    PluginRegistry& registry = test::registryWithTestPlugins();
    CHECK(registry.find("org.segue.no-such-plugin") == nullptr);
    CHECK(registry.find("") == nullptr);
    Result<std::unique_ptr<PluginInstance>> none = registry.instantiate("org.segue.no-such-plugin");
    REQUIRE_FALSE(none.ok());
    CHECK(none.error().code == ErrorCode::NotFound);
    CHECK_THAT(none.error().message, Catch::Matchers::Contains("org.segue.no-such-plugin"));
    CHECK_FALSE(PluginNode::create("org.segue.no-such-plugin").ok());

    // Straight at a library's factory and an instance.
    Result<std::shared_ptr<PluginLibrary>> library = PluginLibrary::open(test::testPlugin("latency"));
    REQUIRE(library.ok());
    const segue_plugin_factory* f = (*library)->factory();
    CHECK(f->get_plugin_count(f) == 3); // latency, latency-wrong, latency-fault
    CHECK(f->get_plugin_descriptor(f, 3) == nullptr);
    CHECK_FALSE(PluginInstance::create(*library, "org.segue.test.nope").ok());
    Result<std::unique_ptr<PluginInstance>> instance =
        PluginInstance::create(*library, "org.segue.test.latency");
    REQUIRE(instance.ok());
    const segue_plugin* p = (*instance)->plugin();
    CHECK(p->get_extension(p, "segue.no-such-extension/1") == nullptr);
    CHECK(p->get_extension(p, "segue.params/2") == nullptr);
    CHECK(p->get_extension(p, SEGUE_EXT_PARAMS) != nullptr);
    CHECK((*instance)->findParam("no_such_param") == nullptr);
    CHECK_FALSE((*instance)->paramValue(999).ok());

    // A library that is missing, or has no entry.
    CHECK_FALSE(PluginLibrary::open(test::testPluginDir() + "/missing.so").ok());
    Result<std::shared_ptr<PluginLibrary>> notPlugin = PluginLibrary::open("libm.so.6");
    REQUIRE_FALSE(notPlugin.ok());
    CHECK_THAT(notPlugin.error().message,
               Catch::Matchers::Contains("expected the symbol segue_plugin_entry"));
}

TEST_CASE("PluginInstance: save, load, save gives the same bytes for every plug-in", "[plugins][host]") {
    PluginRegistry& registry = test::registryWithTestPlugins();
    std::mt19937_64 random(42);
    int withState = 0;
    for (const PluginInfo& info : seguePlugins(registry)) {
        DYNAMIC_SECTION(info.id) {
            Result<std::unique_ptr<PluginInstance>> a = registry.instantiate(info.id);
            REQUIRE(a.ok());
            Result<std::string> defaults = (*a)->saveState();
            REQUIRE(defaults.ok());
            if (defaults->empty()) {
                // Without segue.state/1: nothing to save, and nothing loads.
                CHECK_FALSE((*a)->loadState("anything").ok());
                continue;
            }
            ++withState;
            // Random values (whole for stepped parameters), set through segue.params/1 flush.
            std::vector<std::pair<uint32_t, double>> values;
            for (const ParamDesc& p : (*a)->params()) {
                std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
                values.emplace_back(p.id, p.stepped() ? std::round(u(random)) : u(random));
            }
            (*a)->setParams(values);
            Result<std::string> s1 = (*a)->saveState();
            REQUIRE(s1.ok());
            if (!values.empty()) CHECK(*s1 != *defaults);
            Result<std::unique_ptr<PluginInstance>> b = registry.instantiate(info.id);
            REQUIRE(b.ok());
            REQUIRE((*b)->loadState(*s1).ok());
            Result<std::string> s2 = (*b)->saveState();
            REQUIRE(s2.ok());
            CHECK(*s2 == *s1);
            for (const auto& [id, value] : values) {
                Result<double> got = (*b)->paramValue(id);
                REQUIRE(got.ok());
                CHECK(*got == value);
            }
            // And once more through an active instance (the values reach the audio side and come back).
            REQUIRE((*b)->activate(48000.0, 1, 256).ok());
            Result<std::string> s3 = (*b)->saveState();
            REQUIRE(s3.ok());
            CHECK(*s3 == *s1);
        }
    }
}

TEST_CASE("PluginInstance: garbage states are rejected and change nothing", "[plugins][host]") {
    PluginRegistry& registry = test::registryWithTestPlugins();
    std::mt19937_64 random(3);
    for (const PluginInfo& info : seguePlugins(registry)) {
        DYNAMIC_SECTION(info.id) {
            Result<std::unique_ptr<PluginInstance>> a = registry.instantiate(info.id);
            REQUIRE(a.ok());
            Result<std::string> good = (*a)->saveState();
            REQUIRE(good.ok());
            if (good->empty()) continue;
            // Must be rejected: empty, truncated, extended, zeros, random bytes, another plug-in's state.
            std::vector<std::string> garbage{"",
                                             "SGST",
                                             std::string(64, '\0'),
                                             good->substr(0, good->size() - 1),
                                             good->substr(0, good->size() / 2),
                                             *good + "x"};
            std::uniform_int_distribution<int> byte(0, 255);
            for (int i = 0; i < 8; ++i) {
                std::string g(size_t(1 + random() % 200), '\0');
                for (char& ch : g)
                    ch = char(byte(random));
                garbage.push_back(g);
            }
            for (const PluginInfo& other : seguePlugins(registry)) {
                if (other.id == info.id) continue;
                Result<std::unique_ptr<PluginInstance>> o = registry.instantiate(other.id);
                REQUIRE(o.ok());
                Result<std::string> s = (*o)->saveState();
                if (s.ok() && !s->empty()) garbage.push_back(*s);
            }
            for (const std::string& bytes : garbage) {
                INFO(bytes.size() << " bytes");
                Result<void> r = (*a)->loadState(bytes);
                REQUIRE_FALSE(r.ok());
                CHECK_THAT(r.error().message, Catch::Matchers::Contains("rejected the state"));
                Result<std::string> after = (*a)->saveState();
                REQUIRE(after.ok());
                CHECK(*after == *good); // a rejected load leaves the instance as it was
            }
            // One byte flipped anywhere: rejected, or (inside a parameter's value) a valid state that
            // then round-trips like any other. Never a crash.
            for (int i = 0; i < 32; ++i) {
                std::string g = *good;
                g[size_t(random() % g.size())] ^= char(1 + byte(random) % 255);
                if (!(*a)->loadState(g).ok()) continue;
                Result<std::string> again = (*a)->saveState();
                REQUIRE(again.ok());
                CHECK(again->size() == good->size());
                REQUIRE((*a)->loadState(*good).ok());
            }
        }
    }
}
