#pragma once
// SphereTriangulation: the triangles of a set of unit directions, as the faces of their convex hull (for
// points on a sphere that is the spherical Delaunay triangulation). Private to core: Hrtf.cpp builds its
// interpolation on it.
//
// Incremental hull: a tetrahedron of four extreme points, then each point in order removes the faces it
// sees (strictly above their plane, by more than 1e-10) and is joined to their horizon. Points on a face's
// plane (four cocircular directions, as every regular grid has) see the face as not visible, so the quad
// is split along one diagonal: either split interpolates continuously.
//
// Threads: [loader] / [control] (allocates).

#include "segue/core/spatial/Vec3.h"

#include <array>
#include <string>
#include <vector>

namespace segue::spatial::detail {

struct HullFace {
    std::array<int, 3> v; // counter-clockwise seen from outside
    Vec3 normal;          // outward unit normal
    double offset = 0.0;  // normal . v[0]: the plane's distance from the origin
};

// Builds the hull of `points` (unit vectors, no duplicates). Returns false with `why` set when the points
// span no volume (fewer than 4, or all in one plane) or the origin is not strictly inside the hull (the
// directions do not surround the listener).
bool triangulateSphere(const std::vector<Vec3>& points, std::vector<HullFace>& faces, std::string& why);

} // namespace segue::spatial::detail
