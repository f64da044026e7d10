#include "db/sqlite_connection.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>

#include "db/gpkg_functions.hpp"

namespace traverse::db::sqlite {

namespace {

// SQLITE_FULL, or an I/O error whose cause was a full disk or quota.
bool storage_full(sqlite3* db) {
  if ((sqlite3_extended_errcode(db) & 0xff) == SQLITE_FULL) return true;
  const int e = sqlite3_system_errno(db);
  return (sqlite3_extended_errcode(db) & 0xff) == SQLITE_IOERR && (e == ENOSPC || e == EDQUOT);
}

// SQLite's "disk I/O error" and "unable to open database file" leave out why; the system's
// error says it ("No space left on device", "Permission denied").
std::string sqlite_message(sqlite3* db, std::string message) {
  const int primary = sqlite3_extended_errcode(db) & 0xff;
  const int e = sqlite3_system_errno(db);
  if ((primary == SQLITE_IOERR || primary == SQLITE_CANTOPEN) && e != 0)
    message += std::string(": ") + std::strerror(e);
  return message;
}

[[noreturn]] void throw_error(sqlite3* db, const std::string& message) {
  if (storage_full(db)) throw StorageFull(message);
  throw StoreError(message);
}

}  // namespace

Connection::Connection(const std::string& path, Role role, int busy_timeout_ms) {
  const int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite_message(db_, sqlite3_errmsg(db_)) : "out of memory";
    sqlite3_close(db_);
    throw StoreError("cannot open " + path + ": " + msg);
  }
  sqlite3_extended_result_codes(db_, 1);
  try {
    sqlite3_busy_timeout(db_, busy_timeout_ms);
    register_gpkg_functions(db_);
    if (role == Role::writer) exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA foreign_keys=ON; PRAGMA synchronous=FULL;");
    if (role == Role::reader) exec("PRAGMA query_only=ON");
  } catch (const StorageFull& e) {
    sqlite3_close(db_);
    throw StorageFull(path + ": " + e.what());
  } catch (const StoreError& e) {
    sqlite3_close(db_);
    throw StoreError(path + ": " + e.what());  // which file is "not a database"
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

Connection::~Connection() {
  sqlite3_close(db_);
}

void Connection::fail(std::string_view what) const {
  throw_error(
      db_, "sqlite: " + sqlite_message(db_, sqlite3_errmsg(db_)) + " (" + std::string(what) + ")");
}

void Connection::set_deadline(std::optional<std::chrono::steady_clock::time_point> at) {
  if (at) deadline_ = *at;
  // The handler is installed or removed only when that changes: moving the deadline of a
  // statement that steps row by row is then one store, not two calls into SQLite per row.
  if (at.has_value() == deadline_on_) return;
  deadline_on_ = at.has_value();
  if (deadline_on_)
    sqlite3_progress_handler(db_, kProgressSteps, &Connection::on_progress, this);
  else
    sqlite3_progress_handler(db_, 0, nullptr, nullptr);
}

int Connection::on_progress(void* self) {
  return std::chrono::steady_clock::now() >= static_cast<Connection*>(self)->deadline_ ? 1 : 0;
}

void Connection::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw_error(db_, "sqlite: " + sqlite_message(db_, msg) + " (in: " + sql.substr(0, 120) + ")");
  }
}

Statement::Statement(Connection& c, std::string_view sql) : conn_(c) {
  if (sqlite3_prepare_v3(c.get(), sql.data(), static_cast<int>(sql.size()), 0, &stmt_, nullptr) !=
      SQLITE_OK)
    c.fail("preparing: " + std::string(sql.substr(0, 120)));
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

void Statement::check_bind(int rc) {
  if (rc != SQLITE_OK) conn_.fail("binding parameter " + std::to_string(next_));
  ++next_;
}

Statement& Statement::bind(std::nullptr_t) {
  check_bind(sqlite3_bind_null(stmt_, next_));
  return *this;
}
Statement& Statement::bind(std::string_view text) {
  check_bind(
      sqlite3_bind_text64(stmt_, next_, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  return *this;
}
Statement& Statement::bind(double v) {
  check_bind(sqlite3_bind_double(stmt_, next_, v));
  return *this;
}
Statement& Statement::bind(std::int64_t v) {
  check_bind(sqlite3_bind_int64(stmt_, next_, v));
  return *this;
}
Statement& Statement::bind(const std::optional<double>& v) {
  return v ? bind(*v) : bind(nullptr);
}
Statement& Statement::bind(const std::optional<int>& v) {
  return v ? bind(*v) : bind(nullptr);
}
Statement& Statement::bind(const std::optional<std::string>& v) {
  return v ? bind(std::string_view(*v)) : bind(nullptr);
}
Statement& Statement::bind_blob(std::string_view bytes) {
  check_bind(sqlite3_bind_blob64(stmt_, next_, bytes.data(), bytes.size(), SQLITE_TRANSIENT));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  conn_.fail(std::string("running: ") + sqlite3_sql(stmt_));
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  next_ = 1;
}

bool Statement::is_null(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}
int Statement::type(int col) const {
  return sqlite3_column_type(stmt_, col);
}
std::string Statement::blob(int col) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, col));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}
std::string Statement::text(int col) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
  return p ? std::string(p, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}
double Statement::real(int col) const {
  return sqlite3_column_double(stmt_, col);
}
std::int64_t Statement::integer(int col) const {
  return sqlite3_column_int64(stmt_, col);
}
std::optional<double> Statement::optional_real(int col) const {
  if (is_null(col)) return std::nullopt;
  return real(col);
}
std::optional<int> Statement::optional_int(int col) const {
  if (is_null(col)) return std::nullopt;
  return static_cast<int>(integer(col));
}

WriteTransaction::WriteTransaction(Connection& c) : conn_(c) {
  c.exec("BEGIN IMMEDIATE");
}

WriteTransaction::~WriteTransaction() {
  if (open_) sqlite3_exec(conn_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
}

namespace {
std::atomic<std::uint64_t> commits{0};
}  // namespace

std::uint64_t WriteTransaction::generation() {
  return commits.load(std::memory_order_acquire);
}

void WriteTransaction::commit() {
  conn_.exec("COMMIT");
  open_ = false;
  commits.fetch_add(1, std::memory_order_acq_rel);
}

}  // namespace traverse::db::sqlite
