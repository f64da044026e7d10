#pragma once
// The running server: store, workers, live push sessions and the HTTP front, started and
// stopped together.
#include <functional>
#include <memory>
#include <string>

#include "server/options.hpp"

namespace traverse::db {
class Store;
}

namespace traverse::server {

using LogLine = std::function<void(const std::string&)>;

class App {
 public:
  App(ServerOptions options, LogLine log);
  ~App();
  // Opens the store (creating and migrating it), puts interrupted jobs back in the queue,
  // starts the workers and binds the listening socket. Throws std::runtime_error.
  void start();
  unsigned short port() const;
  std::string base_url() const;    // the public URL (links, capabilities)
  std::string listen_url() const;  // where it actually listens
  // Serves until stop(); then lets in-flight requests and jobs finish.
  void run();
  void stop();  // safe from any thread (a signal-waiting thread)

  // The store opened by start(), for what the command line adds to it (serve --demo's token and
  // walk).
  db::Store& store();
  // Wakes the workers for a job queued through store().
  void notify_workers();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ISO 8601 UTC now, with milliseconds, for log lines.
std::string log_time();

}  // namespace traverse::server
