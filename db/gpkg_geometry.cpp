#include "db/gpkg_geometry.hpp"

#include <bit>
#include <cmath>
#include <cstdint>

namespace traverse::db {

void Envelope::add(double x, double y) {
  if (std::isnan(x) || std::isnan(y)) return;
  min_x = std::min(min_x, x), max_x = std::max(max_x, x);
  min_y = std::min(min_y, y), max_y = std::max(max_y, y);
}

void Envelope::add(const Envelope& e) {
  if (e.empty()) return;
  add(e.min_x, e.min_y);
  add(e.max_x, e.max_y);
}

namespace {

// WKB geometry type codes (ISO: + 1000 for Z).
constexpr std::uint32_t kPoint = 1, kLineString = 2, kZ = 1000;
// Header flags: bit 0 little endian, bits 1-3 envelope kind (1 = min/max x, min/max y), bit 4
// empty.
constexpr std::uint8_t kLittleEndian = 0x01, kEnvelopeXy = 0x02, kEmpty = 0x10;

struct Writer {
  std::string out;
  void u8(std::uint8_t v) { out.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(bits >> (8 * i)));
  }
  void header(int srs_id, const Envelope& e) {
    out += "GP";
    u8(0);  // version 1 of the format is stored as 0
    if (e.empty()) {
      u8(kLittleEndian | kEmpty);
      u32(static_cast<std::uint32_t>(srs_id));
      return;
    }
    u8(kLittleEndian | kEnvelopeXy);
    u32(static_cast<std::uint32_t>(srs_id));
    f64(e.min_x), f64(e.max_x), f64(e.min_y), f64(e.max_y);
  }
  void wkb_type(std::uint32_t type) {
    u8(1);  // little endian
    u32(type);
  }
};

struct Reader {
  std::string_view in;
  std::size_t pos = 0;
  bool ok = true;
  bool has(std::size_t n) {
    ok = ok && pos <= in.size() && in.size() - pos >= n;
    return ok;
  }
  std::uint8_t u8() {
    if (!has(1)) return 0;
    return static_cast<std::uint8_t>(in[pos++]);
  }
  std::uint64_t uint(int bytes, bool little) {
    if (!has(static_cast<std::size_t>(bytes))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      const auto b = static_cast<std::uint64_t>(static_cast<std::uint8_t>(in[pos + i]));
      v |= little ? b << (8 * i) : b << (8 * (bytes - 1 - i));
    }
    pos += static_cast<std::size_t>(bytes);
    return v;
  }
  std::uint32_t u32(bool little) { return static_cast<std::uint32_t>(uint(4, little)); }
  double f64(bool little) { return std::bit_cast<double>(uint(8, little)); }
};

// Hands every coordinate of one WKB geometry (recursively for collections) to `sink` as
// x, y, z (z = 0 without Z; M is skipped).
template <typename Sink>
bool walk_wkb(Reader& r, Sink& sink, int depth) {
  if (depth > 32) return false;  // a hostile blob nesting collections
  const bool little = r.u8() == 1;
  std::uint32_t type = r.u32(little);
  bool has_z = (type & 0x80000000u) != 0;  // EWKB flags
  bool has_m = (type & 0x40000000u) != 0;
  type &= 0x0fffffffu;
  const std::uint32_t iso_dims = type / 1000;
  type %= 1000;
  if (!r.ok || iso_dims > 3) return false;
  has_z = has_z || iso_dims == 1 || iso_dims == 3;
  has_m = has_m || iso_dims == 2 || iso_dims == 3;
  const std::size_t dims = 2 + (has_z ? 1 : 0) + (has_m ? 1 : 0);
  auto points = [&](std::uint32_t n) {
    if (!r.has(static_cast<std::size_t>(n) * 8 * dims)) return false;
    for (std::uint32_t i = 0; i < n; ++i) {
      const double x = r.f64(little), y = r.f64(little);
      const double z = has_z ? r.f64(little) : 0.0;
      if (has_m) r.f64(little);
      sink(x, y, z);
    }
    return true;
  };
  switch (type) {
    case 1:
      return points(1);
    case 2:
      return points(r.u32(little)) && r.ok;
    case 3: {
      const auto rings = r.u32(little);
      for (std::uint32_t i = 0; r.ok && i < rings; ++i)
        if (!points(r.u32(little))) return false;
      return r.ok;
    }
    case 4:
    case 5:
    case 6:
    case 7: {
      const auto parts = r.u32(little);
      for (std::uint32_t i = 0; r.ok && i < parts; ++i)
        if (!walk_wkb(r, sink, depth + 1)) return false;
      return r.ok;
    }
    default:
      return false;
  }
}

// Reads the "GP" header up to the WKB; false when the blob is not a GeoPackage geometry.
struct Header {
  bool empty = false;
  bool has_envelope = false;
  Envelope envelope;
};
bool read_header(Reader& r, Header& h) {
  if (r.in.size() < 8 || r.in[0] != 'G' || r.in[1] != 'P') return false;
  r.pos = 3;
  const std::uint8_t flags = r.u8();
  const bool little = flags & kLittleEndian;
  r.u32(little);  // srs_id
  const int kind = (flags >> 1) & 0x7;
  static constexpr int kDoubles[] = {0, 4, 6, 6, 8};
  if (kind > 4) return false;
  h.empty = (flags & kEmpty) != 0;
  if (kind != 0) {
    const double min_x = r.f64(little), max_x = r.f64(little);
    const double min_y = r.f64(little), max_y = r.f64(little);
    for (int i = 4; i < kDoubles[kind]; ++i) r.f64(little);
    if (!r.ok) return false;
    h.has_envelope = true;
    h.envelope.add(min_x, min_y);
    h.envelope.add(max_x, max_y);
  }
  return r.ok;
}

}  // namespace

