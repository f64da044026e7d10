#pragma once
// /wfs: the Web Feature Service (2.0.0, 1.1.0, 1.0.0; read-only) over the stored features.
// handle_wfs itself is declared in server/context.hpp beside the other handlers.
#include <string>
#include <utility>
#include <vector>

#include "server/http/http.hpp"

namespace traverse::server {

// The KVP of a paged GetFeature with STARTINDEX (and COUNT) replaced: the next/previous links.
std::string wfs_page_url(const std::string& service_url,
                         const std::vector<std::pair<std::string, std::string>>& kvp,
                         long long start_index, long long count);

// A refused authorization (401, 403) as the service's own exception report, its
// WWW-Authenticate kept (QGIS then asks for credentials).
Response wfs_refusal(const Request& r, const Response& denied);

}  // namespace traverse::server
