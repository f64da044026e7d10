#pragma once
// A PROJ context of one's own. PROJ objects are not thread-safe, but objects created on distinct
// contexts may be used in distinct threads; the context also keeps what PROJ logs, so that an
// error can say what PROJ said. Internal to geo/: <proj.h> stays in the .cpp files.
#include <memory>
#include <string>

struct pj_ctx;    // PJ_CONTEXT in <proj.h>
struct PJconsts;  // PJ in <proj.h>

namespace traverse::geo::detail {

struct PjDeleter {
  void operator()(PJconsts* pj) const;
};
using Pj = std::unique_ptr<PJconsts, PjDeleter>;

class ProjContext {
 public:
  ProjContext();
  ~ProjContext();
  ProjContext(const ProjContext&) = delete;
  ProjContext& operator=(const ProjContext&) = delete;

  pj_ctx* get() const { return context_; }

  // PROJ's own words on the last failure: the error text of `pj` (of the context when null) and
  // what PROJ logged since clear().
  std::string error(const PJconsts* pj = nullptr) const;
  void clear() { log_.clear(); }

 private:
  static void log(void* self, int level, const char* message);

  pj_ctx* context_;
  std::string log_;
};

}  // namespace traverse::geo::detail
