#include "db/postgres/wkb.hpp"

#include <cstdint>
#include <cstring>

namespace traverse::db::pg {
namespace {

// ISO WKB geometry types (OGC 06-103r4 §8.2.3): 1000 more for Z.
constexpr std::uint32_t kPoint = 1, kPointZ = 1001, kLineStringZ = 1002;

void put(std::string& out, const void* p, std::size_t n) {
  out.append(static_cast<const char*>(p), n);  // the host is little endian (x86-64, arm64)
}

std::string header(std::uint32_t type) {
  std::string out(1, '\x01');  // little endian
  put(out, &type, 4);
  return out;
}

void put_xyz(std::string& out, std::initializer_list<double> values) {
  for (const double v : values) put(out, &v, 8);
}

}  // namespace

std::string wkb_point(double x, double y) {
  std::string out = header(kPoint);
  put_xyz(out, {x, y});
  return out;
}

std::string wkb_point_z(double x, double y, double z) {
  std::string out = header(kPointZ);
  put_xyz(out, {x, y, z});
  return out;
}

std::string wkb_line_string_z(const std::vector<std::array<double, 3>>& points) {
  std::string out = header(kLineStringZ);
  const auto n = static_cast<std::uint32_t>(points.size());
  put(out, &n, 4);
  out.reserve(out.size() + 24 * points.size());
  for (const auto& p : points) put_xyz(out, {p[0], p[1], p[2]});
  return out;
}

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "WKB is written little endian as is");

}  // namespace traverse::db::pg
