// The response cache: answers kept for one store generation, bodies shared rather than copied,
// nothing kept that must not be (errors, streamed pages, answers larger than a quarter of it).
#include <gtest/gtest.h>

#include "server/http/response_cache.hpp"

namespace traverse::server {
namespace {

Response page(std::string body, int status = 200) {
  Response r;
  r.status = status;
  r.content_type = "application/geo+json";
  r.body = std::move(body);
  r.headers.emplace_back("Content-Crs", "<http://www.opengis.net/def/crs/OGC/1.3/CRS84>");
  return r;
}

TEST(ResponseCache, KeepsAnAnswerForItsGenerationAndSharesItsBody) {
  ResponseCache cache(1 << 20);
  Response r = page(std::string(1000, 'x'));
  cache.put("GET /ogc?a=1&", 7, r);
  // The caller sends the body from where the cache keeps it.
  ASSERT_TRUE(r.shared_body);
  EXPECT_TRUE(r.body.empty());
  EXPECT_EQ(r.body_size(), 1000u);
  const auto kept = cache.get("GET /ogc?a=1&", 7);
  ASSERT_TRUE(kept);
  EXPECT_EQ(kept->shared_body.get(), r.shared_body.get());  // the same bytes, not a copy
  EXPECT_EQ(kept->content_type, "application/geo+json");
  EXPECT_EQ(kept->headers, r.headers);
  EXPECT_FALSE(cache.get("GET /ogc?a=2&", 7));
  // The store changed: the entry is stale and goes.
  EXPECT_FALSE(cache.get("GET /ogc?a=1&", 8));
  EXPECT_FALSE(cache.get("GET /ogc?a=1&", 7));
}

TEST(ResponseCache, KeepsNeitherErrorsNorStreamsNorHugeAnswers) {
  ResponseCache cache(4000);
  Response error = page("{}", 400);
  cache.put("e", 1, error);
  EXPECT_FALSE(cache.get("e", 1));
  Response streamed = page("");
  streamed.stream = [](std::string&) { return false; };
  cache.put("s", 1, streamed);
  EXPECT_FALSE(cache.get("s", 1));
  EXPECT_FALSE(streamed.shared_body);
  Response huge = page(std::string(1001, 'x'));  // over a quarter of the cache
  cache.put("h", 1, huge);
  EXPECT_FALSE(cache.get("h", 1));
  EXPECT_EQ(huge.body.size(), 1001u);  // left as it was, to be sent
}

TEST(ResponseCache, EvictsTheLeastRecentlyUsedWhenFull) {
  ResponseCache cache(2400);  // four answers of 600 bytes fill it
  for (const char* k : {"a", "b", "c", "d"}) {
    Response r = page(std::string(600, k[0]));
    cache.put(k, 1, r);
  }
  ASSERT_TRUE(cache.get("a", 1));  // "b" is now the least recent
  Response e = page(std::string(600, 'e'));
  cache.put("e", 1, e);
  EXPECT_FALSE(cache.get("b", 1));
  for (const char* k : {"a", "c", "d", "e"}) EXPECT_TRUE(cache.get(k, 1)) << k;
  ResponseCache off(0);
  Response r = page("x");
  off.put("a", 1, r);
  EXPECT_FALSE(off.get("a", 1));
  EXPECT_FALSE(r.shared_body);
}

}  // namespace
}  // namespace traverse::server
