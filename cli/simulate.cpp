// traverse simulate: a session synthesised from a known walk, with its ground truth.
#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "api/native_session.hpp"
#include "api/sensorlogger.hpp"
#include "api/sensorlogger_push.hpp"
#include "cli/cli.hpp"
#include "geo/magnetic_model.hpp"
#include "sim/motion.hpp"
#include "sim/simulator.hpp"

namespace traverse::cli {

namespace {

std::string help_text() {
  std::string h = R"(usage: traverse simulate SCENARIO -o SESSION.json [options]

Synthesises the sensors of a known walk — gait accelerations, gyroscope with bias and noise,
the Earth's field (World Magnetic Model at the scenario's place and date) through hard and
soft iron with local disturbances, barometer, GNSS with noise and outages — and writes a
traverse-session/1 file that `traverse reconstruct` reads. The truth (the walked path, the
steps, the disturbed periods, the sensor errors used) goes to --truth.

scenarios:
)";
  for (const auto& sc : sim::scenarios())
    h += "  " + sc.name + std::string(sc.name.size() < 20 ? 20 - sc.name.size() : 1, ' ') +
         sc.description + "\n";
  h += R"(
options:
  -o, --output FILE   the session (traverse-session/1 JSON); required ("-" for stdout)
  --truth FILE        the ground truth as JSON
  --seed N            random seed (default 1); the same seed gives the same session
  --placement P       belt (default), hand, pocket, back-pocket, swinging-hand or bag
  --as FORMAT         what to write: native (default, traverse-session/1), sensorlogger-zip
                      (an Android Sensor Logger zip export: Accelerometer without gravity and
                      Gravity, Gyroscope, Magnetometer, Barometer, Location, Metadata CSVs),
                      sensorlogger-json (its JSON export) or sensorlogger-push (the HTTP Push
                      messages the app would send, one JSON message a line, 1 s batches);
                      the Sensor Logger formats carry no control points
  -h, --help          this text
)";
  return h;
}

}  // namespace

int simulate_main(const Args& args) {
  std::string scenario, output, truth, value, as = "native";
  sim::ScenarioOptions options;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      if (asks_for_help(a)) return print_help(help_text());
      if (take_option(args, i, "-o", value) || take_option(args, i, "--output", value)) {
        output = value;
      } else if (take_option(args, i, "--truth", value)) {
        truth = value;
      } else if (take_option(args, i, "--seed", value)) {
        const double s = parse_number("--seed", value);
        if (s < 0 || s != static_cast<double>(static_cast<long long>(s)))
          throw std::invalid_argument("--seed: expected a non-negative integer, found " + value);
        options.seed = static_cast<std::uint64_t>(s);
      } else if (take_option(args, i, "--as", value)) {
        if (value != "native" && value != "sensorlogger-zip" && value != "sensorlogger-json" &&
            value != "sensorlogger-push")
          throw std::invalid_argument(
              "--as: expected native, sensorlogger-zip, sensorlogger-json or sensorlogger-push, "
              "found '" +
              value + "'");
        as = value;
      } else if (take_option(args, i, "--placement", value)) {
        const auto& names = sim::placement_names();
        if (std::find(names.begin(), names.end(), value) == names.end())
          throw std::invalid_argument(
              "--placement: expected belt, hand, pocket, back-pocket, swinging-hand or bag, "
              "found '" +
              value + "'");
        options.placement = value;
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown option " + a + " (see traverse simulate --help)");
      } else if (scenario.empty()) {
        scenario = a;
      } else {
        throw std::invalid_argument("one scenario expected, found a second: " + a);
      }
    }
    if (scenario.empty())
      throw std::invalid_argument("missing SCENARIO (see traverse simulate --help)");
    if (output.empty()) throw std::invalid_argument("missing -o SESSION.json");
    // The Earth's field the reconstruction will assume: the simulated compass must agree with it.
    bool known = false;
    for (const auto& n : sim::scenario_names()) known = known || n == scenario;
    if (!known) {
      std::string names;
      for (const auto& n : sim::scenario_names()) names += (names.empty() ? "" : ", ") + n;
      throw std::invalid_argument("unknown scenario '" + scenario + "' (expected one of " + names +
                                  ")");
    }
    const auto f =
        geo::wmm_field(options.lat0, options.lon0, options.h0, geo::decimal_year(options.t0_unix));
    options.field = sim::EarthField{f.north_nt, f.east_nt, f.down_nt};
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "traverse simulate: %s\n", e.what());
    return kExitBadInput;
  }
  const sim::Simulation s = sim::simulate(scenario, options);
  if (as == "sensorlogger-zip") {
    write_file(output, api::write_sensorlogger_zip(s.session, false, scenario));
  } else if (as == "sensorlogger-json") {
    write_file(output, api::write_sensorlogger_json(s.session));
  } else if (as == "sensorlogger-push") {
    std::string lines;
    for (const auto& m : api::write_sensorlogger_push(
             s.session, "sim-" + scenario + "-" + std::to_string(options.seed), s.session.device.id,
             1.0))
      lines += m + "\n";
    write_file(output, lines);
  } else {
    write_file(output, api::write_native_session(s.session));
  }
  if (!truth.empty()) write_file(truth, sim::truth_to_json(s.truth));
  std::fprintf(stderr, "%s: %zu true steps, %.0f s, written to %s%s%s\n", scenario.c_str(),
               s.truth.steps.size(),
               s.session.accelerometer.empty() ? 0.0 : s.session.accelerometer.t.back(),
               output.c_str(), truth.empty() ? "" : ", truth to ", truth.c_str());
  return kExitOk;
}

}  // namespace traverse::cli
