// Validator test "state": the state round trip is byte-identical, garbage state is refused.
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

void testState(Context& c) {
    Harness a(c.path, c.id), b(c.path, c.id);
    Result<std::string> s1 = a.instance().saveState();
    if (!s1) fail(s1.error().message);
    if (s1->empty()) {
        c.note = "no state";
        return;
    }
    if (Result<void> r = b.instance().loadState(*s1); !r)
        fail("loading its own default state: " + r.error().message);
    Result<std::string> s2 = b.instance().saveState();
    if (!s2 || *s2 != *s1) fail("save, load, save of the defaults gives other bytes");
    // Random values.
    std::vector<std::pair<uint32_t, double>> values;
    for (const ParamDesc& p : a.instance().params()) {
        std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
        values.emplace_back(p.id, p.stepped() ? std::round(u(c.random)) : u(c.random));
    }
    a.instance().setParams(values);
    a.activate(48000.0, 512); // flushed values are applied on activation
    Result<std::string> s3 = a.instance().saveState();
    Harness d(c.path, c.id);
    if (!s3 || !d.instance().loadState(*s3)) fail("loading a state with random parameter values failed");
    Result<std::string> s4 = d.instance().saveState();
    if (!s4 || *s4 != *s3) fail("save, load, save with random parameter values gives other bytes");
    for (const auto& [id, v] : values) {
        Result<double> got = d.instance().paramValue(id);
        Result<double> want = a.instance().paramValue(id);
        if (!got || !want || *got != *want)
            fail("parameter " + std::to_string(id) + " did not survive the state");
    }
    // Garbage: nothing of it may be accepted, and the instance keeps working.
    Harness g(c.path, c.id);
    std::vector<std::string> garbage{"", std::string(1, '\0'), "garbage", std::string(7, '\xff')};
    std::uniform_int_distribution<int> byte(0, 255);
    for (int i = 0; i < 4 + c.strictness; ++i) {
        std::string r(size_t(1 + byte(c.random) * (1 + i * 8)), '\0');
        for (char& ch : r)
            ch = char(byte(c.random));
        garbage.push_back(r);
    }
    const size_t cuts = c.strictness >= 8 ? s3->size() : std::min<size_t>(s3->size(), 16);
    for (size_t i = 0; i < cuts; ++i)
        garbage.push_back(s3->substr(0, c.strictness >= 8 ? i : i * s3->size() / cuts));
    for (const std::string& bytes : garbage)
        if (g.instance().loadState(bytes))
            fail("accepted a garbage state of " + std::to_string(bytes.size()) + " bytes");
    g.activate(48000.0, 512);
    OutputCheck check;
    for (int i = 0; i < 8; ++i) {
        fillInput(g, Signal::Noise, 512, c.random);
        EventList events;
        if (g.instrument()) randomNotes(events, 512, c.random, 3);
        g.process(512, events, false);
        for (auto& o : g.out())
            check.add(o.data(), 512);
    }
    check.require("after garbage states");
    // Loading while active reaches the audio thread.
    if (!g.instance().loadState(*s3)) fail("loading a valid state while active failed");
    c.note = std::to_string(s3->size()) + " bytes";
}
} // namespace segue::plugins::validator
