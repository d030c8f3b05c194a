// Hrtf: loading a SOFA file through libmysofa and preparing its HRIRs (Hrtf.h).
#include "segue/core/spatial/Hrtf.h"

#include "SphereTriangulation.h"

#include "segue/core/Interpolation.h"

#include <mysofa.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>

namespace segue::spatial {

namespace {

constexpr double kGapRadiusDeg = 25.0; // a hull face wider than this (circumradius) is a gap
constexpr int kStartCellsAzimuth = 36, kStartCellsElevation = 18;

const char* mysofaErrorName(int err) {
    switch (err) {
    case MYSOFA_INTERNAL_ERROR:
        return "an internal error of libmysofa";
    case MYSOFA_INVALID_FORMAT:
        return "not a SOFA file, or a truncated one (no readable HDF5 container with SOFA attributes)";
    case MYSOFA_UNSUPPORTED_FORMAT:
        return "an HDF5 feature libmysofa does not read";
    case MYSOFA_NO_MEMORY:
        return "out of memory";
    case MYSOFA_READ_ERROR:
        return "a read error (truncated or damaged file)";
    case MYSOFA_INVALID_ATTRIBUTES:
        return "attributes that are not SOFA SimpleFreeFieldHRIR's";
    case MYSOFA_INVALID_DIMENSIONS:
        return "dimensions that do not match the SOFA convention";
    case MYSOFA_INVALID_DIMENSION_LIST:
        return "a variable whose dimension list is not SOFA's";
    case MYSOFA_INVALID_COORDINATE_TYPE:
        return "a coordinate type other than cartesian or spherical";
    case MYSOFA_ONLY_EMITTER_WITH_ECI_SUPPORTED:
        return "emitter positions other than one per set";
    case MYSOFA_ONLY_DELAYS_WITH_IR_OR_MR_SUPPORTED:
        return "Data.Delay with unsupported dimensions";
    case MYSOFA_ONLY_THE_SAME_SAMPLING_RATE_SUPPORTED:
        return "more than one sampling rate";
    case MYSOFA_RECEIVERS_WITH_RCI_SUPPORTED:
        return "ReceiverPosition with dimensions other than R,C,I";
    case MYSOFA_RECEIVERS_WITH_CARTESIAN_SUPPORTED:
        return "ReceiverPosition not in cartesian coordinates";
    case MYSOFA_INVALID_RECEIVER_POSITIONS:
        return "receivers that are not a left and a right ear";
    case MYSOFA_ONLY_SOURCES_WITH_MC_SUPPORTED:
        return "SourcePosition with dimensions other than M,C";
    default:
        return "an unknown libmysofa error";
    }
}

struct SofaDeleter {
    void operator()(MYSOFA_HRTF* h) const noexcept { mysofa_free(h); }
};

Vec3 triple(const MYSOFA_ARRAY& a, unsigned index, unsigned count) {
    // A variable of dimensions I,C (one triple) or M,C (one per measurement).
    const unsigned i = a.elements >= 3 * count ? index : 0;
    if (a.elements < 3 * (i + 1)) return {};
    return {a.values[3 * i], a.values[3 * i + 1], a.values[3 * i + 2]};
}

} // namespace

// Builds a prepared Hrtf from a loaded SOFA data set; a friend of Hrtf.
struct HrtfBuilder {
    const std::string& path;
    const HrtfConfig& config;
    MYSOFA_HRTF& sofa;
    Hrtf& out;

    Error fail(ErrorCode code, const std::string& what) const { return makeError(code, path + ": " + what); }

    struct Raw {
        int sofaIndex;
        Vec3 direction;
        const float* ir[2];  // left, right
        double sofaDelay[2]; // Data.Delay, data-rate samples
    };

