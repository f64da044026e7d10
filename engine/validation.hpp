#pragma once
// Session validation: every stream is checked sample by sample as it enters the engine, and the
// same checks run over a whole session before a reconstruction starts. An issue names the stream,
// the sample index, the field and the value. Issues of one kind are counted, with the first one
// kept in full, so that a long broken stream yields one line, not a million.
//   rejected (error): no accelerometer, a clock that goes backwards or is not finite, a stream
//                     mostly made of unusable samples, a date beyond the year 9999, an
//                     altitude no walk has;
//   flagged (warning): NaN/Inf or impossible values (the sample is dropped), duplicate times
//                     (dropped), gaps (kept: the engine bridges or restarts across them).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "engine/session.hpp"

namespace traverse::engine {

enum class Severity { warning, error };

struct ValidationIssue {
  Severity severity = Severity::warning;
  std::string stream;     // "accelerometer", "gnss", ...
  std::size_t index = 0;  // first sample concerned
  std::string field;      // "t", "x", "pressure_hpa", ...
  double value = 0;
  std::string kind;       // "non_finite", "time_backwards", "duplicate", "impossible", "gap", ...
  std::string message;    // a sentence a person can act on
  std::size_t count = 1;  // occurrences of this kind in this stream
};

struct StreamLimits {
  double max_abs = 0;                   // largest plausible |component| (0: no check)
  double min_value = 0, max_value = 0;  // range of a scalar stream (both 0: no check)
  double max_gap_s = 0;                 // a longer interval is reported as a gap (0: no check)
  const char* unit = "";
};

StreamLimits limits_for(std::string_view stream);

// Heights a walk can have (WGS84 ellipsoid): below the deepest mine and sea floor, above Everest.
inline constexpr double kLowestAltitudeM = -12000.0, kHighestAltitudeM = 10000.0;

class StreamValidator {
 public:
  StreamValidator(std::string stream, StreamLimits limits);
  // Checks the next sample; false if it must be dropped. `values` are named by `fields`.
  bool check(double t, const double* values, const char* const* fields, int n);
  const std::vector<ValidationIssue>& issues() const { return issues_; }
  std::size_t accepted() const { return accepted_; }
  std::size_t seen() const { return seen_; }
  std::size_t dropped() const { return seen_ - accepted_; }
  const std::string& stream() const { return stream_; }

 private:
  void report(Severity s, std::string_view kind, std::string_view field, double value,
              std::string message);
  std::string stream_;
  StreamLimits limits_;
  std::vector<ValidationIssue> issues_;
  std::size_t seen_ = 0, accepted_ = 0;
  double t_prev_ = 0;
  bool have_prev_ = false;
};

struct ValidationReport {
  std::vector<ValidationIssue> issues;
  bool usable() const;
  // The first error as one line ("accelerometer[12].t = 3.2 is before [11].t = 3.3: ...").
  std::string first_error() const;
  std::size_t warnings() const;
};

// Runs the stream checks over a whole session and adds the session-level ones.
ValidationReport validate(const Session& session);
// One line per issue, for logs and the CLI.
std::string describe(const ValidationIssue& issue);

}  // namespace traverse::engine
