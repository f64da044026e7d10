#pragma once
// A thin RAII layer over libpq: a connection, parameterised statements (every value a bound
// parameter, sent as text or, for bytea, as binary), results read by row and column, a
// transaction, and a small pool. Errors become StoreError naming the statement and the server's
// SQLSTATE; a full disk (class 53) is StorageFull. A Connection is used by one thread at a time.
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/store_error.hpp"

struct pg_conn;
struct pg_result;

namespace traverse::db::pg {

// What the server said, with its SQLSTATE ("40P01" a deadlock, "57014" a cancelled statement).
struct Error : StoreError {
  Error(const std::string& what, std::string state)
      : StoreError(what), sqlstate(std::move(state)) {}
  std::string sqlstate;
};

// The parameters of one statement, $1, $2, … in the order they are added.
class Params {
 public:
  Params& add(std::nullptr_t);
  Params& add(std::string_view text);
  Params& add(const std::string& text) { return add(std::string_view(text)); }
  Params& add(const char* text) { return add(std::string_view(text)); }
  Params& add(double v);
  Params& add(std::int64_t v);
  Params& add(int v) { return add(static_cast<std::int64_t>(v)); }
  Params& add(bool v) { return add(std::string_view(v ? "true" : "false")); }
  template <typename T>
  Params& add(const std::optional<T>& v) {
    return v ? add(*v) : add(nullptr);
  }
  Params& add_bytes(std::string_view bytes);  // a bytea, sent as binary (no escaping)
  // Adds the value and returns its placeholder ("$3"), for statements built piece by piece.
  template <typename T>
  std::string put(const T& v) {
    add(v);
    return "$" + std::to_string(size());
  }
  std::string put_bytes(std::string_view bytes) {
    add_bytes(bytes);
    return "$" + std::to_string(size());
  }
  int size() const { return static_cast<int>(values_.size()); }

 private:
  friend class Connection;
  std::vector<std::optional<std::string>> values_;
  std::vector<int> binary_;
};

class Result {
 public:
  explicit Result(pg_result* r) : r_(r) {}
  Result(Result&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  Result& operator=(Result&& o) noexcept;
  Result(const Result&) = delete;
  Result& operator=(const Result&) = delete;
  ~Result();

  int rows() const;
  std::int64_t affected() const;  // rows an INSERT, UPDATE or DELETE touched
  bool is_null(int row, int col) const;
  std::string_view view(int row, int col) const;  // "" for NULL
  std::string text(int row, int col) const { return std::string(view(row, col)); }
  std::int64_t integer(int row, int col) const;
  double real(int row, int col) const;
  bool boolean(int row, int col) const;  // "t" / "f"
  std::optional<double> optional_real(int row, int col) const;
  std::optional<int> optional_int(int row, int col) const;
  std::string bytes(int row, int col) const;  // a bytea column, decoded

 private:
  pg_result* r_;
};

class Connection {
 public:
  // `conninfo`: a libpq URI (postgresql://…) or key=value string. Fails with the server's
  // message, the password never in it.
  explicit Connection(const std::string& conninfo);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  Result exec(std::string_view sql, const Params& params = {});
  void exec_script(std::string_view sql);  // several statements, no parameters
  bool healthy() const;                    // false once the connection to the server is lost
  pg_conn* get() const { return c_; }

 private:
  pg_conn* c_ = nullptr;
};

// BEGIN … COMMIT, rolled back unless commit() was called (or the connection broke).
class Transaction {
 public:
  explicit Transaction(Connection& c, std::string_view begin = "BEGIN");
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();
  void rollback();  // now, not at the end of the scope (to go on with the connection)

 private:
  Connection& c_;
  bool open_ = true;
};

// Connections opened as concurrent callers need them, up to `max_size`; acquire() waits when
// all are out. A connection that broke is dropped when it comes back, and a new one is opened
// in its place when needed (a server restart costs the requests in flight, not the process).
class Pool {
 public:
  Pool(std::string conninfo, int max_size);  // opens one connection at once: a bad URI fails here

  class Lease {
   public:
    Lease(Pool& pool, std::unique_ptr<Connection> c) : pool_(&pool), c_(std::move(c)) {}
    Lease(Lease&&) noexcept = default;
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    Connection& operator*() const { return *c_; }
    Connection* operator->() const { return c_.get(); }

   private:
    Pool* pool_;
    std::unique_ptr<Connection> c_;
  };
  Lease acquire();
  int max_size() const { return max_size_; }
  const std::string& conninfo() const { return conninfo_; }

 private:
  std::string conninfo_;
  int max_size_;
  int out_ = 0;  // leased or being opened
  std::vector<std::unique_ptr<Connection>> free_;
  std::mutex mu_;
  std::condition_variable available_;
};

// Whether a --store value names a PostgreSQL database (postgresql:// or postgres://).
bool is_postgres_uri(std::string_view s);
// The URI with any password replaced by "***", for messages and logs.
std::string redacted(std::string_view conninfo);

}  // namespace traverse::db::pg
