#include "server/app.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <thread>

#include "db/postgres/store.hpp"
#include "db/store.hpp"
#include "server/context.hpp"
#include "server/http/metrics.hpp"
#include "server/http/response_cache.hpp"
#include "server/http/server.hpp"
#include "server/jobs/workers.hpp"
#include "server/rest/live_push.hpp"

namespace traverse::server {

std::string log_time() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

struct App::Impl {
  ServerOptions options;
  LogLine log;
  std::unique_ptr<db::Store> store;
  Metrics metrics;
  std::unique_ptr<WorkerPool> workers;
  std::unique_ptr<LivePush> push;
  std::unique_ptr<Context> context;
  std::unique_ptr<ResponseCache> cache;
  std::unique_ptr<HttpServer> http;
  std::thread sweeper;
  std::string listen_url;
  std::mutex sweep_mu;
  std::condition_variable sweep_cv;
  bool stopping = false;
};

App::App(ServerOptions options, LogLine log) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->log = std::move(log);
}

App::~App() {
  stop();
  if (impl_->sweeper.joinable()) impl_->sweeper.join();
  if (impl_->workers) impl_->workers->stop();
}

namespace {

// Every connection holds a descriptor: the usual soft limit of 1024 would cap the server near a
// thousand clients while the hard limit allows far more (as Go's runtime and nginx do).
void raise_open_files_limit(const LogLine& log) {
  rlimit lim{};
  if (getrlimit(RLIMIT_NOFILE, &lim) != 0 || lim.rlim_cur >= lim.rlim_max) return;
  const rlim_t wanted = std::min<rlim_t>(lim.rlim_max, rlim_t{1} << 20);
  if (wanted <= lim.rlim_cur) return;
  const rlim_t before = lim.rlim_cur;
  lim.rlim_cur = wanted;
  if (setrlimit(RLIMIT_NOFILE, &lim) == 0)
    log("open files: the limit is raised from " + std::to_string(before) + " to " +
        std::to_string(wanted));
}

// A line of the log holds at most `n` bytes of what a client sent (a method or a target may be
// 64 kB): the log is bounded as the requests are. The target is already token-redacted.
std::string clipped(const std::string& sent, std::size_t n) {
  return sent.size() <= n ? sent : sent.substr(0, n) + "…(" + std::to_string(sent.size()) + " B)";
}

// The store --store names (a PostgreSQL database shared with other instances), else the
// GeoPackage in the data directory. The data directory exists either way: it holds
// traverse.conf. The URI's password never reaches a message.
std::unique_ptr<db::Store> open_configured_store(const ServerOptions& o) {
  if (o.store.empty()) {
    try {
      return db::open_sqlite_store(o.data_dir);
    } catch (const std::exception& e) {
      throw std::runtime_error("cannot open the data directory '" + o.data_dir + "': " + e.what());
    }
  }
  db::PgStoreOptions postgres;
  postgres.job_lease_s = o.job_lease_s;
  try {
    return db::open_store(o.store, postgres);
  } catch (const std::exception& e) {
    const std::string uri = redacted_store(o.store);
    std::string why = e.what();
    // libpq names the URI as given in some messages (a malformed one).
    for (auto at = why.find(o.store); at != std::string::npos; at = why.find(o.store, at)) {
      why.replace(at, o.store.size(), uri);
      at += uri.size();
    }
    if (why.find(uri) != std::string::npos) throw std::runtime_error(why);
    throw std::runtime_error("cannot open the store " + uri + ": " + why);
  }
}

}  // namespace

