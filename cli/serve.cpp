// traverse serve: the server in the foreground; SIGTERM or SIGINT stops it cleanly.
#include <pthread.h>

#include <csignal>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "api/native_session.hpp"
#include "cli/cli.hpp"
#include "db/store.hpp"
#include "server/app.hpp"
#include "server/http/auth.hpp"
#include "server/options.hpp"
#include "sim/simulator.hpp"

namespace traverse::cli {
namespace {

// --demo, when the store has no token at all: an admin token to try the server with. Returns it
// (empty when there were tokens already).
std::string first_admin_token(db::Accounts& accounts) {
  if (!accounts.tokens().empty()) return {};
  const std::string token = server::new_token();
  accounts.create_token(token, "admin", db::Role::admin);
  return token;
}

// --demo, when the store has no session: one simulated walk, queued, to look at. Returns its
// session's id (empty when there were sessions already).
std::string load_demo_walk(db::Store& store) {
  db::SessionQuery q;
  q.limit = 1;
  if (!store.sessions(q).sessions.empty()) return {};
  sim::Simulation walk = sim::simulate("loop");
  walk.session.id = "demo-loop";
  const std::string bytes = api::write_native_session(walk.session);
  db::NewSession ns;
  ns.client_id = walk.session.id;
  ns.format = "native";
  ns.device_id = walk.session.device.id;
  ns.subject_id = walk.session.subject.id;
  ns.raw = store.put_raw(bytes);
  return store.create_session(ns).session.id;
}

}  // namespace

int serve_main(const Args& args) {
  bool demo = false;
  Args rest;
  for (const auto& a : args) {
    if (a == "-h" || a == "--help") {
      std::fputs(server::kServeHelp, stdout);
      return kExitOk;
    }
    if (a == "--demo")
      demo = true;
    else
      rest.push_back(a);
  }
  server::ServerOptions options;
  try {
    options = server::parse_serve_options(rest);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "traverse serve: %s\n", e.what());
    return kExitBadInput;
  }
  // Signals go to one waiting thread, never to a worker in the middle of a transaction.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  static std::mutex log_mu;
  server::LogLine log = [](const std::string& line) {
    const std::string out = server::log_time() + " " + line + "\n";
    std::lock_guard lock(log_mu);
    std::fputs(out.c_str(), stderr);
    std::fflush(stderr);
  };
  server::App app(options, log);
  try {
    app.start();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "traverse serve: %s\n", e.what());
    return kExitFailure;
  }
  log("traverse serve: listening on " + app.listen_url() +
      (options.store.empty() ? "" : " (store " + server::redacted_store(options.store) + ",") +
      (options.store.empty() ? " (data " : " data ") + options.data_dir +
      (options.public_read ? ", public read" : "") +
      (options.config_file.empty() ? "" : ", config " + options.config_file) + ")");
  if (demo) {
    if (const std::string token = first_admin_token(app.store()); !token.empty()) {
      std::printf("admin token (shown once, keep it): %s\n", token.c_str());
      std::printf("try: curl -H 'Authorization: Bearer %s' %s/api/v1/sessions\n", token.c_str(),
                  app.base_url().c_str());
    }
    if (const std::string id = load_demo_walk(app.store()); !id.empty()) {
      app.notify_workers();
      log("loaded a simulated walk as session " + id);
    }
  }
  if (app.base_url() == app.listen_url())
    std::printf("Traverse is listening on %s\n", app.listen_url().c_str());
  else
    std::printf("Traverse is listening on %s (public URL %s)\n", app.listen_url().c_str(),
                app.base_url().c_str());
  std::fflush(stdout);
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&signals, &sig);
    log(std::string("received ") + (sig == SIGTERM ? "SIGTERM" : "SIGINT") +
        ": finishing in-flight requests and jobs");
    app.stop();
  });
  app.run();
  // run() returned because of a signal: the waiter has already woken.
  waiter.join();
  log("traverse serve: stopped");
  return kExitOk;
}

}  // namespace traverse::cli
