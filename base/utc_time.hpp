#pragma once
// UTC instants as seconds since 1970 (double, like Session::t0_unix) and their ISO 8601 text.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace traverse::base {

// Days since 1970-01-01 of a proleptic Gregorian date (month 1–12).
std::int64_t days_from_civil(std::int64_t year, int month, int day);

// "2026-11-20T09:30:00Z", "2026-11-20T11:30:00.25+02:00", "…-0130": an instant with an explicit
// offset (Z, ±hh:mm or ±hhmm) and an optional fraction ('.' or ',') of any length. Throws
// std::invalid_argument saying what was expected where.
double parse_iso8601_utc(std::string_view text);

// What a query filter accepts: YYYY-MM-DD alone (midnight UTC), or followed by 'T' or a space
// and hh:mm[:ss[.fraction]], then Z, ±hh:mm, ±hhmm or nothing (UTC). nullopt for anything else.
std::optional<double> parse_iso8601_lenient(std::string_view text);

// The inverse: "YYYY-MM-DDThh:mm:ss[.fraction]Z" with the shortest fraction that parses back to
// exactly `unix_seconds`. Throws std::invalid_argument for a non-finite value.
std::string format_iso8601_utc(double unix_seconds);

}  // namespace traverse::base
