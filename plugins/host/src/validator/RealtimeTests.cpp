// Validator test "realtime": no allocation, lock or I/O inside process().
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

void testRealtime(Context& c) {
    if (!rt::g_interposed.load()) {
        c.note = "not checked: this program does not interpose malloc";
        return;
    }
    Harness h(c.path, c.id);
    h.activate(48000.0, 4096);
    std::vector<ParamDesc> params = h.instance().params();
    const long allocations = rt::g_allocations.load(), locks = rt::g_locks.load();
    for (int b = 0; b < 20 + 10 * c.strictness; ++b) {
        const uint32_t frames = randomBlock(c.random, 4096);
        fillInput(h, b % 3 == 2 ? Signal::Silence : Signal::Noise, frames, c.random);
        EventList events;
        events.events.reserve(64);
        randomNotes(events, frames, c.random, 4);
        for (int i = 0; i < 4 && !params.empty(); ++i) {
            const ParamDesc& p = params[size_t(c.random() % params.size())];
            std::uniform_real_distribution<double> u(p.minValue, p.maxValue);
            events.param(uint32_t(c.random() % frames), p.id, u(c.random));
        }
        events.sort();
        h.process(frames, events, b % 3 == 2);
    }
    const long a = rt::g_allocations.load() - allocations, l = rt::g_locks.load() - locks;
    if (a > 0 || l > 0)
        fail(std::to_string(a) + " allocations and " + std::to_string(l) + " lock calls inside process()");
}
} // namespace segue::plugins::validator
