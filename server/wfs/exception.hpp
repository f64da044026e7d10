#pragma once
// WFS errors: what went wrong (an OWS exception code and the parameter it concerns) and how it
// is answered (ows:ExceptionReport for 2.0.0 and 1.1.0, ServiceExceptionReport for 1.0.0).
#include <stdexcept>
#include <string>

#include "server/http/http.hpp"

namespace traverse::server {

enum class WfsVersion { v1_0_0, v1_1_0, v2_0_0 };
const char* to_string(WfsVersion v);  // "2.0.0", …

struct WfsException : std::runtime_error {
  // code: "InvalidParameterValue", "MissingParameterValue", "OperationNotSupported",
  // "OperationParsingFailed", "VersionNegotiationFailed", "NotFound", "NoApplicableCode", …
  WfsException(std::string code_, std::string locator_, const std::string& message,
               int status_ = 400)
      : std::runtime_error(message),
        code(std::move(code_)),
        locator(std::move(locator_)),
        status(status_) {}
  std::string code;
  std::string locator;  // the parameter (or element) at fault, may be empty
  int status;
};

// The exception document in the version's form, as an HTTP response with e.status.
Response wfs_exception_response(WfsVersion v, const WfsException& e);

}  // namespace traverse::server
