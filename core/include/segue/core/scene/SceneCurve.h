#pragma once
// A curve in a scene file (docs/parameters.md, "Curves"): an array of points, each either [x, y] (the
// segment from it is linear) or {"x", "y", "shape", "base"}, x strictly increasing. Strict keys and
// JSON-pointer errors like the rest of the format:
//   <file>: /parameters/0/curve/2/x: expected a number greater than 0.7 (the x of point 1; points are
//   sorted by x, each x once), found number 0.5
// For the sections that map a value through a curve (the game parameters of issue 14); the core parser
// itself has none yet.
//
// Threads: [control] (the scene layer); failures are thrown as SceneFailure, as by the rest of SceneJson.h.
#include "segue/core/mix/Curve.h"
#include "segue/core/scene/SceneJson.h"

namespace segue::scene {

// The largest |x| and |y| a curve in a scene may hold.
inline constexpr double kCurveValueLimit = 1e9;

mix::Curve parseCurve(const SceneContext& context, const Json& value, const std::string& pointer);

} // namespace segue::scene