    Result<std::vector<Raw>> measurements() const {
        const unsigned M = sofa.M, R = sofa.R, N = sofa.N;
        if (M == 0) return fail(ErrorCode::CorruptFile, "SOFA dimension M: no measurements");
        if (R != 2)
            return fail(ErrorCode::UnsupportedFormat,
                        "SOFA dimension R: expected 2 receivers (the ears), found " + std::to_string(R));
        if (N < 8) return fail(ErrorCode::CorruptFile, "Data.IR: " + std::to_string(N) + " samples per HRIR");
        if (sofa.DataIR.elements != M * R * N)
            return fail(ErrorCode::CorruptFile,
                        "Data.IR: " + std::to_string(sofa.DataIR.elements) +
                            " values, expected M x R x N = " + std::to_string(M * R * N));
        // The listener's frame: view (forward), up, left = up x forward (SOFA: x forward, y left, z up).
        const Vec3 view = triple(sofa.ListenerView, 0, M), up = triple(sofa.ListenerUp, 0, M);
        const Vec3 forward = length(view) > 0.0 ? normalized(view) : Vec3{1.0, 0.0, 0.0};
        Vec3 upward = length(up) > 0.0 ? up : Vec3{0.0, 0.0, 1.0};
        upward = normalized(upward - forward * dot(forward, upward));
        if (length(upward) == 0.0)
            return fail(ErrorCode::CorruptFile, "ListenerUp: parallel to ListenerView");
        const Vec3 left = cross(upward, forward);
        // Which receiver is the left ear: the one further along the listener's left.
        const Vec3 r0 = triple(sofa.ReceiverPosition, 0, 2), r1 = triple(sofa.ReceiverPosition, 1, 2);
        const double y0 = dot(r0, left), y1 = dot(r1, left);
        if (!(std::fabs(y0 - y1) > 1e-6))
            return fail(ErrorCode::CorruptFile,
                        "ReceiverPosition: the two receivers are not left and right of the listener");
        const int leftReceiver = y0 > y1 ? 0 : 1;

        std::vector<Raw> raw;
        std::vector<double> distances;
        for (unsigned m = 0; m < M; ++m) {
            const Vec3 p = triple(sofa.SourcePosition, m, M) - triple(sofa.ListenerPosition, m, M);
            const Vec3 local{dot(p, forward), dot(p, left), dot(p, upward)};
            const double distance = length(local);
            if (!std::isfinite(distance) || distance <= 0.0)
                return fail(ErrorCode::CorruptFile, "SourcePosition: measurement " + std::to_string(m) +
                                                        " is at the listener's position (or not finite)");
            Raw r{int(m), normalized(Vec3{-local.y, local.z, -local.x}), {}, {}};
            for (int ear = 0; ear < 2; ++ear) {
                const unsigned receiver = unsigned(ear == 0 ? leftReceiver : 1 - leftReceiver);
                r.ir[ear] = sofa.DataIR.values + (size_t(m) * R + receiver) * N;
                // Data.Delay: I,R (one per receiver) or M,R.
                const MYSOFA_ARRAY& d = sofa.DataDelay;
                const size_t at = d.elements >= M * R ? size_t(m) * R + receiver : receiver;
                r.sofaDelay[ear] = at < d.elements ? double(d.values[at]) : 0.0;
                if (!std::isfinite(r.sofaDelay[ear]) || r.sofaDelay[ear] < 0.0)
                    return fail(ErrorCode::CorruptFile, "Data.Delay: measurement " + std::to_string(m) +
                                                            " has a delay of " +
                                                            std::to_string(r.sofaDelay[ear]) + " samples");
                double energy = 0.0;
                for (unsigned n = 0; n < N; ++n) {
                    const double v = r.ir[ear][n];
                    if (!std::isfinite(v))
                        return fail(ErrorCode::CorruptFile, "Data.IR: measurement " + std::to_string(m) +
                                                                " receiver " + std::to_string(receiver) +
                                                                " has a non-finite sample at " +
                                                                std::to_string(n));
                    energy += v * v;
                }
                if (energy == 0.0)
                    return fail(ErrorCode::CorruptFile, "Data.IR: measurement " + std::to_string(m) +
                                                            " receiver " + std::to_string(receiver) +
                                                            " is silent");
            }
            raw.push_back(r);
            distances.push_back(distance);
        }
        // One distance: the centimetre bucket with the most measurements (ties: the farther).
        std::map<long, int> buckets;
        for (const double d : distances)
            ++buckets[std::lround(d * 100.0)];
        long best = buckets.begin()->first;
        for (const auto& [key, count] : buckets)
            if (count >= buckets[best]) best = key;
        std::vector<Raw> used;
        double distanceSum = 0.0;
        for (size_t i = 0; i < raw.size(); ++i) {
            if (std::lround(distances[i] * 100.0) != best) continue;
            bool duplicate = false;
            for (const Raw& u : used)
                duplicate = duplicate || dot(u.direction, raw[i].direction) > 1.0 - 1e-12;
            if (duplicate) continue;
            used.push_back(raw[i]);
            distanceSum += distances[i];
        }
        out.m_distanceMetres = distanceSum / double(used.size());
        return used;
    }

