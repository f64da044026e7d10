#pragma once
// Accounts: who walks (subjects and their step models), with what (devices), and who may ask
// (API tokens, of which only the SHA-256 is kept).
//
// Safe from several threads at once; errors are StoreError. Every write is one transaction.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/store_error.hpp"

namespace traverse::db {

// A walker as the accounts keep them, across sessions: the sizes given (PUT /subjects) and the
// step model their walks with GNSS taught. Not the engine's traverse::Subject, which is what one
// recording says about its walker; the server fills the one from the other where they meet.
struct SubjectRecord {
  std::string id;
  std::optional<double> height_m, leg_length_m;
  std::optional<double> step_a_m, step_b_m_per_hz;  // step model length = a + b f
  int sessions_learnt = 0;                          // sessions with GNSS that taught the model
  std::string updated_at;
};

// A device as the accounts keep it: the row of the devices table, its columns as text. An empty
// field is one an upload did not give, and keeps what was known (touch_device); the engine's
// traverse::Device is one recording's description, its placement an enum, converted at the
// server (the store does not see the engine).
struct DeviceRecord {
  std::string id, model, placement, forward_axis, calibration_json = "{}", last_seen;
};

enum class Role { device, reader, admin };
std::string_view to_string(Role r);
std::optional<Role> role_from(std::string_view s);
struct TokenRecord {
  std::string id;  // short public id, shown by `token list`, used by `token revoke`
  std::string name;
  Role role = Role::reader;
  std::string created_at;
  bool revoked = false;
};

class Accounts {
 public:
  virtual ~Accounts() = default;

  // Subjects and devices.
  virtual std::optional<SubjectRecord> subject(const std::string& id) const = 0;
  virtual void put_subject(const SubjectRecord& s) = 0;  // insert or replace
  virtual void touch_device(const DeviceRecord& d) = 0;  // insert or update, last_seen = now
  virtual std::optional<DeviceRecord> device(const std::string& id) const = 0;

  // Tokens: only the SHA-256 of a token is stored. create_token returns the record; the token
  // itself is made by the caller (and shown once).
  virtual TokenRecord create_token(const std::string& token, const std::string& name,
                                   Role role) = 0;
  virtual std::optional<TokenRecord> find_token(const std::string& token) const = 0;  // not revoked
  virtual std::vector<TokenRecord> tokens() const = 0;
  virtual bool revoke_token(const std::string& id_or_name) = 0;
  virtual int count_tokens(Role role) const = 0;
};

}  // namespace traverse::db
