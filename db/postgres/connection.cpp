#include "db/postgres/connection.hpp"

#include <libpq-fe.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <regex>

namespace traverse::db::pg {
namespace {

std::string sql_shown(std::string_view sql) {
  return std::string(sql.substr(0, 160)) + (sql.size() > 160 ? "…" : "");
}

[[noreturn]] void fail(const PGresult* r, const PGconn* c, std::string_view sql) {
  const char* state = r ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  std::string message = r ? PQresultErrorMessage(r) : PQerrorMessage(c);
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  const std::string what = "PostgreSQL: " + message + " (in: " + sql_shown(sql) + ")";
  const std::string code = state ? state : "";
  // Class 53, insufficient resources: disk full, out of memory, too many connections. The same
  // write may succeed later.
  if (code.rfind("53", 0) == 0) throw StorageFull(what);
  throw Error(what, code);
}

// Notices (a NOTICE from CREATE … IF NOT EXISTS) are not errors; nobody reads them.
void quiet(void*, const char*) {}

}  // namespace

Params& Params::add(std::nullptr_t) {
  values_.emplace_back(std::nullopt);
  binary_.push_back(0);
  return *this;
}

Params& Params::add(std::string_view text) {
  values_.emplace_back(std::string(text));
  binary_.push_back(0);
  return *this;
}

Params& Params::add(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest exact form
  if (ec != std::errc()) throw StoreError("cannot write a number parameter");
  return add(std::string_view(buf, static_cast<std::size_t>(end - buf)));
}

Params& Params::add(std::int64_t v) {
  return add(std::string_view(std::to_string(v)));
}

Params& Params::add_bytes(std::string_view bytes) {
  values_.emplace_back(std::string(bytes));
  binary_.push_back(1);
  return *this;
}

Result& Result::operator=(Result&& o) noexcept {
  if (this != &o) {
    PQclear(r_);
    r_ = o.r_;
    o.r_ = nullptr;
  }
  return *this;
}

Result::~Result() {
  PQclear(r_);
}

int Result::rows() const {
  return PQntuples(r_);
}

std::int64_t Result::affected() const {
  const char* n = PQcmdTuples(r_);
  return n && *n ? std::strtoll(n, nullptr, 10) : 0;
}

bool Result::is_null(int row, int col) const {
  return PQgetisnull(r_, row, col) != 0;
}

std::string_view Result::view(int row, int col) const {
  return {PQgetvalue(r_, row, col), static_cast<std::size_t>(PQgetlength(r_, row, col))};
}

std::int64_t Result::integer(int row, int col) const {
  const auto v = view(row, col);
  std::int64_t n = 0;
  std::from_chars(v.data(), v.data() + v.size(), n);
  return n;
}

double Result::real(int row, int col) const {
  const auto v = view(row, col);
  double d = 0;
  // PostgreSQL writes the shortest exact form (extra_float_digits 1), NaN and ±Infinity.
  if (std::from_chars(v.data(), v.data() + v.size(), d).ec != std::errc())
    d = std::strtod(std::string(v).c_str(), nullptr);
  return d;
}

bool Result::boolean(int row, int col) const {
  return view(row, col) == "t";
}

std::optional<double> Result::optional_real(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return real(row, col);
}

std::optional<int> Result::optional_int(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return static_cast<int>(integer(row, col));
}

std::string Result::bytes(int row, int col) const {
  std::size_t n = 0;
  unsigned char* raw =
      PQunescapeBytea(reinterpret_cast<const unsigned char*>(PQgetvalue(r_, row, col)), &n);
  if (!raw) throw StoreError("PostgreSQL: cannot decode a bytea value (out of memory?)");
  std::string out(reinterpret_cast<const char*>(raw), n);
  PQfreemem(raw);
  return out;
}

Connection::Connection(const std::string& conninfo) : c_(PQconnectdb(conninfo.c_str())) {
  if (!c_) throw StoreError("PostgreSQL: out of memory connecting to " + redacted(conninfo));
  if (PQstatus(c_) != CONNECTION_OK) {
    std::string message = PQerrorMessage(c_);
    while (!message.empty() && message.back() == '\n') message.pop_back();
    PQfinish(c_);
    c_ = nullptr;
    throw StoreError("cannot connect to the PostgreSQL store " + redacted(conninfo) + ": " +
                     message);
  }
  PQsetNoticeProcessor(c_, quiet, nullptr);
}

Connection::~Connection() {
  PQfinish(c_);
}

Result Connection::exec(std::string_view sql, const Params& params) {
  const std::string text(sql);
  std::vector<const char*> values;
  std::vector<int> lengths;
  values.reserve(params.values_.size());
  for (const auto& v : params.values_) {
    values.push_back(v ? v->data() : nullptr);
    lengths.push_back(v ? static_cast<int>(v->size()) : 0);
  }
  PGresult* r = PQexecParams(c_, text.c_str(), params.size(), nullptr, values.data(),
                             lengths.data(), params.binary_.data(), 0);
  const auto status = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    Result owned(r);  // freed on the way out
    fail(r, c_, sql);
  }
  return Result(r);
}

