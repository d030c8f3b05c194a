// Validator test "process": rates, block sizes and signals (denormals among them), finite output.
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

void testProcess(Context& c) {
    const uint32_t maxFrames = c.strictness >= 4 ? 8192 : 1024;
    for (double rate : ratesFor(c.strictness)) {
        Harness h(c.path, c.id);
        h.activate(rate, maxFrames);
        for (Signal s : {Signal::Silence, Signal::Noise, Signal::Impulses, Signal::Denormals}) {
            const int64_t total = int64_t(rate * secondsPerRun(c.strictness));
            OutputCheck check;
            for (int64_t done = 0; done < total;) {
                const uint32_t frames = randomBlock(c.random, maxFrames);
                fillInput(h, s, frames, c.random);
                EventList events;
                if (h.instrument()) randomNotes(events, frames, c.random, s == Signal::Silence ? 0 : 3);
                const bool silent = s == Signal::Silence;
                h.process(frames, events, silent, done);
                for (auto& ch : h.out())
                    check.add(ch.data(), frames);
                done += frames;
            }
            check.require(std::string(signalName(s)) + " at " + fmt(rate, 6) + " Hz");
        }
    }
}
} // namespace segue::plugins::validator
