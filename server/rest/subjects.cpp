// /api/v1/subjects/{id}: the walker's height, leg length and step model (learnt from sessions
// with GNSS, used for the next ones).
#include <nlohmann/json.hpp>

#include "api/json_limits.hpp"
#include "engine/step_length.hpp"
#include "server/context.hpp"
#include "server/http/auth.hpp"

namespace traverse::server {
namespace {

using nlohmann::json;

json subject_json(const db::SubjectRecord& s) {
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  json model = nullptr;
  if (s.step_a_m && s.step_b_m_per_hz)
    model = {{"a_m", *s.step_a_m}, {"b_m_per_hz", *s.step_b_m_per_hz}};
  return {{"id", s.id},
          {"height_m", opt(s.height_m)},
          {"leg_length_m", opt(s.leg_length_m)},
          {"step_model", model},
          {"sessions_learnt", s.sessions_learnt},
          {"updated_at", s.updated_at.empty() ? json(nullptr) : json(s.updated_at)}};
}

// A number member within [lo, hi], or null to clear it.
bool member(const json& j, const char* name, double lo, double hi, std::optional<double>& out,
            std::string& error) {
  const auto it = j.find(name);
  if (it == j.end()) return true;
  if (it->is_null()) {
    out.reset();
    return true;
  }
  if (!it->is_number() || !(it->get<double>() >= lo && it->get<double>() <= hi)) {
    error = std::string(name) + ": expected a number between " + json(lo).dump() + " and " +
            json(hi).dump() + " (or null), found " + api::json_excerpt(*it);
    return false;
  }
  out = it->get<double>();
  return true;
}

}  // namespace

Response handle_subjects(Context& c, Request& r, std::string_view rest) {
  r.route = "subject";
  if (rest.size() < 2 || rest.find('/', 1) != std::string_view::npos)
    return problem(404, "Not Found", "expected /api/v1/subjects/{id}");
  const std::string id(rest.substr(1));
  if (r.method == "GET") {
    if (auto denied = authorize(r, c.store, Access::read, c.options.public_read)) return *denied;
    const auto s = c.store.subject(id);
    if (!s) return problem(404, "Not Found", "no subject with id '" + id + "'");
    return json_response(200, subject_json(*s).dump());
  }
  if (r.method == "PUT") {
    if (auto denied = authorize(r, c.store, Access::admin, false)) return *denied;
    if (const auto deep = api::json_too_deep(r.body))
      return problem(400, "Bad Request", deep->what());
    const json j = json::parse(r.body, nullptr, false);
    if (j.is_discarded() || !j.is_object())
      return problem(400, "Bad Request",
                     "expected a JSON object {\"height_m\", \"leg_length_m\", "
                     "\"step_model\": {\"a_m\", \"b_m_per_hz\"}}");
    for (const auto& [k, v] : j.items())
      if (k != "id" && k != "height_m" && k != "leg_length_m" && k != "step_model" &&
          k != "sessions_learnt" && k != "updated_at")
        return problem(400, "Bad Request",
                       "unknown member '" + api::text_excerpt(k) +
                           "' (expected height_m, leg_length_m, step_model)");
    if (j.contains("id") && j["id"] != id)
      return problem(400, "Bad Request",
                     "id: the body's id " + api::json_excerpt(j["id"]) +
                         " is not the subject of the URL ('" + id + "')");
    const auto existing = c.store.subject(id);
    db::SubjectRecord s = existing.value_or(db::SubjectRecord{});
    s.id = id;
    std::string error;
    if (!member(j, "height_m", engine::kMinHeightM, engine::kMaxHeightM, s.height_m, error) ||
        !member(j, "leg_length_m", engine::kMinLegLengthM, engine::kMaxLegLengthM, s.leg_length_m,
                error))
      return problem(400, "Bad Request", error);
    if (j.contains("step_model")) {
      const json& m = j["step_model"];
      if (m.is_null()) {
        s.step_a_m.reset();
        s.step_b_m_per_hz.reset();
      } else if (!m.is_object() || !m.contains("a_m") || !m.contains("b_m_per_hz") ||
                 m["a_m"].is_null() || m["b_m_per_hz"].is_null()) {
        // The model is both numbers or none: a null member would leave half a model.
        return problem(400, "Bad Request",
                       "step_model: expected {\"a_m\": …, \"b_m_per_hz\": …} (two numbers) or "
                       "null to clear it, found " +
                           api::json_excerpt(m));
      } else if (!member(m, "a_m", -2, 2, s.step_a_m, error) ||
                 !member(m, "b_m_per_hz", -1, 1, s.step_b_m_per_hz, error)) {
        return problem(400, "Bad Request", "step_model." + error);
      } else {
        const double at_18 = *s.step_a_m + 1.8 * *s.step_b_m_per_hz;
        if (!(at_18 > 0.2 && at_18 < 1.5))
          return problem(400, "Bad Request",
                         "step_model: a_m + 1.8 b_m_per_hz (the step at 1.8 Hz) must be between "
                         "0.2 and 1.5 m, found " +
                             json(at_18).dump());
      }
    }
    c.store.put_subject(s);
    Response resp = json_response(existing ? 200 : 201, subject_json(*c.store.subject(id)).dump());
    if (!existing) resp.headers.emplace_back("Location", c.base_url + "/api/v1/subjects/" + id);
    return resp;
  }
  return problem(405, "Method Not Allowed", r.method + " on a subject: use GET or PUT");
}

Response handle_health(Context& c, Request&) {
  const db::JobCounts j = c.store.job_counts();
  json body = {{"status", "ok"},
               {"version", "0.1.0"},
               {"jobs",
                {{"queued", j.queued},
                 {"processing", j.processing},
                 {"done", j.done},
                 {"failed", j.failed}}}};
  return json_response(200, body.dump());
}

}  // namespace traverse::server