    // One HRIR at the engine rate, read at source positions (start + n) * step, n = 0 .. frames - 1.
    struct Source {
        std::vector<float> padded;
        int pad = 0;
    };
    Source padded(const float* ir) const {
        Source s;
        const double step = out.m_dataRate / double(out.m_sampleRate);
        s.pad = kMaxKernelExtent + 16 + int(std::ceil((out.m_filterFrames + out.m_leadFrames + 4) * step));
        s.padded.assign(size_t(sofa.N) + 2 * size_t(s.pad), 0.0f);
        std::copy(ir, ir + sofa.N, s.padded.begin() + s.pad);
        return s;
    }
    void read(const Source& s, double startFrames, float* dst, int frames) const {
        const double step = out.m_dataRate / double(out.m_sampleRate);
        const double position = startFrames * step + double(s.pad);
        const double whole = std::floor(position);
        SourcePosition pos{int64_t(whole),
                           uint32_t(std::min(4294967295.0, (position - whole) * 4294967296.0))};
        resample(InterpolationTier::Sinc, s.padded.data(), 1, pos, stepFromRatio(step), dst, nullptr, frames);
    }

    // Onset in engine frames: first crossing of kOnsetFraction of the peak, interpolated.
    double onset(const Source& s) const {
        const double step = out.m_dataRate / double(out.m_sampleRate);
        const int frames = int(std::ceil(double(sofa.N) / step)) + 1;
        std::vector<float> h(static_cast<size_t>(frames));
        read(s, 0.0, h.data(), frames);
        float peak = 0.0f;
        for (const float v : h)
            peak = std::max(peak, std::fabs(v));
        const double threshold = Hrtf::kOnsetFraction * double(peak);
        for (int n = 0; n < frames; ++n) {
            const double a = std::fabs(double(h[size_t(n)]));
            if (a < threshold) continue;
            if (n == 0) return 0.0;
            const double b = std::fabs(double(h[size_t(n - 1)]));
            return double(n - 1) + (threshold - b) / (a - b);
        }
        return 0.0;
    }

