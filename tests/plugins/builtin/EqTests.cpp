// org.segue.eq: the measured response (impulse response, DFT) matches the analytic one of its sections,
// and a bell's gain at its centre is the setting.
#include "BuiltinTestSupport.h"
#include "segue/core/dsp/Svf.h"

#include <complex>
#include <numbers>

using namespace segue;
using namespace segue::test;

namespace {

constexpr double kRate = 48000.0;

// The response of `ir` at `hz` (DFT at one frequency).
double measuredDb(const std::vector<float>& ir, double hz) {
    std::complex<double> sum = 0.0;
    const double w = 2.0 * std::numbers::pi * hz / kRate;
    for (size_t n = 0; n < ir.size(); ++n)
        sum += double(ir[n]) * std::polar(1.0, -w * double(n));
    return toDb(std::abs(sum));
}

std::vector<float> impulseResponse(ActiveBuiltin& b, size_t frames) {
    std::vector<std::vector<float>> in(2, std::vector<float>(frames, 0.0f));
    in[0][0] = in[1][0] = 1.0f;
    return b.runner->run(in, 512)[0];
}

} // namespace

TEST_CASE("eq: a bell has its gain at the centre frequency within 0.1 dB", "[plugins][builtin][eq]") {
    for (double gainDb : {-12.0, 6.0, 18.0}) {
        ActiveBuiltin b = activeBuiltin("org.segue.eq",
                                        {{"peak2_hz", 1000.0}, {"peak2_gain_db", gainDb}, {"peak2_q", 2.0}});
        const std::vector<float> ir = impulseResponse(b, 32768);
        INFO("gain " << gainDb << " dB");
        CHECK(std::fabs(measuredDb(ir, 1000.0) - gainDb) < 0.1);
        // An octave away, the bell has fallen off: well under half its gain.
        CHECK(std::fabs(measuredDb(ir, 4000.0)) < 0.25 * std::fabs(gainDb));
    }
}

TEST_CASE("eq: the measured response of all five bands matches the analytic one within 0.05 dB",
          "[plugins][builtin][eq]") {
    const std::vector<std::pair<std::string, double>> settings{
        {"low_shelf_hz", 120.0},   {"low_shelf_gain_db", 6.0},   {"low_shelf_q", 0.7071067811865476},
        {"peak1_hz", 350.0},       {"peak1_gain_db", -9.0},      {"peak1_q", 1.5},
        {"peak2_hz", 1800.0},      {"peak2_gain_db", 4.0},       {"peak2_q", 0.8},
        {"peak3_hz", 6000.0},      {"peak3_gain_db", -3.0},      {"peak3_q", 4.0},
        {"high_shelf_hz", 9000.0}, {"high_shelf_gain_db", -6.0}, {"high_shelf_q", 0.7071067811865476},
        {"output_gain_db", -2.0}};
    ActiveBuiltin b = activeBuiltin("org.segue.eq", settings);
    const std::vector<float> ir = impulseResponse(b, 65536);
    const std::array<dsp::SvfShape, 5> shapes{dsp::SvfShape::LowShelf, dsp::SvfShape::Bell,
                                              dsp::SvfShape::Bell, dsp::SvfShape::Bell,
                                              dsp::SvfShape::HighShelf};
    double worst = 0.0, worstHz = 0.0;
    for (int i = 0; i <= 60; ++i) {
        const double hz = 20.0 * std::pow(1000.0, i / 60.0);
        std::complex<double> h = std::pow(10.0, -2.0 / 20.0);
        for (int band = 0; band < 5; ++band)
            h *= dsp::svfResponse(dsp::svfDesign(shapes[size_t(band)], settings[size_t(3 * band)].second,
                                                 settings[size_t(3 * band + 2)].second,
                                                 settings[size_t(3 * band + 1)].second, kRate),
                                  hz, kRate);
        const double error = std::fabs(measuredDb(ir, hz) - toDb(std::abs(h)));
        if (error > worst) worst = error, worstHz = hz;
    }
    INFO("worst error " << worst << " dB at " << worstHz << " Hz");
    CHECK(worst < 0.05);
    // A low shelf has half its gain at its frequency, all of it far below.
    ActiveBuiltin shelf =
        activeBuiltin("org.segue.eq", {{"low_shelf_hz", 200.0}, {"low_shelf_gain_db", 8.0}});
    const std::vector<float> shelfIr = impulseResponse(shelf, 65536);
    CHECK(std::fabs(measuredDb(shelfIr, 200.0) - 4.0) < 0.1);
    CHECK(std::fabs(measuredDb(shelfIr, 20.0) - 8.0) < 0.2);
    CHECK(std::fabs(measuredDb(shelfIr, 5000.0)) < 0.1);
}
