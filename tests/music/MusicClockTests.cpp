// The music clock: closed-form beat and bar positions, the rounding rule, tempo ramps and meters.
#include "segue/music/MusicClock.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace segue::music;

namespace {
// The rounding rule in exact integer arithmetic for a constant integer tempo: ceil(k * 60 * rate / bpm).
int64_t exactBeatFrame(int64_t k, int rate, int bpm) {
    const int64_t num = k * 60 * int64_t(rate);
    return num >= 0 ? (num + bpm - 1) / bpm : -((-num) / bpm);
}
} // namespace

TEST_CASE("constant tempo: the frame of every beat follows the rounding rule exactly", "[music][clock]") {
    for (int rate : {44100, 48000, 96000}) {
        for (int bpm : {120, 123, 97, 137}) {
            const MusicClock clock(TempoMap::constant(bpm), MeterMap::simple(4, 4), rate);
            for (int64_t k = -8; k < 200000; k += 7) {
                const int64_t expected = exactBeatFrame(k, rate, bpm);
                REQUIRE(clock.frameOfBeat(double(k)) == expected);
                REQUIRE(clock.nextBeatFrame(expected) == expected);
                REQUIRE(clock.nextBeatFrame(expected + 1) == exactBeatFrame(k + 1, rate, bpm));
            }
        }
    }
}

TEST_CASE("an anchored clock hours into the music has no drift", "[music][clock]") {
    const int rate = 48000;
    const int64_t anchor = int64_t(rate) * 3600 * 30; // 30 hours
    const MusicClock clock(TempoMap::constant(123.0), MeterMap::simple(4, 4), rate, anchor, 0.0);
    for (int64_t k = 0; k < 5000; ++k) REQUIRE(clock.frameOfBeat(double(k)) == anchor + exactBeatFrame(k, rate, 123));
    CHECK(clock.beatAt(anchor + exactBeatFrame(4000, rate, 123)) == Approx(4000.0).margin(1e-6));
    CHECK(clock.nextBarFrame(anchor + 1) == anchor + exactBeatFrame(4, rate, 123));
    CHECK(clock.nextBarFrame(anchor + 1, 2) == anchor + exactBeatFrame(8, rate, 123));
}

TEST_CASE("tempo ramps are closed form: 8 beats from 100 to 140 bpm take exactly 4 s", "[music][clock]") {
    auto map = TempoMap::create({TempoPoint{0.0, 100.0, 140.0, 8.0}, TempoPoint{16.0, 90.0}});
    REQUIRE(map.ok());
    CHECK(double(map->secondsAtBeat(8.0)) == Approx(4.0).epsilon(1e-15));
    CHECK(double(map->secondsAtBeat(16.0)) == Approx(4.0 + 8.0 * 60.0 / 140.0).epsilon(1e-15));
    CHECK(double(map->secondsAtBeat(20.0)) == Approx(4.0 + 8.0 * 60.0 / 140.0 + 4.0 * 60.0 / 90.0).epsilon(1e-15));
    CHECK(map->bpmAtBeat(8.0) == Approx(140.0));
    for (double b = -2.0; b < 30.0; b += 0.37) CHECK(double(map->beatAtSeconds(map->secondsAtBeat(b))) == Approx(b).margin(1e-12));
    // Halfway through the ramp in time (2 s) the tempo is 120 bpm and the beat is (100*2 + 5*2^2)/60.
    CHECK(double(map->beatAtSeconds(2.0)) == Approx(220.0 / 60.0).epsilon(1e-15));
    CHECK(map->bpmAtBeat(220.0 / 60.0) == Approx(120.0));
    CHECK(!TempoMap::create({TempoPoint{1.0, 100.0}}).ok());
    CHECK(!TempoMap::create({TempoPoint{0.0, 100.0, 140.0, 8.0}, TempoPoint{4.0, 90.0}}).ok());
}

TEST_CASE("meters: bars and beats in bars across a meter change", "[music][clock]") {
    auto meter = MeterMap::create({MeterPoint{0, 7, 8}, MeterPoint{2, 3, 4}});
    REQUIRE(meter.ok());
    CHECK(meter->beatOfBar(1) == 7.0);
    CHECK(meter->beatOfBar(3) == 17.0);
    const BarPosition p = meter->positionAtBeat(15.5);
    CHECK(p.bar == 2);
    CHECK(p.beatInBar == Approx(1.5));
    CHECK(p.beatsPerBar == 3);
    const MusicClock clock(TempoMap::constant(120.0), *meter, 48000);
    CHECK(clock.frameOfBar(3) == 17 * 24000);
    CHECK(clock.nextBarFrame(7 * 24000 + 1) == 14 * 24000);
    CHECK(clock.nextGridFrame(1, 1.5) == 36000);
}

TEST_CASE("the landing tolerance: exact landings stay on their frame", "[music][clock]") {
    CHECK(MusicClock::roundFrame(100.0L) == 100);
    CHECK(MusicClock::roundFrame(100.0L + 1e-9L) == 100);
    CHECK(MusicClock::roundFrame(100.0L - 1e-9L) == 100);
    CHECK(MusicClock::roundFrame(100.001L) == 101);
    CHECK(MusicClock::roundFrame(-0.5L) == 0);
}
