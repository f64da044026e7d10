#pragma once
// Answers of the feature services (WFS, OGC API – Features) kept until the store next changes:
// GIS clients ask for the same pages again and again (every pan, every refresh), and a page of
// a thousand features costs milliseconds to read and encode. An entry is valid only for the
// store generation it was made in (FeatureReader::generation()), so nothing stale is ever served.
#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "server/http/http.hpp"

namespace traverse::server {

class ResponseCache {
 public:
  explicit ResponseCache(std::size_t max_bytes) : max_bytes_(max_bytes) {}
  // The key of a request: its path and query, without the token (who may read was checked).
  static std::string key_of(const Request& r);
  std::optional<Response> get(const std::string& key, std::uint64_t generation);
  // Keeps the answer; its body moves into a shared one that the caller sends (no copy).
  void put(const std::string& key, std::uint64_t generation, Response& resp);
  bool enabled() const { return max_bytes_ > 0; }

 private:
  struct Entry {
    std::uint64_t generation;
    Response response;
    std::list<std::string>::iterator lru;
  };
  std::size_t max_bytes_, bytes_ = 0;
  std::mutex mu_;
  std::unordered_map<std::string, Entry> entries_;
  std::list<std::string> lru_;  // most recent first
};

}  // namespace traverse::server
