// traverse — reconstructs walks from raw sensor sessions (pedestrian dead reckoning after
// Ladetto & Merminod) and serves them to GIS clients.
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>

#include "cli/cli.hpp"

namespace {

constexpr const char* kUsage = R"(usage: traverse <command> [options]

Traverse reconstructs a pedestrian's walk step by step from raw sensor sessions (accelerometer,
gyroscope, magnetometer, GNSS, known points) and writes it as a georeferenced trajectory.

commands:
  reconstruct FILE   reconstruct a recorded session and write GeoJSON (one Point per step and
                     a LineString of the whole walk)
  simulate SCENARIO  synthesise a session from a known walk (with its ground truth)
  serve              run the server: uploads over HTTP, reconstruction jobs, GeoPackage store,
                     REST API with GeoJSON
  token              create, list or revoke the server's access tokens
  migrate            copy a GeoPackage store into PostgreSQL/PostGIS, and check the copy
  help [COMMAND]     this text, or a command's own help (same as COMMAND --help)
  version            print the version

Run 'traverse COMMAND --help' for a command's options.
)";

}  // namespace

int main(int argc, char** argv) {
  using namespace traverse::cli;
  if (argc < 2) {
    std::fputs(kUsage, stderr);
    return kExitBadInput;
  }
  const std::string cmd = argv[1];
  Args args(argv + 2, argv + argc);
  try {
    if (asks_for_help(cmd) || cmd == "help") {
      if (cmd == "help" && !args.empty()) {
        Args h{"--help"};
        if (args[0] == "reconstruct") return reconstruct_main(h);
        if (args[0] == "simulate") return simulate_main(h);
        if (args[0] == "serve") return serve_main(h);
        if (args[0] == "token") return token_main(h);
        if (args[0] == "migrate") return migrate_main(h);
      }
      std::fputs(kUsage, stdout);
      return kExitOk;
    }
    if (cmd == "--version" || cmd == "version") {
      std::puts("traverse 0.1.0");
      return kExitOk;
    }
    if (cmd == "reconstruct") return reconstruct_main(args);
    if (cmd == "simulate") return simulate_main(args);
    if (cmd == "serve") return serve_main(args);
    if (cmd == "token") return token_main(args);
    if (cmd == "migrate") return migrate_main(args);
    std::fprintf(stderr, "traverse: unknown command '%s' (try 'traverse --help')\n", cmd.c_str());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "traverse %s: %s\n", cmd.c_str(), e.what());
    return kExitFailure;
  }
}
