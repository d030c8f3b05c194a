// The convex hull of unit directions (SphereTriangulation.h).
#include "SphereTriangulation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace segue::spatial::detail {

namespace {

constexpr double kVisibleEpsilon = 1e-10;

HullFace makeFace(const std::vector<Vec3>& p, int a, int b, int c) {
    HullFace f{{a, b, c}, normalized(cross(p[size_t(b)] - p[size_t(a)], p[size_t(c)] - p[size_t(a)])), 0.0};
    f.offset = dot(f.normal, p[size_t(a)]);
    return f;
}

uint64_t edgeKey(int a, int b) {
    return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

} // namespace

bool triangulateSphere(const std::vector<Vec3>& points, std::vector<HullFace>& faces, std::string& why) {
    faces.clear();
    const int n = int(points.size());
    if (n < 4) {
        why = "needs at least 4 distinct directions, found " + std::to_string(n);
        return false;
    }
    // Four extreme points: the first, the farthest from it, the farthest from their line, the farthest
    // from their plane.
    const auto farthest = [&](auto distance) {
        int best = 0;
        double bestDistance = -1.0;
        for (int i = 0; i < n; ++i) {
            const double d = distance(points[size_t(i)]);
            if (d > bestDistance) bestDistance = d, best = i;
        }
        return std::pair{best, bestDistance};
    };
    const Vec3 p0 = points[0];
    const int i1 = farthest([&](const Vec3& q) { return length(q - p0); }).first;
    const Vec3 p1 = points[size_t(i1)];
    const auto [i2, lineDistance] = farthest([&](const Vec3& q) { return length(cross(p1 - p0, q - p0)); });
    const Vec3 planeNormal = normalized(cross(p1 - p0, points[size_t(i2)] - p0));
    const auto [i3, planeDistance] =
        farthest([&](const Vec3& q) { return std::fabs(dot(planeNormal, q - p0)); });
    if (lineDistance < 1e-9 || planeDistance < 1e-9) {
        why = "the measured directions lie in one plane (a horizontal-only set): they span no solid angle";
        return false;
    }
    const int tetra[4] = {0, i1, i2, i3};
    const Vec3 centroid = (points[0] + p1 + points[size_t(i2)] + points[size_t(i3)]) * 0.25;
    std::vector<HullFace> all;
    std::vector<char> alive;
    const auto addFace = [&](int a, int b, int c) {
        HullFace f = makeFace(points, a, b, c);
        if (dot(f.normal, centroid) - f.offset > 0.0) f = makeFace(points, a, c, b);
        all.push_back(f);
        alive.push_back(1);
    };
    addFace(tetra[0], tetra[1], tetra[2]);
    addFace(tetra[0], tetra[1], tetra[3]);
    addFace(tetra[0], tetra[2], tetra[3]);
    addFace(tetra[1], tetra[2], tetra[3]);

    std::vector<size_t> visible;
    std::unordered_set<uint64_t> visibleEdges;
    for (int i = 0; i < n; ++i) {
        if (i == tetra[0] || i == tetra[1] || i == tetra[2] || i == tetra[3]) continue;
        const Vec3& q = points[size_t(i)];
        visible.clear();
        visibleEdges.clear();
        for (size_t f = 0; f < all.size(); ++f) {
            if (alive[f] && dot(all[f].normal, q) - all[f].offset > kVisibleEpsilon) {
                visible.push_back(f);
                for (int e = 0; e < 3; ++e)
                    visibleEdges.insert(edgeKey(all[f].v[size_t(e)], all[f].v[size_t((e + 1) % 3)]));
            }
        }
        if (visible.empty()) continue; // inside or on the hull: not a vertex
        std::vector<std::array<int, 2>> horizon;
        for (const size_t f : visible) {
            alive[f] = 0;
            for (int e = 0; e < 3; ++e) {
                const int a = all[f].v[size_t(e)], b = all[f].v[size_t((e + 1) % 3)];
                if (!visibleEdges.count(edgeKey(b, a))) horizon.push_back({a, b});
            }
        }
        for (const auto& [a, b] : horizon) {
            all.push_back(makeFace(points, a, b, i));
            alive.push_back(1);
        }
    }
    for (size_t f = 0; f < all.size(); ++f)
        if (alive[f]) faces.push_back(all[f]);
    for (const HullFace& f : faces) {
        if (!(f.offset > 1e-6)) {
            faces.clear();
            why = "the measured directions do not surround the listener (all within one hemisphere)";
            return false;
        }
    }
    return true;
}

} // namespace segue::spatial::detail
