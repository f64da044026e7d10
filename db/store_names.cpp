// The words the catalogue stores for statuses, roles and job kinds, and the records both
// backends make from them.
#include "db/accounts.hpp"
#include "db/catalogue.hpp"
#include "db/job_queue.hpp"
#include "db/random_id.hpp"

namespace traverse::db {

std::string_view to_string(SessionStatus s) {
  switch (s) {
    case SessionStatus::live:
      return "live";
    case SessionStatus::queued:
      return "queued";
    case SessionStatus::processing:
      return "processing";
    case SessionStatus::done:
      return "done";
    case SessionStatus::failed:
      return "failed";
  }
  return "failed";
}

std::optional<SessionStatus> session_status_from(std::string_view s) {
  for (auto v : {SessionStatus::live, SessionStatus::queued, SessionStatus::processing,
                 SessionStatus::done, SessionStatus::failed})
    if (to_string(v) == s) return v;
  return std::nullopt;
}

std::string_view to_string(Role r) {
  switch (r) {
    case Role::device:
      return "device";
    case Role::reader:
      return "reader";
    case Role::admin:
      return "admin";
  }
  return "reader";
}

std::optional<Role> role_from(std::string_view s) {
  for (auto v : {Role::device, Role::reader, Role::admin})
    if (to_string(v) == s) return v;
  return std::nullopt;
}

std::string_view to_string(JobKind k) {
  return k == JobKind::finish ? "finish" : "reconstruct";
}

std::optional<JobKind> job_kind_from(std::string_view s) {
  for (auto v : {JobKind::reconstruct, JobKind::finish})
    if (to_string(v) == s) return v;
  return std::nullopt;
}

void JobCounts::add(std::string_view status, int count) {
  if (status == "queued") queued = count;
  if (status == "processing") processing = count;
  if (status == "done") done = count;
  if (status == "failed") failed = count;
}

SessionRecord new_session_record(const NewSession& s) {
  SessionRecord r;
  r.id = random_hex(32);
  r.client_id = s.client_id;
  r.format = s.format;
  r.device_id = s.device_id;
  r.subject_id = s.subject_id;
  r.raw = s.raw;
  r.status = s.status;
  r.params_json = s.params_json.empty() ? "{}" : s.params_json;
  r.token_id = s.token_id;
  return r;
}

}  // namespace traverse::db
