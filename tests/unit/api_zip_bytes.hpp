#pragma once
// The bytes of zip archives in the tests: little-endian fields to read and damage, and where an
// entry's data starts (the reader gives no offsets).
#include <cstdint>
#include <string>
#include <string_view>

namespace traverse::test {

inline std::uint32_t u32(std::string_view b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(b[at + i]);
  return v;
}
inline std::uint16_t u16(std::string_view b, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(b[at]) |
                                    static_cast<unsigned char>(b[at + 1]) << 8);
}
inline void put16(std::string& b, std::size_t at, std::uint32_t v) {
  b[at] = static_cast<char>(v & 0xff), b[at + 1] = static_cast<char>(v >> 8 & 0xff);
}
inline void put32(std::string& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<char>(v >> (8 * i) & 0xff);
}

// Where the data of the entry `name` starts: after the first local header with that name.
inline std::size_t data_offset(std::string_view zip, std::string_view name) {
  for (std::size_t at = zip.find("PK\x03\x04"); at != std::string_view::npos;
       at = zip.find("PK\x03\x04", at + 1)) {
    if (at + 30 > zip.size()) break;
    const std::size_t name_len = u16(zip, at + 26), extra_len = u16(zip, at + 28);
    if (zip.substr(at + 30, name_len) == name) return at + 30 + name_len + extra_len;
  }
  return std::string_view::npos;
}

}  // namespace traverse::test
