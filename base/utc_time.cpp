#include "base/utc_time.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace traverse::base {
namespace {

bool is_leap(std::int64_t y) {
  return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
}

int days_in_month(std::int64_t y, int m) {
  static constexpr int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && is_leap(y) ? 29 : kDays[m - 1];
}

// Reads exactly `width` decimal digits at text[pos]; names the part for the error.
int digits(std::string_view text, std::size_t& pos, int width, const char* part) {
  int value = 0;
  for (int i = 0; i < width; ++i, ++pos) {
    if (pos >= text.size() || text[pos] < '0' || text[pos] > '9')
      throw std::invalid_argument(std::string("expected ") + std::to_string(width) +
                                  " digits of the " + part + " at character " +
                                  std::to_string(pos + 1 - static_cast<std::size_t>(i)));
    value = value * 10 + (text[pos] - '0');
  }
  return value;
}

void expect(std::string_view text, std::size_t& pos, char c, const char* after) {
  if (pos >= text.size() || text[pos] != c)
    throw std::invalid_argument(std::string("expected '") + c + "' after the " + after +
                                " at character " + std::to_string(pos + 1));
  ++pos;
}

void check_range(int value, int lo, int hi, const char* part) {
  if (value < lo || value > hi)
    throw std::invalid_argument(std::string(part) + " " + std::to_string(value) +
                                " is out of range " + std::to_string(lo) + "-" +
                                std::to_string(hi));
}

// Civil date of days since 1970-01-01 (inverse of days_from_civil, same era arithmetic).
void civil_from_days(std::int64_t z, std::int64_t& y, int& m, int& d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  y = static_cast<std::int64_t>(yoe) + era * 400 + (m <= 2);
}

// The fewest decimals that parse_iso8601_utc turns back into exactly whole + fraction: it adds
// the correctly rounded "0.<digits>" to the whole seconds. Falls back to the exact fraction.
std::string shortest_fraction(double whole, double fraction, double unix_seconds) {
  double scale = 1;
  for (int k = 1; k <= 9; ++k) {
    scale *= 10;
    const auto q = static_cast<long long>(std::llround(fraction * scale));
    if (q <= 0 || q >= static_cast<long long>(scale)) continue;
    char digits[32];
    std::snprintf(digits, sizeof digits, "0.%0*lld", k, q);
    double f = 0;
    std::from_chars(digits, digits + std::strlen(digits), f);
    if (whole + f == unix_seconds) return std::string(digits + 1);
  }
  char buf[48];
  const auto r = std::to_chars(buf, buf + sizeof buf, fraction, std::chars_format::fixed);
  return std::string(buf + 1, r.ptr);  // ".25" from "0.25"
}

}  // namespace

