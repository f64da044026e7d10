#pragma once
// What a reconstruction stores for a session: its features (steps, trajectory, GNSS fixes,
// control points), its summary and trajectory document, and what it taught the subject. Written
// whole, replacing an earlier one: by the job queue when a job finishes, by the catalogue for a
// live session's partial result.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "db/accounts.hpp"

namespace traverse::db {

struct StepRow {
  int index = 0;
  double t = 0;                     // s since t0
  std::optional<double> time_unix;  // UTC when t0 is known
  double lon = 0, lat = 0, alt = 0;
  double length_m = 0, frequency_hz = 0, azimuth_deg = 0;
  std::string azimuth_source, motion, vertical_mode;
  std::string altitude_datum = "start";  // start or ellipsoid (engine/altitude_datum.hpp)
  bool disturbed = false;
  double sigma_e_m = 0, sigma_n_m = 0, rho_en = 0, altitude_m = 0;
  std::optional<int> floor;
};
struct TrajectoryRow {
  std::vector<std::array<double, 3>> coordinates;  // lon, lat, alt: the start, then every step
  std::optional<double> start_unix, end_unix;
  double distance_m = 0, duration_s = 0;
  int steps = 0;
  std::string mode = "post";  // post or realtime
  std::string quality_json = "{}";
};
struct FixRow {
  double t = 0;
  std::optional<double> time_unix;
  double lon = 0, lat = 0, alt = 0, h_acc_m = 0;
  bool accepted = false;
  std::string reason;
  std::optional<double> innovation_m;
};
struct ControlPointRow {
  double t = 0;
  double lon = 0, lat = 0;
  std::optional<double> alt;
  double sigma_m = 0;
  std::optional<int> floor;
  std::string name;
};
struct SessionResult {
  std::vector<StepRow> steps;
  TrajectoryRow trajectory;
  std::vector<FixRow> fixes;
  std::vector<ControlPointRow> control_points;
  std::string summary_json = "{}";  // stored in sessions.summary_json
  std::string geojson;  // the FeatureCollection `traverse reconstruct` writes (EPSG:4326)
  // The subject's step model as this walk taught it (GNSS calibration): stored with the result,
  // so that whoever sees the session done also sees what it taught.
  std::optional<SubjectRecord> learnt_subject;
};

}  // namespace traverse::db