    Result<void> build() {
        out.m_dataRate = double(sofa.DataSamplingRate.elements ? sofa.DataSamplingRate.values[0] : 0.0f);
        if (!(out.m_dataRate >= 8000.0 && out.m_dataRate <= 384000.0))
            return fail(ErrorCode::CorruptFile, "Data.SamplingRate: " + std::to_string(out.m_dataRate) +
                                                    " Hz (expected 8000 .. 384000)");
        out.m_sampleRate = config.sampleRate;
        out.m_filterFrames = config.filterFrames;
        out.m_leadFrames = int(std::ceil(Hrtf::kLeadSeconds * config.sampleRate));
        auto used = measurements();
        if (!used) return std::move(used).error();

        const int L = out.m_filterFrames, P = Hrtf::kDelayPhases;
        const size_t count = used->size();
        std::vector<double> starts(count * 2);
        std::vector<Source> sources(count * 2);
        for (size_t m = 0; m < count; ++m) {
            for (int ear = 0; ear < 2; ++ear) {
                Source& s = sources[m * 2 + size_t(ear)];
                s = padded((*used)[m].ir[ear]);
                starts[m * 2 + size_t(ear)] = onset(s) - out.m_leadFrames;
            }
        }
        out.m_filters.assign(count * 2 * size_t(P) * size_t(L), 0.0f);
        out.m_energies.assign(count * 2 * size_t(P), 0.0);
        out.m_delays.assign(count * 2, 0.0);
        for (size_t m = 0; m < count; ++m) {
            out.m_directions.push_back((*used)[m].direction);
            out.m_sofaIndex.push_back((*used)[m].sofaIndex);
            for (int ear = 0; ear < 2; ++ear) {
                const size_t k = m * 2 + size_t(ear);
                // Filter phase p at tap n is h(n - p / P + start): the aligned filter shifted later.
                for (int p = 0; p < P; ++p) {
                    float* taps = out.m_filters.data() + out.filterOffset(int(m), Ear(ear), p);
                    read(sources[k], starts[k] - double(p) / P, taps, L);
                    double e = 0.0;
                    for (int n = 0; n < L; ++n)
                        e += double(taps[n]) * double(taps[n]);
                    out.m_energies[k * size_t(P) + size_t(p)] = e;
                }
                out.m_delays[k] = starts[k] + (*used)[m].sofaDelay[ear] * out.m_sampleRate / out.m_dataRate;
            }
        }
        out.m_measuredCount = int(count);
        out.m_removedDelayFrames = *std::min_element(out.m_delays.begin(), out.m_delays.end());
        for (double& d : out.m_delays)
            d -= out.m_removedDelayFrames;

        auto built = triangulate();
        if (!built) return built;
        out.m_maxDelayFrames = *std::max_element(out.m_delays.begin(), out.m_delays.end());
        return {};
    }

    // The hull, its gaps closed by virtual measurements, and the lookup structures.
    Result<void> triangulate() {
        std::vector<detail::HullFace> faces;
        std::string why;
        if (!detail::triangulateSphere(out.m_directions, faces, why))
            return fail(ErrorCode::CorruptFile, "SourcePosition: " + why);
        addGapMeasurements(faces);
        if (out.measurementCount() > out.m_measuredCount &&
            !detail::triangulateSphere(out.m_directions, faces, why))
            return fail(ErrorCode::Internal, "SourcePosition: " + why + " (after closing gaps)");
        const size_t T = faces.size();
        out.m_triangles.resize(T);
        out.m_neighbours.assign(T, {-1, -1, -1});
        out.m_edgeNormals.resize(T);
        std::map<std::pair<int, int>, std::pair<int, int>> edges; // (a, b) -> (triangle, edge)
        for (size_t t = 0; t < T; ++t) {
            out.m_triangles[t] = faces[t].v;
            for (int e = 0; e < 3; ++e) {
                const int a = faces[t].v[size_t(e)], b = faces[t].v[size_t((e + 1) % 3)];
                out.m_edgeNormals[t][size_t(e)] = cross(out.direction(a), out.direction(b));
                edges[{a, b}] = {int(t), e};
            }
        }
        for (size_t t = 0; t < T; ++t)
            for (int e = 0; e < 3; ++e) {
                const int a = faces[t].v[size_t(e)], b = faces[t].v[size_t((e + 1) % 3)];
                const auto found = edges.find({b, a});
                if (found == edges.end())
                    return fail(ErrorCode::Internal, "SourcePosition: the hull is not closed");
                out.m_neighbours[t][size_t(e)] = found->second.first;
            }
        // Coarse start table: the triangle of each cell's centre, found by walking from triangle 0.
        out.m_startTriangle.assign(size_t(kStartCellsAzimuth * kStartCellsElevation), 0);
        for (int e = 0; e < kStartCellsElevation; ++e)
            for (int a = 0; a < kStartCellsAzimuth; ++a) {
                const double az = (a + 0.5) * 2.0 * std::numbers::pi / kStartCellsAzimuth - std::numbers::pi;
                const double el = (e + 0.5) * std::numbers::pi / kStartCellsElevation - std::numbers::pi / 2;
                out.m_startTriangle[size_t(e * kStartCellsAzimuth + a)] =
                    out.findTriangle(Hrtf::directionFromAngles(az, el));
            }
        return {};
    }

