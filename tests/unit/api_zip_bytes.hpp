#pragma once
// The bytes of zip archives in the tests: little-endian fields to read and damage, where an
// entry's data starts (the reader gives no offsets), and archives written by another tool
// (Python's zipfile module) rather than by ZipWriter.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include <unistd.h>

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

// The archive that a Python script writes to the path `out` (with `zipfile`, `io`, `struct` and
// `zlib` imported); empty when the script fails.
inline std::string python_zip(const std::string& script) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("traverse-zip-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path py = dir / "make.py", out = dir / "out.zip";
  fs::remove(out);
  std::ofstream(py) << "import io, struct, zipfile, zlib\nout = '" << out.string() << "'\n"
                    << script << "\n";
  std::string bytes;
  if (std::system(("/usr/bin/python3 " + py.string() + " 2>&1").c_str()) == 0) {
    std::ifstream f(out, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    bytes = s.str();
  }
  fs::remove_all(dir);
  return bytes;
}

}  // namespace traverse::test
