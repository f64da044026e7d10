#pragma once
// Where the real recordings are: $TRAVERSE_DATA, else ../shared/data beside the checkout.
// Tests that need them skip with a message when neither exists.
#include <cstdlib>
#include <filesystem>
#include <optional>

namespace traverse::testing {

inline std::optional<std::filesystem::path> shared_data_dir() {
  if (const char* env = std::getenv("TRAVERSE_DATA"); env && *env) {
    if (std::filesystem::is_directory(env)) return std::filesystem::path(env);
    return std::nullopt;
  }
#ifdef TRAVERSE_SOURCE_DIR
  auto p = std::filesystem::path(TRAVERSE_SOURCE_DIR) / ".." / "shared" / "data";
  if (std::filesystem::is_directory(p)) return std::filesystem::canonical(p);
#endif
  return std::nullopt;
}

}  // namespace traverse::testing