    // Every connected group of hull faces wider than kGapRadiusDeg is a gap in the measurements: a virtual
    // measurement at its centre takes the mean aligned filters, energies and delays of its rim.
    void addGapMeasurements(const std::vector<detail::HullFace>& faces) {
        const double wide = std::cos(kGapRadiusDeg * std::numbers::pi / 180.0);
        std::vector<int> group(faces.size(), -1);
        std::map<std::pair<int, int>, size_t> edgeFace;
        for (size_t f = 0; f < faces.size(); ++f)
            for (int e = 0; e < 3; ++e)
                edgeFace[{faces[f].v[size_t(e)], faces[f].v[size_t((e + 1) % 3)]}] = f;
        int groups = 0;
        for (size_t f = 0; f < faces.size(); ++f) {
            if (faces[f].offset >= wide || group[f] >= 0) continue;
            std::vector<size_t> stack{f};
            group[f] = groups;
            Vec3 centre{};
            std::vector<int> rim;
            while (!stack.empty()) {
                const size_t g = stack.back();
                stack.pop_back();
                const detail::HullFace& face = faces[g];
                const double area = length(cross(out.direction(face.v[1]) - out.direction(face.v[0]),
                                                 out.direction(face.v[2]) - out.direction(face.v[0])));
                centre = centre + face.normal * area;
                for (int e = 0; e < 3; ++e) {
                    const int a = face.v[size_t(e)], b = face.v[size_t((e + 1) % 3)];
                    if (std::find(rim.begin(), rim.end(), a) == rim.end()) rim.push_back(a);
                    const size_t other = edgeFace[{b, a}];
                    if (faces[other].offset < wide && group[other] < 0) {
                        group[other] = groups;
                        stack.push_back(other);
                    }
                }
            }
            ++groups;
            addVirtual(normalized(centre), rim);
        }
    }

