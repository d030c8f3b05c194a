#pragma once
// The accuracy half of the binaural bench (BenchBinaural.cpp): Segue's renderer against its own model in
// double precision, and Segue's and OpenAL Soft's HRTF renders against the measured data set.
//
// Threads: [control].

#include "segue/core/spatial/Hrtf.h"
#include "spatial/SofaReference.h"

#include <functional>
#include <memory>
#include <vector>

namespace segue::cli {

// The relative error energy (dB) of BinauralRenderer against the same model computed in double: the
// weights, the blend of the measured filters, the energy normalisation, the near-field gains, the
// convolution and the crossfade in double, from the same prepared filter tables and the same phase and
// whole-delay choices. Workload: white noise, a source circling at 20 degrees up and closing in from
// 1.4 m to 0.3 m over `frames` frames, a new target every 128 frames crossfaded over 128.
double modelErrorDb(const std::shared_ptr<const spatial::Hrtf>& hrtf, int frames);

// A renderer's impulse response (left, right) at a direction (Segue coordinates, 1 m or more).
using ImpulseResponse = std::function<bool(const spatial::Vec3&, std::vector<double>&, std::vector<double>&)>;

// Against the measured data: at the measured directions with |elevation| <= 40 degrees (where OpenAL
// Soft's default set has the same grid as MIT KEMAR), every `stride`-th one, each renderer's impulse
// response against the SOFA file's own HRIR (resampled to 48 kHz in double, full length):
//   ITD error  |ITD - ITD_data|, both by interaural cross-correlation, in frames;
//   ILD error  |ILD - ILD_data|, broadband energy ratios, in dB;
//   spectrum   each ear's third-octave levels (250 Hz .. 16 kHz) minus the data's, less the mean of that
//              difference over every direction (a direction-independent equalisation: OpenAL's set is
//              diffuse-field equalised and normalised differently, Segue's is truncated), as the RMS
//              over directions, ears and bands, in dB.
struct SofaAccuracy {
    bool ran = false;
    int directions = 0;
    double itdMeanFrames = 0.0, itdMaxFrames = 0.0;
    double ildMeanDb = 0.0, ildMaxDb = 0.0;
    double spectralRmsDb = 0.0, spectralMaxDb = 0.0; // max: the worst direction's RMS
    double itdAt90Frames = 0.0;                      // the renderer's ITD of a source at the left
};
SofaAccuracy accuracyAgainstSofa(const spatial::reference::RawSofa& raw, int stride,
                                 const ImpulseResponse& ir);

} // namespace segue::cli
