#pragma once
// Filters for the feature reader's tests, written as a request would give them.
#include <optional>
#include <string>
#include <vector>

#include "db/feature_query.hpp"

namespace traverse::db::testing {

using Kind = Filter::Kind;

inline Filter compare(std::string column, Filter::Op op, FeatureValue v, bool match_case = true) {
  Filter f;
  f.kind = Kind::compare;
  f.column = std::move(column);
  f.op = op;
  f.value = std::move(v);
  f.match_case = match_case;
  return f;
}
inline Filter like(std::string column, std::string pattern, bool match_case = true) {
  Filter f = compare(std::move(column), Filter::Op::eq, std::move(pattern), match_case);
  f.kind = Kind::like;
  return f;
}
inline Filter combine(Kind k, std::vector<Filter> children) {
  Filter f;
  f.kind = k;
  f.children = std::move(children);
  return f;
}
inline Filter bbox(double a, double b, double c, double d) {
  Filter f;
  f.kind = Kind::bbox;
  f.bbox = {a, b, c, d};
  return f;
}
inline Filter during(std::optional<double> from, std::optional<double> to) {
  Filter f;
  f.kind = Kind::during;
  f.from_unix = from, f.to_unix = to;
  return f;
}

}  // namespace traverse::db::testing
