#pragma once
// Who is asking: a token as "Authorization: Bearer T", as HTTP Basic with any user name and the
// token as password (how QGIS and GDAL authenticate), or as ?token=T (Sensor Logger's push URL).
#include <optional>
#include <string>

#include "db/accounts.hpp"
#include "server/http/http.hpp"

namespace traverse::server {

// The token the request carries, empty when none.
std::string request_token(const Request& r);

enum class Access { read, upload, admin };

// nullopt when allowed; else the 401 (no or unknown token) or 403 (wrong role) to answer.
// When allowed by a token, `who` (if given) receives its record: one look-up serves both.
std::optional<Response> authorize(const Request& r, const db::Accounts& accounts, Access need,
                                  bool public_read, db::TokenRecord* who = nullptr);

// Whose sessions an upload or push by `uploader` may reach: a device token's id (only the
// sessions it made), or empty for an admin token (every session, as before tokens were told
// apart).
std::string upload_scope(const db::TokenRecord& uploader);

// A new random token: "trv_" and 43 characters of base64url (256 bits).
std::string new_token();

}  // namespace traverse::server
