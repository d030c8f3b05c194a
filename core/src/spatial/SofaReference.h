#pragma once
// SofaReference: an HRTF data set as the file holds it, and the double-precision measures to compare
// binaural renders with it (private to core). It is the reference of the spatial tests and of `segue
// bench binaural`, kept apart from Hrtf.cpp's preparation on purpose: the raw HRIRs as libmysofa reads
// them, a resampler of its own (a Blackman-windowed sinc of 64 zero crossings each side, in double), the
// interaural cross-correlation ITD and third-octave band levels.
//
// Threads: [control] / [loader] (allocates); the measures are [any].

#include <string>
#include <vector>

namespace segue::spatial::reference {

struct RawMeasurement {
    int index = 0;           // in the file (SOFA dimension M)
    double azimuthDeg = 0.0; // SOFA spherical coordinates: azimuth positive to the left
    double elevationDeg = 0.0;
    double distanceMetres = 0.0;
    std::vector<double> ear[2]; // left, right (the receiver at +y is the left ear)
};

struct RawSofa {
    double sampleRate = 0.0;
    std::vector<RawMeasurement> measurements;
    // The measurement at (azimuth, elevation) in degrees, or nullptr.
    const RawMeasurement* at(double azimuthDeg, double elevationDeg) const;
};

// The file as libmysofa reads it (an empty set when it cannot be read).
RawSofa readRawSofa(const std::string& path);

// x(t), t in samples (fractional), through the windowed sinc cut off at `cutoff` of the rate (<= 0.5).
double sincAt(const std::vector<double>& x, double t, double cutoff = 0.5);
// x resampled from sourceRate to rate (upsampling or equal rates): y[n] = x(n sourceRate / rate).
std::vector<double> resampled(const std::vector<double>& x, double sourceRate, double rate, int frames);

// The ITD in samples of a pair: the lag of the interaural cross-correlation's peak within +-maxLag,
// refined by a parabola through the peak; positive when the right ear lags (the left hears it first).
double crossCorrelationItd(const std::vector<double>& left, const std::vector<double>& right, int maxLag);

// Energy (sum of squares).
double energy(const std::vector<double>& x);

// Levels in dB of the third-octave bands centred on 250 Hz .. 16 kHz (19 bands) of an impulse response
// at `rate`: the energy of its 4096-point DFT bins in each band.
std::vector<double> thirdOctaveLevelsDb(const std::vector<double>& ir, double rate);

} // namespace segue::spatial::reference