std::int64_t days_from_civil(std::int64_t year, int month, int day) {
  // Years start in March so the leap day is the last day of the year (H. Hinnant's algorithm).
  year -= month <= 2;
  const std::int64_t era = (year >= 0 ? year : year - 399) / 400;
  const auto yoe = static_cast<unsigned>(year - era * 400);
  const auto mp = static_cast<unsigned>(month > 2 ? month - 3 : month + 9);
  const unsigned doy = (153 * mp + 2) / 5 + static_cast<unsigned>(day) - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

namespace {

// Both dialects in one reader, so they share every rule but the ones `lenient` names: a date
// alone, a space for the 'T', no seconds, no offset; a ',' decimal mark is strict's only.
double parse(std::string_view text, bool lenient) {
  std::size_t pos = 0;
  const int year = digits(text, pos, 4, "year");
  expect(text, pos, '-', "year");
  const int month = digits(text, pos, 2, "month");
  expect(text, pos, '-', "month");
  const int day = digits(text, pos, 2, "day");
  const bool date_only = lenient && pos == text.size();
  int hour = 0, minute = 0, second = 0;
  bool has_seconds = false;
  if (!date_only) {
    if (pos >= text.size() ||
        (text[pos] != 'T' && text[pos] != 't' && !(lenient && text[pos] == ' ')))
      throw std::invalid_argument("expected 'T' between date and time at character " +
                                  std::to_string(pos + 1));
    ++pos;
    hour = digits(text, pos, 2, "hour");
    expect(text, pos, ':', "hour");
    minute = digits(text, pos, 2, "minute");
    has_seconds = !lenient || (pos < text.size() && text[pos] == ':');
    if (has_seconds) {
      expect(text, pos, ':', "minute");
      second = digits(text, pos, 2, "second");
    }
  }
  check_range(month, 1, 12, "month");
  check_range(day, 1, days_in_month(year, month), "day");
  check_range(hour, 0, 23, "hour");
  check_range(minute, 0, 59, "minute");
  check_range(second, 0, 60, "second");  // 60: a leap second, counted as the next one

  double fraction = 0;
  if (has_seconds && pos < text.size() && (text[pos] == '.' || (!lenient && text[pos] == ','))) {
    const std::size_t start = pos;
    ++pos;
    while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') ++pos;
    if (pos == start + 1)
      throw std::invalid_argument("expected digits after the decimal mark at character " +
                                  std::to_string(pos + 1));
    // "0.<digits>" parsed correctly rounded, so format_iso8601_utc round-trips exactly.
    std::string decimal = "0." + std::string(text.substr(start + 1, pos - start - 1));
    std::from_chars(decimal.data(), decimal.data() + decimal.size(), fraction);
  }

  std::int64_t offset_s = 0;
  if (date_only || (lenient && pos == text.size())) {
    // no offset: UTC
  } else if (pos < text.size() && (text[pos] == 'Z' || text[pos] == 'z')) {
    ++pos;
  } else if (pos < text.size() && (text[pos] == '+' || text[pos] == '-')) {
    const int sign = text[pos] == '-' ? -1 : 1;
    ++pos;
    const int oh = digits(text, pos, 2, "offset hours");
    if (pos < text.size() && text[pos] == ':') ++pos;
    const int om = digits(text, pos, 2, "offset minutes");
    check_range(oh, 0, 23, "offset hours");
    check_range(om, 0, 59, "offset minutes");
    offset_s = sign * (oh * 3600 + om * 60);
  } else {
    throw std::invalid_argument(
        "expected a UTC offset (Z, +hh:mm or -hh:mm) at character " + std::to_string(pos + 1) +
        ", found " +
        (pos < text.size() ? "'" + std::string(1, text[pos]) + "'" : std::string("the end")));
  }
  if (pos != text.size())
    throw std::invalid_argument("unexpected characters after the UTC offset at character " +
                                std::to_string(pos + 1));

  const std::int64_t whole =
      days_from_civil(year, month, day) * 86400 + hour * 3600 + minute * 60 + second - offset_s;
  return static_cast<double>(whole) + fraction;
}

}  // namespace

double parse_iso8601_utc(std::string_view text) {
  return parse(text, false);
}

std::optional<double> parse_iso8601_lenient(std::string_view text) {
  try {
    return parse(text, true);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

std::string format_iso8601_utc(double unix_seconds) {
  if (!std::isfinite(unix_seconds))
    throw std::invalid_argument("t0 is not a finite number of seconds");
  // 0000-01-01 to 9999-12-31, the years four digits can hold.
  if (unix_seconds < -62167219200.0 || unix_seconds >= 253402300800.0)
    throw std::invalid_argument("t0 is outside the years 0000-9999");
  const double whole = std::floor(unix_seconds);
  const double fraction = unix_seconds - whole;  // exact: both share the ulp of unix_seconds
  const auto total = static_cast<std::int64_t>(whole);
  std::int64_t days = total / 86400, rem = total % 86400;
  if (rem < 0) rem += 86400, days -= 1;
  std::int64_t y;
  int m, d;
  civil_from_days(days, y, m, d);

  char buf[48];
  int n = std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d", static_cast<int>(y), m, d,
                        static_cast<int>(rem / 3600), static_cast<int>(rem / 60 % 60),
                        static_cast<int>(rem % 60));
  std::string out(buf, static_cast<std::size_t>(n));
  if (fraction > 0) out += shortest_fraction(whole, fraction, unix_seconds);
  out += 'Z';
  return out;
}

}  // namespace traverse::base