void Connection::exec_script(std::string_view sql) {
  const std::string text(sql);
  PGresult* r = PQexec(c_, text.c_str());
  const auto status = r ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  Result owned(r);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) fail(r, c_, sql);
}

bool Connection::healthy() const {
  return c_ && PQstatus(c_) == CONNECTION_OK;
}

Transaction::Transaction(Connection& c, std::string_view begin) : c_(c) {
  c_.exec(begin);
}

Transaction::~Transaction() {
  if (!open_) return;
  try {
    if (c_.healthy()) c_.exec("ROLLBACK");
  } catch (...) {  // the connection broke: the server rolls back by itself
  }
}

void Transaction::rollback() {
  open_ = false;
  c_.exec("ROLLBACK");
}

void Transaction::commit() {
  open_ = false;
  c_.exec("COMMIT");
}

Pool::Pool(std::string conninfo, int max_size)
    : conninfo_(std::move(conninfo)), max_size_(max_size < 1 ? 1 : max_size) {
  free_.push_back(std::make_unique<Connection>(conninfo_));
}

Pool::Lease::~Lease() {
  if (!c_) return;
  std::lock_guard lock(pool_->mu_);
  --pool_->out_;
  if (c_->healthy()) pool_->free_.push_back(std::move(c_));
  pool_->available_.notify_one();
}

Pool::Lease Pool::acquire() {
  std::unique_lock lock(mu_);
  available_.wait(lock, [&] { return !free_.empty() || out_ < max_size_; });
  ++out_;
  if (!free_.empty()) {
    auto c = std::move(free_.back());
    free_.pop_back();
    return Lease(*this, std::move(c));
  }
  lock.unlock();
  try {
    return Lease(*this, std::make_unique<Connection>(conninfo_));
  } catch (...) {
    lock.lock();
    --out_;
    available_.notify_one();
    throw;
  }
}

bool is_postgres_uri(std::string_view s) {
  return s.rfind("postgresql://", 0) == 0 || s.rfind("postgres://", 0) == 0;
}

std::string redacted(std::string_view conninfo) {
  std::string s(conninfo);
  // URI: scheme://user:password@host…
  static const std::regex uri_password(R"(^(postgres(?:ql)?://[^:/@?]*):[^@/?]*@)");
  s = std::regex_replace(s, uri_password, "$1:***@");
  // key=value: password=… (quoted or not), and ?password=… in a URI's query
  static const std::regex kv_password(R"((password\s*=\s*)('([^'\\]|\\.)*'|[^\s&]*))",
                                      std::regex::icase);
  return std::regex_replace(s, kv_password, "$1***");
}

}  // namespace traverse::db::pg
