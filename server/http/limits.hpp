#pragma once
// What the HTTP front (server.hpp) allows a request, and what it answers when a request passes
// a limit: the memory all bodies in flight may hold together, how long a body may pause or how
// slowly it may arrive, how large it may be, how it may be framed. Free of Beast: the
// connection's coroutines (server.cpp) ask these and send the answers.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/http/http.hpp"
#include "server/http/server.hpp"

namespace traverse::server {

// The bytes of request bodies held at once, all connections together: a body is admitted only
// while they fit (HttpSettings::body_memory_bytes), so many large announcements cannot add up.
class BodyBudget {
 public:
  explicit BodyBudget(std::uint64_t cap) : cap_(cap) {}
  bool take(std::uint64_t n) {
    std::uint64_t used = used_.load();
    do {
      if (n > cap_ || used > cap_ - n) return false;
    } while (!used_.compare_exchange_weak(used, used + n));
    return true;
  }
  void give(std::uint64_t n) { used_ -= n; }
  std::uint64_t cap() const { return cap_; }

 private:
  const std::uint64_t cap_;
  std::atomic<std::uint64_t> used_{0};
};

// One request's share of the budget, given back when the request is done with.
class BodyShare {
 public:
  explicit BodyShare(BodyBudget& budget) : budget_(budget) {}
  BodyShare(const BodyShare&) = delete;
  BodyShare& operator=(const BodyShare&) = delete;
  ~BodyShare() { budget_.give(held_); }
  // Holds at least `n` bytes; false when the budget has no room for them.
  bool hold(std::uint64_t n) {
    if (n <= held_) return true;
    if (!budget_.take(n - held_)) return false;
    held_ = n;
    return true;
  }
  // The same for a body whose length is not known ahead (chunked, inflated): held in steps of
  // kStep, so the shared budget is asked once a megabyte, not at every read.
  bool cover(std::uint64_t n) { return n <= held_ || hold(n + kStep); }
  static constexpr std::uint64_t kStep = 1u << 20;
  const BodyBudget& budget() const { return budget_; }

 private:
  BodyBudget& budget_;
  std::uint64_t held_ = 0;
};

// How long the next read of a body may take: until it pauses too long, or until its average
// rate since it began falls below the minimum, once a pause's allowance has passed (so that a
// pause is always told as one). `rate_bound`: the rate, not the pause, sets this wait.
double body_wait(const HttpSettings& s, std::uint64_t got,
                 std::chrono::steady_clock::time_point began, bool& rate_bound);

// "1", "0.5": seconds as a person would write them.
std::string seconds(double s);

// RFC 9112 §6.3: a request whose Transfer-Encoding (`field`, "" when absent) does not end in
// chunked has a body of unknown length, so the server answers 400 and closes; read as "no body",
// what follows would be taken for the next request (smuggled past a proxy that reads it
// otherwise). Only chunked is spoken (else 501).
std::optional<Response> transfer_coding_refusal(std::string_view field, bool chunked);

// The answers to a request past a limit.
Response internal_error();  // a failure of the server's own: that it happened, not its text
Response headers_late(const HttpSettings& s);                                    // 408
Response body_late(const HttpSettings& s);                                       // 408: paused
Response body_slow(const HttpSettings& s, std::uint64_t got, double elapsed_s);  // 408: too slow
Response too_large(const HttpSettings& s, std::uint64_t announced, std::uint64_t limit);  // 413
Response no_room(const BodyBudget& budget);  // 503 with Retry-After: the budget is spent
// The whole HTTP/1.1 503 a connection past HttpSettings::max_connections is told before it is
// closed, written in one non-blocking write.
const std::string& connection_limit_answer();

}  // namespace traverse::server
