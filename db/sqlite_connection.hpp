#pragma once
// A thin RAII layer over the SQLite C API: a connection, a prepared statement with positional
// binding, and a write transaction (BEGIN IMMEDIATE). Errors become StoreError naming the SQL.
// A Connection is not shared between threads without a lock (opened SQLITE_OPEN_NOMUTEX).
#include <sqlite3.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "db/store_error.hpp"

namespace traverse::db::sqlite {

class Connection {
 public:
  // Opens (creating) the file with WAL, foreign keys, synchronous=FULL and a busy timeout, and
  // registers the GeoPackage SQL functions the R-tree triggers call. A reader is query_only.
  enum class Role { writer, reader };
  Connection(const std::string& path, Role role, int busy_timeout_ms);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  sqlite3* get() const { return db_; }
  void exec(const std::string& sql);  // one or more statements, no parameters
  int changes() const { return sqlite3_changes(db_); }
  std::int64_t last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
  [[noreturn]] void fail(std::string_view what) const;

  // Until cleared (nullopt), a statement still running at `at` stops with SQLITE_INTERRUPT.
  // Checked every kProgressSteps virtual machine instructions (tens of microseconds apart).
  void set_deadline(std::optional<std::chrono::steady_clock::time_point> at);

 private:
  static constexpr int kProgressSteps = 1000;
  static int on_progress(void* self);
  sqlite3* db_ = nullptr;
  std::chrono::steady_clock::time_point deadline_{};
  bool deadline_on_ = false;
};

class Statement {
 public:
  Statement(Connection& c, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Each bind fills the next parameter (1, 2, …); reset() starts again at 1.
  Statement& bind(std::nullptr_t);
  Statement& bind(std::string_view text);
  Statement& bind(const std::string& text) { return bind(std::string_view(text)); }
  Statement& bind(const char* text) { return bind(std::string_view(text)); }
  Statement& bind(double v);
  Statement& bind(std::int64_t v);
  Statement& bind(int v) { return bind(static_cast<std::int64_t>(v)); }
  Statement& bind(bool v) { return bind(static_cast<std::int64_t>(v ? 1 : 0)); }
  Statement& bind(const std::optional<double>& v);
  Statement& bind(const std::optional<int>& v);
  Statement& bind(const std::optional<std::string>& v);
  Statement& bind_blob(std::string_view bytes);

  bool step();  // true while there is a row
  void run();   // a statement that returns no rows
  void reset();

  bool is_null(int col) const;
  int type(int col) const;  // SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, SQLITE_BLOB, SQLITE_NULL
  std::string blob(int col) const;
  std::string text(int col) const;
  double real(int col) const;
  std::int64_t integer(int col) const;
  std::optional<double> optional_real(int col) const;
  std::optional<int> optional_int(int col) const;

 private:
  Connection& conn_;
  sqlite3_stmt* stmt_ = nullptr;
  int next_ = 1;
  void check_bind(int rc);
};

// BEGIN IMMEDIATE: takes the write lock up front, so a read-then-write never fails half way
// with SQLITE_BUSY. Rolls back unless commit() was called.
class WriteTransaction {
 public:
  // Counts the commits of this process: read-side caches (feature counts) compare it.
  static std::uint64_t generation();
  explicit WriteTransaction(Connection& c);
  ~WriteTransaction();
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  void commit();

 private:
  Connection& conn_;
  bool open_ = true;
};

}  // namespace traverse::db::sqlite
