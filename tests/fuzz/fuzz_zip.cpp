// Bytes as a zip archive, read by ZipReader over libzip: the central directory and the local
// headers, then every entry inflated and CRC-checked (entries capped at 1 MiB so that a small
// input cannot ask for gigabytes).
#include <cstdint>
#include <string_view>

#include "api/parse_error.hpp"
#include "api/zip_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const traverse::api::ZipReader zip(bytes, std::uint64_t{1} << 20);
    for (const auto& e : zip.entries()) {
      try {
        (void)zip.read(e);
      } catch (const traverse::api::ParseError&) {
      }
    }
  } catch (const traverse::api::ParseError&) {
  }
  return 0;
}