std::string gpkg_point(double x, double y, int srs_id) {
  Writer w;
  Envelope e;
  e.add(x, y);
  w.header(srs_id, e);
  w.wkb_type(kPoint);
  w.f64(x), w.f64(y);
  return std::move(w.out);
}

std::string gpkg_point_z(double x, double y, double z, int srs_id) {
  Writer w;
  Envelope e;
  e.add(x, y);
  w.header(srs_id, e);
  w.wkb_type(kPoint + kZ);
  w.f64(x), w.f64(y), w.f64(z);
  return std::move(w.out);
}

std::string gpkg_line_string_z(const std::vector<std::array<double, 3>>& points, int srs_id) {
  Writer w;
  Envelope e;
  for (const auto& p : points) e.add(p[0], p[1]);
  w.header(srs_id, e);
  w.wkb_type(kLineString + kZ);
  w.u32(static_cast<std::uint32_t>(points.size()));
  for (const auto& p : points) w.f64(p[0]), w.f64(p[1]), w.f64(p[2]);
  return std::move(w.out);
}

std::optional<Envelope> gpkg_envelope(std::string_view blob) {
  Reader r{blob};
  Header h;
  if (!read_header(r, h)) return std::nullopt;
  if (h.has_envelope) return h.envelope;
  Envelope e;
  if (h.empty) return e;
  auto add = [&e](double x, double y, double) { e.add(x, y); };
  if (!walk_wkb(r, add, 0)) return std::nullopt;
  return e;
}

namespace {
std::optional<std::vector<std::array<double, 3>>> coordinates_from(Reader& r) {
  std::vector<std::array<double, 3>> out;
  auto add = [&out](double x, double y, double z) { out.push_back({x, y, z}); };
  if (!walk_wkb(r, add, 0)) return std::nullopt;
  return out;
}
}  // namespace

std::optional<std::vector<std::array<double, 3>>> gpkg_coordinates(std::string_view blob) {
  Reader r{blob};
  Header h;
  if (!read_header(r, h)) return std::nullopt;
  if (h.empty) return std::vector<std::array<double, 3>>{};
  return coordinates_from(r);
}

std::optional<std::vector<std::array<double, 3>>> wkb_coordinates(std::string_view wkb) {
  Reader r{wkb};
  return coordinates_from(r);
}

}  // namespace traverse::db
