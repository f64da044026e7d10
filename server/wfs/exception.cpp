#include "server/wfs/exception.hpp"

#include "server/wfs/xml_writer.hpp"

namespace traverse::server {

const char* to_string(WfsVersion v) {
  switch (v) {
    case WfsVersion::v1_0_0:
      return "1.0.0";
    case WfsVersion::v1_1_0:
      return "1.1.0";
    case WfsVersion::v2_0_0:
      return "2.0.0";
  }
  return "2.0.0";
}

Response wfs_exception_response(WfsVersion v, const WfsException& e) {
  XmlWriter w;
  if (v == WfsVersion::v1_0_0) {
    w.start("ServiceExceptionReport")
        .attr("xmlns", "http://www.opengis.net/ogc")
        .attr("version", "1.2.0")
        .start("ServiceException")
        .attr("code", e.code);
    if (!e.locator.empty()) w.attr("locator", e.locator);
    w.text(e.what()).end().end();
  } else {
    // OWS 1.1 for WFS 2.0; WFS 1.1 is built on OWS 1.0.
    const bool v2 = v == WfsVersion::v2_0_0;
    w.start("ows:ExceptionReport")
        .attr("xmlns:ows", v2 ? "http://www.opengis.net/ows/1.1" : "http://www.opengis.net/ows")
        .attr("version", v2 ? "2.0.0" : "1.0.0")
        .attr("xml:lang", "en")
        .start("ows:Exception")
        .attr("exceptionCode", e.code);
    if (!e.locator.empty()) w.attr("locator", e.locator);
    w.element("ows:ExceptionText", e.what()).end().end();
  }
  Response r;
  r.status = e.status;
  r.content_type = "application/xml; charset=utf-8";
  r.body = w.take();
  return r;
}

}  // namespace traverse::server
