// Validator tests "latency" and "tail": the declared latency and tail against the output.
//
// Threads: the test's child process.
#include "validator/ValidatorSupport.h"

namespace segue::plugins::validator {

void testLatency(Context& c) {
    Harness h(c.path, c.id);
    if (h.instrument()) {
        c.note = "not applicable (instrument)";
        return;
    }
    h.activate(48000.0, 64);
    const uint32_t declared = h.instance().latencyFrames();
    const int64_t total = int64_t(declared) + 4096;
    std::vector<float> y;
    for (int64_t done = 0; done < total; done += 64) {
        for (auto& ch : h.in())
            std::fill(ch.begin(), ch.end(), 0.0f);
        if (done == 0)
            for (auto& ch : h.in())
                ch[0] = 0.5f;
        EventList none;
        h.process(64, none, done != 0);
        y.insert(y.end(), h.out()[0].begin(), h.out()[0].begin() + 64);
    }
    float peak = 0.0f;
    for (float v : y)
        peak = std::max(peak, std::isfinite(v) ? std::fabs(v) : 1e30f);
    if (!(peak > 0.0f) || peak >= 1e30f)
        fail(peak >= 1e30f ? "NaN or Inf in the impulse response" : "no output for an impulse");
    size_t measured = 0;
    while (measured < y.size() && std::fabs(y[measured]) <= 1e-3f * peak)
        ++measured;
    if (measured != declared)
        fail("declared latency " + std::to_string(declared) + " frames, measured impulse delay " +
             std::to_string(measured));
    c.note = std::to_string(declared) + " frames";
}

void testTail(Context& c) {
    Harness h(c.path, c.id);
    const double rate = 48000.0;
    h.activate(rate, 512);
    uint32_t tail = h.instance().tailFrames();
    if (tail == SEGUE_TAIL_INFINITE) {
        c.note = "infinite tail declared";
        return;
    }
    // Half a second of signal (noise, or notes for an instrument), then silence.
    for (int b = 0; b < int(rate / 2 / 512); ++b) {
        fillInput(h, Signal::Noise, 512, c.random);
        EventList events;
        if (h.instrument() && b == 0)
            for (int n = 0; n < 4; ++n)
                events.midi(0, 0x90, uint8_t(48 + 5 * n), 100);
        h.process(512, events, false);
    }
    tail = h.instance().tailFrames();
    EventList release;
    if (h.instrument()) { // instruments: the release after all notes off counts as the tail (10 s at most)
        release.midi(0, 0xB0, 123, 0);
        tail = std::max<uint32_t>(tail, uint32_t(10 * rate));
    }
    int64_t silentFrames = 0, sleptAt = -1;
    float latePeak = 0.0f;
    const int64_t limit = int64_t(tail) + 4 * 512;
    while (silentFrames < limit) {
        fillInput(h, Signal::Silence, 512, c.random);
        EventList none;
        const segue_process_status s = h.process(512, silentFrames == 0 ? release : none, true);
        for (auto& o : h.out())
            for (int i = 0; i < 512; ++i)
                if (silentFrames + i >= int64_t(tail)) latePeak = std::max(latePeak, std::fabs(o[size_t(i)]));
        silentFrames += 512;
        if (s == SEGUE_PROCESS_SLEEP) {
            sleptAt = silentFrames;
            break;
        }
    }
    if (latePeak > 1e-5f)
        fail("output at " + fmt(20 * std::log10(latePeak)) + " dBFS after the declared tail of " +
             std::to_string(tail) + " frames");
    if (sleptAt < 0)
        fail("did not return SEGUE_PROCESS_SLEEP within the tail (" + std::to_string(tail) +
             " frames) + 4 blocks");
    c.note = "tail " + std::to_string(tail) + " frames, asleep after " + std::to_string(sleptAt);
}
} // namespace segue::plugins::validator