void App::start() {
  auto& im = *impl_;
  raise_open_files_limit(im.log);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  HttpSettings http;
  split_listen(im.options.listen, http.host, http.port);
  http.max_body_bytes = static_cast<std::uint64_t>(im.options.max_upload_mb * 1024 * 1024);
  http.header_timeout_s = std::min(15.0, im.options.request_timeout_s);
  http.body_timeout_s = im.options.request_timeout_s;
  // Room for two of the largest uploads at once, or more smaller ones.
  const double body_memory_mb = im.options.body_memory_mb > 0
                                    ? im.options.body_memory_mb
                                    : std::max(512.0, 2 * im.options.max_upload_mb);
  http.body_memory_bytes = static_cast<std::uint64_t>(body_memory_mb * 1024 * 1024);
  // The I/O threads only move bytes; the heavy lane's threads wait on the store and the parse
  // slots as well as compute, so it has more of them than there are cores: a few slow queries
  // (each cut at its deadline) leave threads for the rest.
  http.threads = im.options.http_threads > 0 ? im.options.http_threads : static_cast<int>(cores);
  http.max_connections = im.options.max_connections;
  http.quick_threads = 2;
  http.heavy_threads = static_cast<int>(std::max(8u, 4 * cores));
  im.store = open_configured_store(im.options);
  if (const int n = im.store->recover_jobs(); n > 0)
    im.log("recovered " + std::to_string(n) + " interrupted job" + (n > 1 ? "s" : "") +
           " (queued again)");
  if (const int n = im.store->drop_unreferenced_raw(); n > 0)
    im.log("removed " + std::to_string(n) + " raw upload" + (n > 1 ? "s" : "") +
           " a crash cut off before it was acknowledged");
  im.push = std::make_unique<LivePush>(*im.store, im.log);
  const int workers = im.options.workers > 0 ? im.options.workers : static_cast<int>(cores);
  im.workers = std::make_unique<WorkerPool>(
      *im.store, im.metrics, workers, im.log,
      [p = im.push.get()](const std::string& id) { return p->assemble(id); });
  im.push->set_workers(im.workers.get());
  im.cache = std::make_unique<ResponseCache>(
      static_cast<std::size_t>(im.options.response_cache_mb * 1024 * 1024));
  im.context.reset(new Context{im.options, "", *im.store, im.metrics, im.workers.get(),
                               im.push.get(), im.cache.get()});
  Context* ctx = im.context.get();
  im.http = std::make_unique<HttpServer>(
      http, [ctx](Request& r, bool has_body) { return admit_request(*ctx, r, has_body); },
      [ctx](Request& r) { return route_request(*ctx, r); },
      [ctx, log = im.log](const Request& r, int status, std::size_t bytes, double ms) {
        ctx->metrics.request(r.method, r.route.empty() ? "none" : r.route, status, ms);
        char line[96];
        std::snprintf(line, sizeof line, " %d %zu B %.1f ms", status, bytes, ms);
        log(r.remote + " " + clipped(r.method, 16) + " " + clipped(r.target, 2048) + line +
            (r.log_note.empty() ? "" : " (" + r.log_note + ")"));
      },
      im.log);
  im.http->start();
  const std::string host =
      http.host.find(':') != std::string::npos ? "[" + http.host + "]" : http.host;
  im.listen_url = "http://" + host + ":" + std::to_string(im.http->port());
  im.context->base_url = !im.options.public_url.empty() ? im.options.public_url : im.listen_url;
  // Live push sessions idle for too long are finished (post-processed) by this thread.
  im.sweeper = std::thread([&im] {
    std::unique_lock lock(im.sweep_mu);
    while (!im.stopping) {
      im.sweep_cv.wait_for(lock, std::chrono::milliseconds(static_cast<int>(
                                     std::min(5.0, im.options.push_idle_s / 4) * 1000)));
      if (im.stopping) break;
      lock.unlock();
      try {
        im.push->finish_idle(im.options.push_idle_s);
      } catch (const std::exception& e) {
        im.log(std::string("idle push sessions: ") + e.what());
      }
      lock.lock();
    }
  });
}

unsigned short App::port() const {
  return impl_->http->port();
}
std::string App::base_url() const {
  return impl_->context->base_url;
}
std::string App::listen_url() const {
  return impl_->listen_url;
}

void App::run() {
  impl_->http->run();
  {
    std::lock_guard lock(impl_->sweep_mu);
    impl_->stopping = true;
  }
  impl_->sweep_cv.notify_all();
  if (impl_->sweeper.joinable()) impl_->sweeper.join();
  impl_->workers->stop();  // the jobs in progress finish first
}

void App::stop() {
  if (impl_->http) impl_->http->stop();
}

db::Store& App::store() {
  return *impl_->store;
}

void App::notify_workers() {
  impl_->workers->notify();
}

}  // namespace traverse::server
