// JSON string escaping: what must be escaped is, everything else (UTF-8 included) goes as is.
#include <gtest/gtest.h>

#include "api/json_writer.hpp"

namespace traverse::api {
namespace {

std::string as_json(std::string_view s) {
  std::string out = "x";  // appends, never replaces
  JsonWriter::append_string(out, s);
  return out;
}

TEST(JsonWriterString, EscapesOnlyWhatJsonRequires) {
  EXPECT_EQ(as_json(""), "x\"\"");
  EXPECT_EQ(as_json("session_id"), "x\"session_id\"");
  EXPECT_EQ(as_json("a\"b"), "x\"a\\\"b\"");
  EXPECT_EQ(as_json("\\"), "x\"\\\\\"");
  EXPECT_EQ(as_json("\"start and end\""), "x\"\\\"start and end\\\"\"");
  EXPECT_EQ(as_json("line\nnext\ttab\rret"), "x\"line\\nnext\\ttab\\rret\"");
  EXPECT_EQ(as_json(std::string("nul\0bell\x07", 9)), "x\"nul\\u0000bell\\u0007\"");
  EXPECT_EQ(as_json("\x1f"), "x\"\\u001f\"");
  EXPECT_EQ(as_json("Zürich → 46°"), "x\"Zürich → 46°\"");  // UTF-8 unchanged
  EXPECT_EQ(as_json("/<script>"), "x\"/<script>\"");
}

}  // namespace
}  // namespace traverse::api