    void addVirtual(const Vec3& direction, const std::vector<int>& rim) {
        const int L = out.m_filterFrames, P = Hrtf::kDelayPhases;
        const int m = out.measurementCount();
        out.m_directions.push_back(direction);
        out.m_sofaIndex.push_back(-1);
        out.m_filters.resize(out.m_filters.size() + 2 * size_t(P) * size_t(L), 0.0f);
        out.m_energies.resize(out.m_energies.size() + 2 * size_t(P), 0.0);
        out.m_delays.resize(out.m_delays.size() + 2, 0.0);
        const double share = 1.0 / double(rim.size());
        for (int ear = 0; ear < 2; ++ear) {
            double delay = 0.0, energy = 0.0;
            for (const int r : rim) {
                delay += share * out.delayFrames(r, Ear(ear));
                energy += share * out.alignedEnergy(r, Ear(ear), 0);
            }
            out.m_delays[size_t(m) * 2 + size_t(ear)] = delay;
            std::vector<double> mean(static_cast<size_t>(L));
            double scale = 1.0;
            for (int p = 0; p < P; ++p) {
                std::fill(mean.begin(), mean.end(), 0.0);
                for (const int r : rim) {
                    const float* taps = out.alignedFilter(r, Ear(ear), p);
                    for (int n = 0; n < L; ++n)
                        mean[size_t(n)] += share * double(taps[n]);
                }
                if (p == 0) { // one scale for every phase: the rim's mean energy at phase 0
                    double e = 0.0;
                    for (const double v : mean)
                        e += v * v;
                    scale = e > 0.0 ? std::sqrt(energy / e) : 0.0;
                }
                float* taps = out.m_filters.data() + out.filterOffset(m, Ear(ear), p);
                double e = 0.0;
                for (int n = 0; n < L; ++n) {
                    taps[n] = float(mean[size_t(n)] * scale);
                    e += double(taps[n]) * double(taps[n]);
                }
                out.m_energies[(size_t(m) * 2 + size_t(ear)) * size_t(P) + size_t(p)] = e;
            }
        }
    }
};

Result<std::shared_ptr<const Hrtf>> Hrtf::load(const std::string& path, const HrtfConfig& config) {
    if (config.sampleRate < 8000 || config.sampleRate > 192000)
        return makeError(ErrorCode::InvalidArgument, path + ": HrtfConfig.sampleRate " +
                                                         std::to_string(config.sampleRate) +
                                                         " (expected 8000 .. 192000)");
    if (config.filterFrames < 8 || config.filterFrames > 512 || config.filterFrames % 8 != 0)
        return makeError(ErrorCode::InvalidArgument, path + ": HrtfConfig.filterFrames " +
                                                         std::to_string(config.filterFrames) +
                                                         " (expected a multiple of 8 in 8 .. 512)");
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        return makeError(ErrorCode::FileNotFound, path + ": no such SOFA file");
    if (std::filesystem::is_directory(path, ec))
        return makeError(ErrorCode::FileUnreadable, path + ": a directory, not a SOFA file");
    if (!std::ifstream(path, std::ios::binary))
        return makeError(ErrorCode::FileUnreadable, path + ": cannot be opened for reading");
    int err = MYSOFA_OK;
    std::unique_ptr<MYSOFA_HRTF, SofaDeleter> sofa(mysofa_load(path.c_str(), &err));
    if (!sofa || err != MYSOFA_OK)
        return makeError(err == MYSOFA_READ_ERROR ? ErrorCode::CorruptFile : ErrorCode::UnsupportedFormat,
                         path + ": " + mysofaErrorName(err) + " (libmysofa error " + std::to_string(err) +
                             ")");
    err = mysofa_check(sofa.get());
    if (err != MYSOFA_OK)
        return makeError(ErrorCode::UnsupportedFormat,
                         path + ": not a SOFA SimpleFreeFieldHRIR data set: " + mysofaErrorName(err) +
                             " (libmysofa error " + std::to_string(err) + ")");
    mysofa_tocartesian(sofa.get());
    std::shared_ptr<Hrtf> hrtf(new Hrtf());
    hrtf->m_path = path;
    HrtfBuilder builder{path, config, *sofa, *hrtf};
    auto built = builder.build();
    if (!built) return std::move(built).error();
    return std::shared_ptr<const Hrtf>(std::move(hrtf));
}

Vec3 Hrtf::directionFromAngles(double azimuthRad, double elevationRad) noexcept {
    const double c = std::cos(elevationRad);
    return {-std::sin(azimuthRad) * c, std::sin(elevationRad), -std::cos(azimuthRad) * c};
}

int Hrtf::findTriangle(const Vec3& q) const noexcept {
    int t = 0;
    if (!m_startTriangle.empty()) {
        const double az = std::atan2(-q.x, -q.z); // positive to the left
        const double el = std::atan2(q.y, std::sqrt(q.x * q.x + q.z * q.z));
        const int a = std::clamp(int((az + std::numbers::pi) / (2.0 * std::numbers::pi) * kStartCellsAzimuth),
                                 0, kStartCellsAzimuth - 1);
        const int e = std::clamp(int((el + std::numbers::pi / 2) / std::numbers::pi * kStartCellsElevation),
                                 0, kStartCellsElevation - 1);
        t = m_startTriangle[size_t(e * kStartCellsAzimuth + a)];
    }
    // Visibility walk: cross the first edge the direction is outside of.
    const size_t limit = m_triangles.size() + 8;
    for (size_t step = 0; step < limit; ++step) {
        int next = -1;
        for (int e = 0; e < 3; ++e) {
            if (dot(q, m_edgeNormals[size_t(t)][size_t(e)]) < -1e-12) {
                next = m_neighbours[size_t(t)][size_t(e)];
                break;
            }
        }
        if (next < 0) return t;
        t = next;
    }
    // A cycle (degenerate rounding): the triangle the direction is least outside of.
    int best = 0;
    double bestMargin = -1e300;
    for (size_t i = 0; i < m_triangles.size(); ++i) {
        double margin = 1e300;
        for (int e = 0; e < 3; ++e)
            margin = std::min(margin, dot(q, m_edgeNormals[i][size_t(e)]));
        if (margin > bestMargin) bestMargin = margin, best = int(i);
    }
    return best;
}

HrtfWeights Hrtf::weights(const Vec3& direction) const noexcept {
    const Vec3 q = length(direction) > 0.0 ? normalized(direction) : Vec3{0.0, 0.0, -1.0};
    const int t = findTriangle(q);
    const std::array<int, 3>& v = m_triangles[size_t(t)];
    const std::array<Vec3, 3>& n = m_edgeNormals[size_t(t)]; // a x b, b x c, c x a
    // q = wa a + wb b + wc c (Cramer): wa ~ q . (b x c), wb ~ q . (c x a), wc ~ q . (a x b).
    double w[3] = {std::max(0.0, dot(q, n[1])), std::max(0.0, dot(q, n[2])), std::max(0.0, dot(q, n[0]))};
    const double sum = w[0] + w[1] + w[2];
    HrtfWeights out;
    out.measurement = v;
    for (int i = 0; i < 3; ++i)
        out.weight[size_t(i)] = sum > 0.0 ? w[i] / sum : (i == 0 ? 1.0 : 0.0);
    return out;
}

double Hrtf::interpolatedDelay(const HrtfWeights& w, Ear ear) const noexcept {
    double delay = 0.0;
    for (int i = 0; i < 3; ++i)
        delay += w.weight[size_t(i)] * delayFrames(w.measurement[size_t(i)], ear);
    return delay;
}

void Hrtf::blend(const HrtfWeights& w, Ear ear, int phase, double gain, float* taps) const noexcept {
    const int L = m_filterFrames;
    double acc[512];
    std::fill(acc, acc + L, 0.0);
    double target = 0.0;
    for (int i = 0; i < 3; ++i) {
        const double wi = w.weight[size_t(i)];
        if (wi == 0.0) continue;
        const int m = w.measurement[size_t(i)];
        const float* f = alignedFilter(m, ear, phase);
        for (int n = 0; n < L; ++n)
            acc[n] += wi * double(f[n]);
        target += wi * alignedEnergy(m, ear, phase);
    }
    double energy = 0.0;
    for (int n = 0; n < L; ++n)
        energy += acc[n] * acc[n];
    const double scale = gain * (energy > 0.0 ? std::sqrt(target / energy) : 0.0);
    for (int n = 0; n < L; ++n)
        taps[n] = float(acc[n] * scale);
}

double Hrtf::earFilter(const HrtfWeights& w, Ear ear, double gain, float* taps,
                       int& wholeDelayFrames) const noexcept {
    const double delay = interpolatedDelay(w, ear);
    double whole = std::floor(delay);
    int phase = int(std::lround((delay - whole) * kDelayPhases));
    if (phase == kDelayPhases) phase = 0, whole += 1.0;
    wholeDelayFrames = int(whole);
    blend(w, ear, phase, gain, taps);
    return delay;
}

Hrtf::Pair Hrtf::interpolate(const Vec3& direction, float* left, float* right) const noexcept {
    const HrtfWeights w = weights(direction);
    blend(w, Ear::Left, 0, 1.0, left);
    blend(w, Ear::Right, 0, 1.0, right);
    return {interpolatedDelay(w, Ear::Left), interpolatedDelay(w, Ear::Right)};
}

} // namespace segue::spatial
