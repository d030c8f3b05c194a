// Curves in scene files (core/src/scene/SceneCurve.cpp): both point forms, strict keys, and errors that
// name the file and the JSON pointer.
#include "segue/core/scene/SceneCurve.h"

#include <catch2/catch.hpp>

using namespace segue;
using namespace segue::scene;

namespace {

const std::string kFile = "/tmp/curve.json";

mix::Curve parse(const std::string& text) {
    const SceneContext context(kFile);
    return parseCurve(context, Json::parse(text), "/parameters/0/curve");
}

std::string errorOf(const std::string& text) {
    try {
        parse(text);
    } catch (const SceneFailure& failure) {
        CHECK(failure.error.code == ErrorCode::SceneSchema);
        return failure.error.message;
    }
    FAIL("no error for " << text);
    return {};
}

} // namespace

TEST_CASE("scene curves: pairs (x, y) and object points with shapes and bases", "[scene][curve]") {
    const mix::Curve c = parse(R"([[0, -60], {"x": 0.5, "y": -12, "shape": "exponential", "base": 10},
                                   {"x": 0.75, "y": -6, "shape": "s_curve"}, [1, 0]])");
    REQUIRE(c.points().size() == 4);
    CHECK(c.points()[0].shape == mix::CurveShape::Linear);
    CHECK(c.points()[1].shape == mix::CurveShape::Exponential);
    CHECK(c.points()[1].base == 10.0);
    CHECK(c.points()[2].shape == mix::CurveShape::SCurve);
    CHECK(c.evaluate(0.25) == Approx(-36.0).epsilon(1e-14));
    CHECK(c.evaluate(0.625) == Approx(-12.0 + 6.0 * (std::sqrt(10.0) - 1.0) / 9.0).epsilon(1e-14));
    CHECK(c.evaluate(0.875) == Approx(-3.0).epsilon(1e-14));
    CHECK(parse(R"([{"x": 0, "y": 1, "shape": "logarithmic"}, [1, 2]])").points()[0].base == 3.0);
    CHECK(parse(R"([[3, 4]])").evaluate(-10) == 4.0);
}

TEST_CASE("scene curves: every mistake names its place", "[scene][curve]") {
    const std::string at = kFile + ": /parameters/0/curve";
    CHECK(errorOf("[]") == at + ": expected a curve (an array of at least one point), found array of 0");
    CHECK(errorOf(R"({"x": 0})") == at + ": expected a curve (an array of at least one point), found object");
    CHECK(errorOf("[[0, 0], [0.7, 1], [0.5, 2]]") == at + "/2/0: expected a number greater than 0.7 (the x "
                                                          "of point 1; points are sorted by x, each x once), "
                                                          "found number 0.5");
    CHECK(
        errorOf(R"([[0, 0], {"x": 0, "y": 1}])") ==
        at +
            "/1/x: expected a number greater than 0 (the x of point 0; points are sorted by x, each x once), "
            "found number 0");
    CHECK(errorOf("[[0, 0, 1]]") == at + "/0: expected a point [x, y], found array of 3");
    CHECK(errorOf(R"([[0, "loud"]])") ==
          at + "/0/1: expected number from -1e+09 to 1e+09, found string \"loud\"");
    CHECK(errorOf(R"([{"x": 0, "y": 0, "shape": "sine"}])")
              .rfind(at + "/0/shape: expected one of linear|s_curve|", 0) == 0);
    CHECK(
        errorOf(R"([{"x": 0, "y": 0, "shap": "linear"}])")
            .rfind(
                at + "/0/shap: unknown key 'shap'; expected one of x, y, shape, base (did you mean 'shape'?)",
                0) == 0);
    CHECK(errorOf(R"([{"y": 0}])") == at + "/0/x: expected a number (required key 'x'), found nothing");
    CHECK(errorOf(R"([{"x": 0, "y": 0, "base": 2}])") ==
          at + "/0/base: expected no 'base' on a linear segment (only exponential and logarithmic have one), "
               "found integer 2");
    CHECK(errorOf(R"([{"x": 0, "y": 0, "shape": "exponential", "base": 1}])") ==
          at + "/0/base: expected a base > 1, found integer 1");
    CHECK(errorOf("[[1e10, 0]]") == at + "/0/0: expected number from -1e+09 to 1e+09, found number 1e+10");
}
