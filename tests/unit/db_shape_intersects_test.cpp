// The exact intersection test of FES Intersects: points, lines and polygons (with holes), on
// edges and beside them, and the shape's text form.
#include <gtest/gtest.h>

#include <cmath>

#include "db/shape_intersects.hpp"

namespace traverse::db {
namespace {

using Positions = std::vector<std::array<double, 3>>;

Shape polygon(std::vector<std::vector<std::array<double, 2>>> rings) {
  Shape s;
  s.type = Shape::Type::polygon;
  s.parts = std::move(rings);
  return s;
}
Shape line(std::vector<std::array<double, 2>> positions) {
  Shape s;
  s.type = Shape::Type::line;
  s.parts = {std::move(positions)};
  return s;
}

const Shape kTriangle = polygon({{{0, 0}, {4, 0}, {0, 4}}});
// A 10 × 10 square with a 2 × 2 hole in its middle.
const Shape kFrame =
    polygon({{{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {{4, 4}, {6, 4}, {6, 6}, {4, 6}}});

TEST(ShapeIntersects, PointsInsideOnTheEdgeAndOutsideAPolygon) {
  EXPECT_TRUE(intersects({{1, 1, 0}}, kTriangle));
  EXPECT_TRUE(intersects({{2, 2, 0}}, kTriangle));  // on the hypotenuse
  EXPECT_TRUE(intersects({{0, 0, 0}}, kTriangle));  // a corner
  EXPECT_FALSE(intersects({{2.01, 2.01, 0}}, kTriangle));
  EXPECT_FALSE(intersects({{3, 3, 0}}, kTriangle));  // inside the envelope, outside the shape
  EXPECT_FALSE(intersects({{-0.001, 1, 0}}, kTriangle));
  EXPECT_TRUE(intersects({{2, 2, 0}}, kFrame));
  EXPECT_FALSE(intersects({{5, 5, 0}}, kFrame));  // in the hole
  EXPECT_TRUE(intersects({{4, 5, 0}}, kFrame));   // on the hole's edge
}

TEST(ShapeIntersects, LinesCrossingOrPassingBeside) {
  // Through the triangle with no position inside it.
  EXPECT_TRUE(intersects({{-1, 1, 0}, {5, 1, 0}}, kTriangle));
  // Beside the hypotenuse: the envelopes overlap, the geometries do not.
  EXPECT_FALSE(intersects({{3, 2, 0}, {2, 3, 0}, {3.5, 3.5, 0}}, kTriangle));
  // Wholly inside the hole of the frame, then out through its edge.
  EXPECT_FALSE(intersects({{4.5, 4.5, 0}, {5.5, 5.5, 0}}, kFrame));
  EXPECT_TRUE(intersects({{4.5, 4.5, 0}, {7, 5, 0}}, kFrame));
  // Line against line: crossing, touching at an end, parallel, collinear overlapping.
  const Shape diagonal = line({{0, 0}, {2, 2}});
  EXPECT_TRUE(intersects({{0, 2, 0}, {2, 0, 0}}, diagonal));
  EXPECT_TRUE(intersects({{2, 2, 0}, {3, 0, 0}}, diagonal));
  EXPECT_FALSE(intersects({{0, 1, 0}, {1, 2, 0}}, diagonal));
  EXPECT_TRUE(intersects({{1, 1, 0}, {3, 3, 0}}, diagonal));
  EXPECT_FALSE(intersects({{2.5, 2.5, 0}, {3, 3, 0}}, diagonal));
  // A point on a line, and beside it.
  EXPECT_TRUE(intersects({{1, 1, 0}}, diagonal));
  EXPECT_FALSE(intersects({{1, 1.0001, 0}}, diagonal));
}

TEST(ShapeIntersects, PointShapes) {
  Shape points;
  points.type = Shape::Type::point;
  points.parts = {{{1, 1}}, {{5, 5}}};
  EXPECT_TRUE(intersects({{5, 5, 0}}, points));
  EXPECT_FALSE(intersects({{5, 5.5, 0}}, points));
  EXPECT_TRUE(intersects({{0, 0, 0}, {2, 2, 0}}, points));  // a line through (1, 1)
  EXPECT_FALSE(intersects({{0, 1, 0}, {2, 3, 0}}, points));
  EXPECT_FALSE(intersects({}, points));
}

TEST(ShapeIntersects, TextFormRoundTripsAndRefusesGarbage) {
  const std::string text = encode_shape(kFrame);
  const auto back = decode_shape(text);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->type, kFrame.type);
  EXPECT_EQ(back->parts, kFrame.parts);
  Shape precise = line({{6.123456789012345, 46.98765432109876}, {-179.99999999, 1e-12}});
  EXPECT_EQ(decode_shape(encode_shape(precise))->parts, precise.parts);
  for (const char* bad : {"", "2", "2 1 3 0 0 4 0", "7 1 1 0 0", "2 1 1 0 0 extra", "x"})
    EXPECT_FALSE(decode_shape(bad)) << bad;
}

TEST(ShapeIntersects, EnvelopeAndItsChecks) {
  EXPECT_EQ(shape_envelope(kFrame), (std::array<double, 4>{0, 0, 10, 10}));
  EXPECT_THROW(shape_envelope(Shape{}), QueryError);
  EXPECT_THROW(shape_envelope(polygon({{{0, 0}, {1, 1}}})), QueryError);  // a ring of two
  EXPECT_THROW(shape_envelope(line({{0, 0}})), QueryError);
  EXPECT_THROW(shape_envelope(line({{0, 0}, {NAN, 1}})), QueryError);
}

}  // namespace
}  // namespace traverse::db
