// Curves in scene files (segue/core/scene/SceneCurve.h).
#include "segue/core/scene/SceneCurve.h"

#include "nodes/BuiltinNodes.h" // formatNumber: numbers as the rest of the messages show them

namespace segue::scene {

namespace {

const std::vector<std::string> kShapeNames = {"linear", "s_curve", "exponential", "logarithmic", "constant"};

} // namespace

mix::Curve parseCurve(const SceneContext& context, const Json& value, const std::string& pointer) {
    if (!value.is_array() || value.empty())
        context.expected(pointer, "a curve (an array of at least one point)", describeJson(value));
    std::vector<mix::CurvePoint> points;
    for (size_t i = 0; i < value.size(); ++i) {
        const Json& item = value[i];
        const std::string at = pointer + "/" + std::to_string(i);
        mix::CurvePoint point;
        std::string xPointer = at + "/x";
        if (item.is_array()) {
            if (item.size() != 2) context.expected(at, "a point [x, y]", describeJson(item));
            xPointer = at + "/0";
            point.x = numberValue(context, item[0], xPointer, -kCurveValueLimit, kCurveValueLimit, "");
            point.y = numberValue(context, item[1], at + "/1", -kCurveValueLimit, kCurveValueLimit, "");
        } else {
            const ObjectView v(context, item, at, {"x", "y", "shape", "base"},
                               "a point ([x, y] or {\"x\", \"y\", \"shape\", \"base\"})");
            for (const char* key : {"x", "y"})
                if (!v.has(key))
                    context.expected(v.child(key), std::string("a number (required key '") + key + "')",
                                     "nothing");
            point.x = v.number("x", 0.0, -kCurveValueLimit, kCurveValueLimit, "");
            point.y = v.number("y", 0.0, -kCurveValueLimit, kCurveValueLimit, "");
            point.shape = mix::CurveShape(v.choice("shape", 0, kShapeNames));
            const bool based =
                point.shape == mix::CurveShape::Exponential || point.shape == mix::CurveShape::Logarithmic;
            if (v.has("base") && !based)
                context.expected(v.child("base"),
                                 "no 'base' on a " + kShapeNames[size_t(point.shape)] +
                                     " segment (only exponential and logarithmic have one)",
                                 describeJson(*v.find("base")));
            if (v.has("base")) {
                point.base = v.number("base", 3.0, 1.0, 1e6, "");
                if (!(point.base > 1.0))
                    context.expected(v.child("base"), "a base > 1", describeJson(*v.find("base")));
            }
        }
        if (i > 0 && !(point.x > points.back().x))
            context.expected(xPointer,
                             "a number greater than " + nodes::formatNumber(points.back().x) +
                                 " (the x of point " + std::to_string(i - 1) +
                                 "; points are sorted by x, each x once)",
                             describeJson(Json(point.x)));
        points.push_back(point);
    }
    auto curve = mix::Curve::make(std::move(points));
    if (!curve) context.fail(pointer, curve.error().message); // checked above: not reached with valid JSON
    return std::move(*curve);
}

} // namespace segue::scene
