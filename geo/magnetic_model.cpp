// Which World Magnetic Model applies on a date, and the calendar arithmetic to say so.
#include "geo/magnetic_model.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "geo/wmm_coefficients.hpp"
#include "geo/wmm_synthesis.hpp"

namespace traverse::geo {
namespace {

constexpr double kModelSpanYears = 5.0;  // each WMM is issued for five years from its epoch
constexpr double kExtrapolationYears = 10.0;

// The model whose span [epoch, epoch + 5) holds the date, else the nearest one: outside every
// span an extrapolated model beats none, and the compass needs some declination.
const WmmCoefficients& model_for(double year) {
  const WmmCoefficients* nearest = &kWmmModels[0];
  double nearest_distance = INFINITY;
  for (int i = 0; i < kWmmModelCount; ++i) {
    const WmmCoefficients& model = kWmmModels[i];
    const double start = model.epoch, end = model.epoch + kModelSpanYears;
    if (year >= start && year < end) return model;
    const double distance = year < start ? start - year : year - end;
    if (distance < nearest_distance) {
      nearest = &model;
      nearest_distance = distance;
    }
  }
  return *nearest;
}

}  // namespace

MagneticField wmm_field(double lat_deg, double lon_deg, double height_m, double decimal_year) {
  if (!std::isfinite(decimal_year)) {
    std::ostringstream message;
    message << "wmm: decimal year must be finite, got " << decimal_year;
    throw std::invalid_argument(message.str());
  }
  return wmm_synthesis(model_for(decimal_year), lat_deg, lon_deg, height_m, decimal_year);
}

double decimal_year(double unix_seconds) {
  using namespace std::chrono;
  if (!has_decimal_year(unix_seconds)) {
    std::ostringstream message;
    message << "decimal_year: seconds since 1970 must be finite and within ±1e11, got "
            << unix_seconds;
    throw std::invalid_argument(message.str());
  }
  const auto day = sys_days(days(static_cast<long long>(std::floor(unix_seconds / 86400.0))));
  const year y = year_month_day(day).year();
  const auto seconds_at = [](year_month_day date) {
    return duration<double>(sys_days(date).time_since_epoch()).count();
  };
  const double start = seconds_at(y / January / 1), end = seconds_at((y + years(1)) / January / 1);
  return int(y) + (unix_seconds - start) / (end - start);
}

YearSpan wmm_reach() {
  YearSpan span{INFINITY, -INFINITY};
  for (int i = 0; i < kWmmModelCount; ++i) {
    span.first = std::min(span.first, kWmmModels[i].epoch - kExtrapolationYears);
    span.last = std::max(span.last, kWmmModels[i].epoch + kModelSpanYears + kExtrapolationYears);
  }
  return span;
}

bool wmm_reaches(double unix_seconds) {
  if (!has_decimal_year(unix_seconds)) return false;
  const double year = decimal_year(unix_seconds);
  const YearSpan span = wmm_reach();
  return year >= span.first && year < span.last;
}

}  // namespace traverse::geo
