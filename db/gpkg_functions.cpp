#include "db/gpkg_functions.hpp"

#include <sqlite3.h>

#include <string_view>

#include "db/gpkg_geometry.hpp"
#include "db/shape_intersects.hpp"
#include "db/store_error.hpp"

namespace traverse::db {
namespace {

std::optional<Envelope> envelope_of(sqlite3_value* v) {
  if (sqlite3_value_type(v) != SQLITE_BLOB) return std::nullopt;
  const auto* p = static_cast<const char*>(sqlite3_value_blob(v));
  return gpkg_envelope(std::string_view(p, static_cast<std::size_t>(sqlite3_value_bytes(v))));
}

template <double Envelope::*Member>
void envelope_member(sqlite3_context* ctx, int, sqlite3_value** argv) {
  const auto e = envelope_of(argv[0]);
  if (!e || e->empty()) return sqlite3_result_null(ctx);
  sqlite3_result_double(ctx, (*e).*Member);
}

void is_empty(sqlite3_context* ctx, int, sqlite3_value** argv) {
  const auto e = envelope_of(argv[0]);
  if (!e) return sqlite3_result_null(ctx);
  sqlite3_result_int(ctx, e->empty() ? 1 : 0);
}

std::string_view blob_of(sqlite3_value* v) {
  const auto* p = static_cast<const char*>(sqlite3_value_blob(v));
  return {p, static_cast<std::size_t>(sqlite3_value_bytes(v))};
}

std::string_view text_of(sqlite3_value* v) {
  const auto* p = reinterpret_cast<const char*>(sqlite3_value_text(v));
  return {p, static_cast<std::size_t>(sqlite3_value_bytes(v))};
}

// traverse_intersects(geometry, shape): 1 when the stored geometry meets the filter's shape
// (encode_shape, text), 0 when not, NULL for a NULL geometry. The shape is decoded once per
// statement and kept as the argument's auxiliary data.
void traverse_intersects(sqlite3_context* ctx, int, sqlite3_value** argv) {
  if (sqlite3_value_type(argv[0]) != SQLITE_BLOB) return sqlite3_result_null(ctx);
  const auto coords = gpkg_coordinates(blob_of(argv[0]));
  if (!coords) return sqlite3_result_null(ctx);
  if (const auto* kept = static_cast<const Shape*>(sqlite3_get_auxdata(ctx, 1)))
    return sqlite3_result_int(ctx, intersects(*coords, *kept) ? 1 : 0);
  auto decoded =
      sqlite3_value_type(argv[1]) == SQLITE_TEXT ? decode_shape(text_of(argv[1])) : std::nullopt;
  if (!decoded) return sqlite3_result_error(ctx, "traverse_intersects: malformed shape", -1);
  auto* shape = new Shape(std::move(*decoded));
  sqlite3_result_int(ctx, intersects(*coords, *shape) ? 1 : 0);
  // SQLite owns it from here (and may free it at once when it cannot keep it).
  sqlite3_set_auxdata(ctx, 1, shape, [](void* p) { delete static_cast<Shape*>(p); });
}

}  // namespace

void register_gpkg_functions(sqlite3* db) {
  using Fn = void (*)(sqlite3_context*, int, sqlite3_value**);
  const struct {
    const char* name;
    Fn fn;
  } functions[] = {{"ST_MinX", envelope_member<&Envelope::min_x>},
                   {"ST_MaxX", envelope_member<&Envelope::max_x>},
                   {"ST_MinY", envelope_member<&Envelope::min_y>},
                   {"ST_MaxY", envelope_member<&Envelope::max_y>},
                   {"ST_IsEmpty", is_empty}};
  for (const auto& f : functions)
    if (sqlite3_create_function_v2(db, f.name, 1, SQLITE_UTF8 | SQLITE_DETERMINISTIC, nullptr, f.fn,
                                   nullptr, nullptr, nullptr) != SQLITE_OK)
      throw StoreError(std::string("cannot register SQL function ") + f.name + ": " +
                       sqlite3_errmsg(db));
  if (sqlite3_create_function_v2(db, "traverse_intersects", 2, SQLITE_UTF8 | SQLITE_DETERMINISTIC,
                                 nullptr, traverse_intersects, nullptr, nullptr,
                                 nullptr) != SQLITE_OK)
    throw StoreError(std::string("cannot register SQL function traverse_intersects: ") +
                     sqlite3_errmsg(db));
}

}  // namespace traverse::db
