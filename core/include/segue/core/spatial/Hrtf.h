#pragma once
// Hrtf: a head-related transfer function data set (a SOFA file, AES69), prepared for binaural rendering
// at the engine's rate: for any direction, a left and a right filter interpolated between the measured
// directions, each split into an onset-aligned filter and a delay (docs/spatial.md, "Binaural").
//
// Model. Every measured head-related impulse response h (one per direction and ear) is
//   h(t) = g(t - d),
// where d is its onset delay (fractional, in engine frames) less the lead kept before the onset, and g is
// the onset-aligned filter, truncated to filterFrames taps. Aligned filters of neighbouring directions
// line up, so interpolating them does not comb; the delays (hence the interaural time difference, ITD)
// are interpolated separately. The common delay of the data set (the earliest start over every
// measurement and ear: the measurement distance and the measuring system's latency) is removed, so the
// earlier ear of a source on the side has a delay near 0.
//
// Loading ([loader] or [control]; allocates):
//   - the file is read and checked by libmysofa (AES69 SimpleFreeFieldHRIR); positions in spherical or
//     Cartesian coordinates, relative to the listener's position, view and up vectors;
//   - only the measurements at one distance are used: the distance with the most measurements (ties: the
//     larger); the others (near-field sets) are ignored, and BinauralRenderer models near field itself;
//   - when the data set's rate differs from the engine's, the HRIRs are resampled with Segue's own sinc
//     resampler (Interpolation.h, the Sinc tier: Kaiser-windowed sinc, 32 taps at unit step, its cutoff
//     following the step when the engine rate is lower); the same resampler shifts them by the fractional
//     part of their onset;
//   - onsets: the first crossing of 10 % of the response's peak, linearly interpolated between samples
//     (at the engine rate), less kLeadSeconds (0.1 ms) so the band-limited onset is kept whole;
//   - each aligned filter is stored at kDelayPhases (16) fractional shifts (0, 1/16 .. 15/16 frame), so a
//     renderer applies a fractional delay exactly by choosing the phase and a whole-frame delay line:
//     the ITD is rendered to 1/32 frame (0.65 us at 48 kHz), with no interpolator on the signal path.
//     Memory: measurements x 2 ears x 16 phases x filterFrames floats (11.6 MB for MIT KEMAR, 128 taps).
//
// Interpolation: barycentric over the triangle of measured directions that contains the direction. The
// triangles are the convex hull of the measured unit directions (a spherical Delaunay triangulation:
// nearest neighbours, no long thin triangles where the grid allows). Weights are those of the point
// where the direction's ray meets the flat triangle, so they are exactly 1, 0, 0 at a measured direction
// and continuous everywhere. A gap in the measurements (MIT KEMAR has none below -40 degrees) is closed
// by a virtual measurement at its centre: the mean of the aligned filters and delays around its rim,
// with their mean energy. The interpolated filter of each ear is scaled so that its energy is the
// barycentric mean of the three measured filters' energies (energy-preserving interpolation).
//
// libmysofa also offers a lookup (a k-d tree for the nearest measurement) and an interpolation (inverse
// distance weights of the nearest neighbour's grid neighbours, on the raw HRIRs with their delays in
// them). Segue uses neither: raw-HRIR interpolation combs (the onsets differ by up to a millisecond), and
// its neighbourhood is not a partition of the sphere, so weights jump where the neighbour set changes.
//
// Directions are in the listener's frame, in Segue's coordinates (Vec3.h: right-handed, +X right, +Y up,
// -Z forward). Azimuth (from straight ahead, positive to the left) and elevation (positive up) are the
// same angles as SOFA's spherical coordinates (x forward, y left, z up), so a SOFA position (azimuth a,
// elevation e) is the Segue direction {-sin a cos e, sin e, -cos a cos e}.
//
// Threads: load() on [loader] or [control]; the Hrtf is immutable afterwards, and every other function
// is [any], noexcept and allocation-free, so voices on the audio thread share one Hrtf.

#include "segue/core/Error.h"
#include "segue/core/spatial/Vec3.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace segue::spatial {

enum class Ear : uint8_t { Left, Right };

struct HrtfConfig {
    int sampleRate = 48000; // the engine's rate: 8000 .. 192000
    // Taps of each aligned filter: a multiple of 8 in 8 .. 512 (128 at 48 kHz = 2.67 ms).
    int filterFrames = 128;
};

// The barycentric weights of a direction: three measurements (indices into the prepared set, which
// may include virtual ones; see Hrtf::measurementCount) and weights that sum to 1, each >= 0.
struct HrtfWeights {
    std::array<int, 3> measurement{};
    std::array<double, 3> weight{};
};

class Hrtf {
public:
    static constexpr double kLeadSeconds = 1e-4;  // kept before each detected onset
    static constexpr double kOnsetFraction = 0.1; // onset: first crossing of this fraction of the peak
    static constexpr int kDelayPhases = 16;       // fractional shifts stored per aligned filter

    // [loader] / [control] Loads and prepares a SOFA file. Errors name the file and what is wrong:
    // FileNotFound, FileUnreadable (a directory, no permission), UnsupportedFormat (not SOFA, or a SOFA
    // convention other than free-field HRIRs), CorruptFile (a value that cannot be: no measurements, one
    // receiver, NaN samples, directions that do not surround the listener), InvalidArgument (config).
    static Result<std::shared_ptr<const Hrtf>> load(const std::string& path, const HrtfConfig& config);

