#pragma once
// COPY … FROM STDIN in text format: a whole table streamed to the server as one statement, in
// large chunks, instead of a round trip per row (a store of millions of steps moves in minutes,
// not hours). Inside the caller's transaction; an unfinished copy is aborted, which fails the
// transaction.
#include <cstdint>
#include <string>
#include <string_view>

#include "db/postgres/connection.hpp"

namespace traverse::db::pg {

class CopyIn {
 public:
  // `columns`: the target's column list, quoted as needed ("\"index\", t").
  CopyIn(Connection& c, std::string_view table, std::string_view columns);
  ~CopyIn();
  CopyIn(const CopyIn&) = delete;
  CopyIn& operator=(const CopyIn&) = delete;

  // The fields of one row, in the order of `columns`, then end_row().
  CopyIn& text(std::string_view value);  // escaped for COPY's text format
  CopyIn& null();
  void end_row();
  // Sends the end of the data; the server's verdict (StoreError naming the table). The rows
  // copied.
  std::int64_t finish();

 private:
  void separate();
  void flush();
  Connection& c_;
  std::string table_;
  std::string buffer_;
  bool row_started_ = false;
  bool open_ = true;
  std::int64_t rows_ = 0;
};

}  // namespace traverse::db::pg
