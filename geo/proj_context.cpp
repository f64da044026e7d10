#include "geo/proj_context.hpp"

#include <proj.h>

#include <new>

namespace traverse::geo::detail {

void PjDeleter::operator()(PJconsts* pj) const {
  proj_destroy(pj);
}

ProjContext::ProjContext() : context_(proj_context_create()) {
  if (!context_) throw std::bad_alloc();
  proj_log_func(context_, this, &ProjContext::log);
  proj_log_level(context_, PJ_LOG_ERROR);
}

ProjContext::~ProjContext() {
  proj_context_destroy(context_);
}

void ProjContext::log(void* self, int level, const char* message) {
  if (level > PJ_LOG_ERROR || !message) return;
  std::string& log = static_cast<ProjContext*>(self)->log_;
  if (!log.empty()) log += "; ";
  log += message;
}

std::string ProjContext::error(const PJconsts* pj) const {
  std::string text;
  if (const int err = pj ? proj_errno(pj) : proj_context_errno(context_); err != 0) {
    if (const char* s = proj_context_errno_string(context_, err)) text = s;
  }
  // PROJ numbers some failures without words ("Unknown error (code 4096)"): its log says more.
  if (!log_.empty() && text.rfind("Unknown error", 0) == 0) return log_;
  if (!log_.empty() && log_ != text) text += text.empty() ? log_ : " (" + log_ + ")";
  return text.empty() ? "no reason given" : text;
}

}  // namespace traverse::geo::detail
