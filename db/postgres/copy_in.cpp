#include "db/postgres/copy_in.hpp"

#include <libpq-fe.h>

namespace traverse::db::pg {
namespace {

constexpr std::size_t kChunk = 1 << 20;  // bytes handed to libpq at once

[[noreturn]] void fail(PGconn* c, const std::string& table, std::string_view what) {
  std::string message = PQerrorMessage(c);
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  throw StoreError("PostgreSQL: COPY " + table + " " + std::string(what) + ": " + message);
}

// The results of the finished COPY: the last one is its verdict.
void check_results(PGconn* c, const std::string& table) {
  std::string error, state;
  while (PGresult* r = PQgetResult(c)) {
    if (PQresultStatus(r) != PGRES_COMMAND_OK && error.empty()) {
      error = PQresultErrorMessage(r);
      const char* s = PQresultErrorField(r, PG_DIAG_SQLSTATE);
      state = s ? s : "";
    }
    PQclear(r);
  }
  if (error.empty()) return;
  while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
  const std::string what = "PostgreSQL: COPY " + table + ": " + error;
  if (state.rfind("53", 0) == 0) throw StorageFull(what);
  throw Error(what, state);
}

}  // namespace

CopyIn::CopyIn(Connection& c, std::string_view table, std::string_view columns)
    : c_(c), table_(table) {
  const std::string sql =
      "COPY " + table_ + " (" + std::string(columns) + ") FROM STDIN (FORMAT text)";
  PGresult* r = PQexec(c_.get(), sql.c_str());
  const auto status = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  Result owned(r);
  if (status != PGRES_COPY_IN) {
    open_ = false;
    const char* s = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
    std::string message = r ? PQresultErrorMessage(r) : PQerrorMessage(c_.get());
    while (!message.empty() && (message.back() == '\n' || message.back() == ' '))
      message.pop_back();
    throw Error("PostgreSQL: " + message + " (in: " + sql + ")", s ? s : "");
  }
  buffer_.reserve(kChunk + kChunk / 4);
}

CopyIn::~CopyIn() {
  if (!open_) return;
  // Aborting makes the server fail the COPY, and with it the transaction.
  if (PQputCopyEnd(c_.get(), "aborted by traverse") == 1)
    while (PGresult* r = PQgetResult(c_.get())) PQclear(r);
}

void CopyIn::separate() {
  if (row_started_) buffer_ += '\t';
  row_started_ = true;
}

CopyIn& CopyIn::text(std::string_view value) {
  separate();
  for (const char ch : value) {
    switch (ch) {
      case '\\':
        buffer_ += "\\\\";
        break;
      case '\t':
        buffer_ += "\\t";
        break;
      case '\n':
        buffer_ += "\\n";
        break;
      case '\r':
        buffer_ += "\\r";
        break;
      default:
        buffer_ += ch;
    }
  }
  return *this;
}

CopyIn& CopyIn::null() {
  separate();
  buffer_ += "\\N";
  return *this;
}

void CopyIn::end_row() {
  buffer_ += '\n';
  row_started_ = false;
  ++rows_;
  if (buffer_.size() >= kChunk) flush();
}

void CopyIn::flush() {
  if (buffer_.empty()) return;
  if (PQputCopyData(c_.get(), buffer_.data(), static_cast<int>(buffer_.size())) != 1)
    fail(c_.get(), table_, "sending rows");
  buffer_.clear();
}

std::int64_t CopyIn::finish() {
  flush();
  open_ = false;
  if (PQputCopyEnd(c_.get(), nullptr) != 1) fail(c_.get(), table_, "ending");
  check_results(c_.get(), table_);
  return rows_;
}

}  // namespace traverse::db::pg
