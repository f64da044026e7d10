#include "server/http/response_cache.hpp"

namespace traverse::server {

// The query holds no credential (the HTTP front took ?token= out), so the key, like the answer
// kept under it, is the same whoever asked.
std::string ResponseCache::key_of(const Request& r) {
  std::string key = r.method + ' ' + r.path + '?';
  for (const auto& [k, v] : r.query) {
    key += k;
    key += '=';
    key += v;
    key += '&';
  }
  return key;
}

std::optional<Response> ResponseCache::get(const std::string& key, std::uint64_t generation) {
  if (!enabled()) return std::nullopt;
  std::lock_guard lock(mu_);
  const auto it = entries_.find(key);
  if (it == entries_.end()) return std::nullopt;
  if (it->second.generation != generation) {
    bytes_ -= it->second.response.body_size();
    lru_.erase(it->second.lru);
    entries_.erase(it);
    return std::nullopt;
  }
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return it->second.response;
}

void ResponseCache::put(const std::string& key, std::uint64_t generation, Response& resp) {
  if (!enabled() || resp.status != 200 || resp.stream || resp.body_size() > max_bytes_ / 4) return;
  if (!resp.shared_body) {
    resp.shared_body = std::make_shared<const std::string>(std::move(resp.body));
    resp.body.clear();
  }
  const std::size_t size = resp.body_size();
  std::lock_guard lock(mu_);
  if (const auto it = entries_.find(key); it != entries_.end()) {
    bytes_ -= it->second.response.body_size();
    lru_.erase(it->second.lru);
    entries_.erase(it);
  }
  while (bytes_ + size > max_bytes_ && !lru_.empty()) {
    const auto old = entries_.find(lru_.back());
    bytes_ -= old->second.response.body_size();
    entries_.erase(old);
    lru_.pop_back();
  }
  lru_.push_front(key);
  entries_.emplace(key, Entry{generation, resp, lru_.begin()});
  bytes_ += size;
}

}  // namespace traverse::server
