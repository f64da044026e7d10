// speed_bench: throughput figures (medians of repeated runs). Single-threaded by construction.
#include <cstdio>
#include <string>

#include "tests/bench/speed.hpp"

int main(int argc, char** argv) {
  const std::string which = argc > 1 ? argv[1] : "all";
  if (which == "-h" || which == "--help") {
    std::puts("usage: speed_bench [all|engine|parse]");
    return 0;
  }
  if (which == "all" || which == "engine") run_engine_speed_bench();
  if (which == "all" || which == "parse") run_parse_speed_bench();
  return 0;
}
