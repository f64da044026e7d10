#include "db/shape_intersects.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>

namespace traverse::db {
namespace {

using P = std::array<double, 2>;

// > 0 when c is left of a→b, < 0 right, 0 on the line.
double orient(const P& a, const P& b, const P& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

bool within_box(const P& a, const P& b, const P& c) {  // c inside the box of a and b
  return std::min(a[0], b[0]) <= c[0] && c[0] <= std::max(a[0], b[0]) &&
         std::min(a[1], b[1]) <= c[1] && c[1] <= std::max(a[1], b[1]);
}

bool on_segment(const P& a, const P& b, const P& c) {
  return orient(a, b, c) == 0 && within_box(a, b, c);
}

int sign(double v) {
  return (v > 0) - (v < 0);
}

bool segments_meet(const P& a, const P& b, const P& c, const P& d) {
  const int o1 = sign(orient(a, b, c)), o2 = sign(orient(a, b, d));
  const int o3 = sign(orient(c, d, a)), o4 = sign(orient(c, d, b));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;  // a proper crossing
  return (o1 == 0 && within_box(a, b, c)) || (o2 == 0 && within_box(a, b, d)) ||
         (o3 == 0 && within_box(c, d, a)) || (o4 == 0 && within_box(c, d, b));
}

// Edges of a part: a polygon's ring closes on itself, a line's does not.
template <class Fn>
bool any_edge(const std::vector<P>& part, bool closed, Fn&& fn) {
  const std::size_t n = part.size();
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (fn(part[i], part[i + 1])) return true;
  return closed && n > 2 && fn(part[n - 1], part[0]);
}

// Even-odd over every ring; on an edge counts as inside.
bool in_polygons(const P& p, const Shape& s) {
  bool inside = false;
  for (const auto& ring : s.parts) {
    if (any_edge(ring, true, [&](const P& a, const P& b) { return on_segment(a, b, p); }))
      return true;
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
      const P& a = ring[i];
      const P& b = ring[j];
      if ((a[1] > p[1]) != (b[1] > p[1]) &&
          p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0])
        inside = !inside;
    }
  }
  return inside;
}

}  // namespace

bool intersects(const std::vector<std::array<double, 3>>& positions, const Shape& shape) {
  if (positions.empty() || shape.parts.empty()) return false;
  std::vector<P> g;
  g.reserve(positions.size());
  for (const auto& q : positions) g.push_back({q[0], q[1]});
  const bool closed = shape.type == Shape::Type::polygon;
  // A position of the geometry on (or, for polygons, inside) the shape.
  for (const P& p : g) {
    if (closed && in_polygons(p, shape)) return true;
    if (!closed)
      for (const auto& part : shape.parts) {
        if (part.size() == 1 && part[0] == p) return true;
        if (any_edge(part, false, [&](const P& a, const P& b) { return on_segment(a, b, p); }))
          return true;
      }
  }
  if (g.size() == 1) return false;  // a point: nothing more can meet
  // An edge of the line crossing an edge of the shape, or a position of a point shape on it.
  for (std::size_t i = 0; i + 1 < g.size(); ++i)
    for (const auto& part : shape.parts) {
      if (part.size() == 1) {
        if (on_segment(g[i], g[i + 1], part[0])) return true;
        continue;
      }
      if (any_edge(part, closed,
                   [&](const P& a, const P& b) { return segments_meet(g[i], g[i + 1], a, b); }))
        return true;
    }
  return false;
}

// Text (an SQL parameter like any other): the type, the number of parts, then each part's
// number of positions and its lon/lat pairs, separated by spaces, to full precision.
std::string encode_shape(const Shape& shape) {
  std::string out;
  auto add = [&](double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    if (!out.empty()) out += ' ';
    out.append(buf, r.ptr);
  };
  add(static_cast<double>(shape.type));
  add(static_cast<double>(shape.parts.size()));
  for (const auto& part : shape.parts) {
    add(static_cast<double>(part.size()));
    for (const P& p : part) {
      add(p[0]);
      add(p[1]);
    }
  }
  return out;
}

std::optional<Shape> decode_shape(std::string_view text) {
  const char* at = text.data();
  const char* const end = text.data() + text.size();
  auto next = [&](double& out) {
    while (at < end && *at == ' ') ++at;
    const auto r = std::from_chars(at, end, out);
    if (r.ec != std::errc()) return false;
    at = r.ptr;
    return true;
  };
  double type = 0, parts = 0;
  if (!next(type) || !next(parts) || type < 0 || type > 2 || parts < 0) return std::nullopt;
  Shape s;
  s.type = static_cast<Shape::Type>(static_cast<int>(type));
  for (std::int64_t k = 0; k < static_cast<std::int64_t>(parts); ++k) {
    double n = 0;
    if (!next(n) || n < 0 || n > static_cast<double>(text.size())) return std::nullopt;
    std::vector<P> part(static_cast<std::size_t>(n));
    for (P& p : part)
      if (!next(p[0]) || !next(p[1])) return std::nullopt;
    s.parts.push_back(std::move(part));
  }
  while (at < end && *at == ' ') ++at;
  if (at != end) return std::nullopt;
  return s;
}

std::array<double, 4> shape_envelope(const Shape& shape) {
  if (shape.parts.empty()) throw QueryError("intersects: the geometry has no positions");
  const std::size_t least = shape.type == Shape::Type::point  ? 1
                            : shape.type == Shape::Type::line ? 2
                                                              : 3;
  std::array<double, 4> e = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (const auto& part : shape.parts) {
    if (part.size() < least)
      throw QueryError("intersects: a " +
                       std::string(least == 1   ? "point"
                                   : least == 2 ? "line"
                                                : "polygon ring") +
                       " needs at least " + std::to_string(least) + " positions, got " +
                       std::to_string(part.size()));
    for (const P& p : part) {
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]))
        throw QueryError("intersects: coordinates must be finite numbers");
      e[0] = std::min(e[0], p[0]);
      e[1] = std::min(e[1], p[1]);
      e[2] = std::max(e[2], p[0]);
      e[3] = std::max(e[3], p[1]);
    }
  }
  return e;
}

}  // namespace traverse::db
