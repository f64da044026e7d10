#pragma once
// SHA-256 of bytes as lower-case hex: names a raw upload, and is all that is kept of a token.
#include <string>
#include <string_view>

namespace traverse::db {

std::string sha256_hex(std::string_view bytes);

}  // namespace traverse::db
