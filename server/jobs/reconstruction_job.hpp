#pragma once
// What a worker does with a stored upload: parse it, check it, reconstruct the walk (engine),
// georeference it (geo) and turn it into the rows the store keeps. Also used at upload time to
// refuse, before anything is stored, what could never be reconstructed.
#include <optional>
#include <string>
#include <string_view>

#include "api/zip_reader.hpp"
#include "db/store.hpp"
#include "engine/engine.hpp"
#include "geo/georeference.hpp"

namespace traverse::server {

// Why an upload or a job cannot go on: `status` is the HTTP status an upload gets (400 the bytes
// do not parse, 422 they parse but cannot be reconstructed); `detail` names the field, line or
// sample.
struct InputError {
  int status = 400;
  std::string detail;
};

// Reconstruction parameters (sessions.params): subject overrides and engine options.
struct ReconstructionParams {
  engine::Mode mode = engine::Mode::post;
  std::optional<double> height_m, leg_length_m, step_a_m, step_b_m_per_hz;
  std::optional<double> declination_deg, grid_azimuth_deg, storey_height_m;
  // Without a grid azimuth, learn the building's walls from the sessions stored there
  // (building_walls.hpp); false keeps every session to its own sensors.
  bool learn_walls = true;
};
// From a JSON object; nullopt with `error` set when a member has the wrong type or range.
std::optional<ReconstructionParams> parse_params(std::string_view json, std::string& error);
std::string params_json(const ReconstructionParams& p);

struct ParsedUpload {
  engine::Session session;
  std::string format;  // the format detected (or forced)
  std::vector<std::string> notes;
};
// Parses and validates; nullopt with `error` filled for input that cannot be reconstructed.
// `budget`: what a zip export may inflate to (the upload route ties it to --max-upload-mb).
std::optional<ParsedUpload> parse_upload(std::string_view bytes, std::string_view format,
                                         InputError& error, const api::InflateBudget& budget = {});

// The whole reconstruction of a parsed session. The subject's learnt step model is used unless
// the parameters give one; `learnt` receives what this session taught about the subject (GNSS).
// `building_walls`: the walls of the stored sessions around the start, used as the building's
// grid when the parameters give none, allow it, and the evidence is strong enough.
db::SessionResult reconstruct_session(engine::Session session, const ReconstructionParams& params,
                                      const std::optional<db::SubjectRecord>& subject,
                                      std::optional<db::SubjectRecord>* learnt,
                                      const engine::WallEvidence& building_walls = {});

// The rows of a reconstruction (also of a live session's steps so far): `session` gives the
// metadata and t0, `r` the steps, fixes and summary, `placement` where its steps are.
db::SessionResult result_rows(const engine::Session& session,
                              const traverse::engine::Reconstruction& r,
                              const geo::Placement& placement, engine::Mode mode,
                              const std::string& field_note);

}  // namespace traverse::server