    // ---- the data set [any] ----
    const std::string& path() const noexcept { return m_path; }
    int sampleRate() const noexcept { return m_sampleRate; }            // the engine rate it was prepared for
    double dataSampleRate() const noexcept { return m_dataRate; }       // the SOFA file's rate
    double distanceMetres() const noexcept { return m_distanceMetres; } // of the measurements used
    int filterFrames() const noexcept { return m_filterFrames; }
    int leadFrames() const noexcept { return m_leadFrames; }
    // The common delay removed from every measurement, in engine frames (the raw data's earliest start).
    double removedDelayFrames() const noexcept { return m_removedDelayFrames; }
    // The largest delay of any measurement and ear, in engine frames (a renderer's delay line bound).
    double maxDelayFrames() const noexcept { return m_maxDelayFrames; }
    // Measurements: the data set's own (those at the distance used, duplicates merged) first, then the
    // virtual ones that close gaps.
    int measurementCount() const noexcept { return int(m_directions.size()); }
    int measuredCount() const noexcept { return m_measuredCount; }
    // The index of this measurement in the SOFA file (M dimension), or -1 for a virtual one.
    int sofaIndex(int measurement) const noexcept { return m_sofaIndex[size_t(measurement)]; }
    // Unit direction of a measurement, Segue coordinates.
    const Vec3& direction(int measurement) const noexcept { return m_directions[size_t(measurement)]; }
    // The triangles of the interpolation (indices of measurements), outward-oriented.
    const std::vector<std::array<int, 3>>& triangles() const noexcept { return m_triangles; }

    // ---- one measurement [any] ----
    // The delay of a measurement's ear, in engine frames (common delay removed), and its aligned filter
    // shifted later by phase / kDelayPhases frames (filterFrames taps), and that filter's energy.
    double delayFrames(int measurement, Ear ear) const noexcept {
        return m_delays[size_t(measurement) * 2 + size_t(ear)];
    }
    const float* alignedFilter(int measurement, Ear ear, int phase = 0) const noexcept {
        return m_filters.data() + filterOffset(measurement, ear, phase);
    }
    double alignedEnergy(int measurement, Ear ear, int phase = 0) const noexcept {
        return m_energies[filterOffset(measurement, ear, phase) / size_t(m_filterFrames)];
    }

    // ---- any direction [any], noexcept, no allocation ----
    // The barycentric weights of a direction (any non-zero vector; a zero vector means straight ahead).
    HrtfWeights weights(const Vec3& direction) const noexcept;

    // The interpolated, energy-normalised filter of one ear for `w`, with the fractional part of its
    // delay applied: playing the signal delayed by `wholeDelayFrames` through taps[0, filterFrames)
    // renders the interpolated HRIR, to the phase quantisation of 1/32 frame. Returns the exact
    // (unquantised) interpolated delay in frames; `gain` scales the taps (near field, BinauralRenderer).
    double earFilter(const HrtfWeights& w, Ear ear, double gain, float* taps,
                     int& wholeDelayFrames) const noexcept;

    // Both ears' onset-aligned filters (phase 0, not shifted) and fractional delays for a direction.
    struct Pair {
        double delayLeftFrames = 0.0, delayRightFrames = 0.0;
        // The interaural time difference in frames: positive when the left ear hears the source first
        // (a source on the left), as delayRight - delayLeft.
        double itdFrames() const noexcept { return delayRightFrames - delayLeftFrames; }
    };
    // left and right receive filterFrames taps each.
    Pair interpolate(const Vec3& direction, float* left, float* right) const noexcept;

    // [any] The Segue direction of azimuth / elevation in radians (azimuth positive to the left).
    static Vec3 directionFromAngles(double azimuthRad, double elevationRad) noexcept;

private:
    Hrtf() = default;
    friend struct HrtfBuilder;

    size_t filterOffset(int measurement, Ear ear, int phase) const noexcept {
        return ((size_t(measurement) * 2 + size_t(ear)) * kDelayPhases + size_t(phase)) *
               size_t(m_filterFrames);
    }
    int findTriangle(const Vec3& q) const noexcept;
    double interpolatedDelay(const HrtfWeights& w, Ear ear) const noexcept;
    // taps = gain x the energy-normalised blend of the three measurements' filters at `phase`.
    void blend(const HrtfWeights& w, Ear ear, int phase, double gain, float* taps) const noexcept;

    // Immutable after load.
    std::string m_path;
    int m_sampleRate = 0;
    double m_dataRate = 0.0;
    double m_distanceMetres = 0.0;
    int m_filterFrames = 0;
    int m_leadFrames = 0;
    double m_removedDelayFrames = 0.0;
    double m_maxDelayFrames = 0.0;
    int m_measuredCount = 0;
    std::vector<Vec3> m_directions;
    std::vector<int> m_sofaIndex;
    std::vector<double> m_delays;   // [measurement][ear]
    std::vector<float> m_filters;   // [measurement][ear][phase][tap]
    std::vector<double> m_energies; // [measurement][ear][phase]
    std::vector<std::array<int, 3>> m_triangles;
    std::vector<std::array<int, 3>> m_neighbours;   // across edge (v[i], v[i+1])
    std::vector<std::array<Vec3, 3>> m_edgeNormals; // v[i] x v[i+1]: inside when q . n >= 0
    std::vector<int> m_startTriangle;               // coarse table: azimuth x elevation cells
};

} // namespace segue::spatial
