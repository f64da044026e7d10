// Live push: the input is a series of Sensor Logger HTTP push bodies separated by 0x1E (record
// separator). Each is parsed and added to the assembler, and what it releases goes straight into
// the incremental engine, as server/rest/live_push.cpp does: unvalidated samples, so the engine's
// own per-sample checks are what stand between a device's bytes and its filters.
#include <cstdint>
#include <string_view>

#include "api/parse_error.hpp"
#include "api/sensorlogger_push.hpp"
#include "engine/engine.hpp"

using namespace traverse;

namespace {

void feed(engine::Engine& engine, const std::vector<api::SensorSample>& samples) {
  for (const auto& s : samples) api::push_to(engine, s);
  (void)engine.take_steps();
  (void)engine.take_fixes();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  api::PushAssembler assembler;
  engine::Engine engine{engine::EngineConfig{}};
  std::size_t released = 0;
  while (!rest.empty()) {
    const auto cut = rest.find('\x1e');
    const std::string_view body = rest.substr(0, cut);
    rest = cut == std::string_view::npos ? std::string_view{} : rest.substr(cut + 1);
    try {
      assembler.add(api::parse_sensorlogger_push(body));
    } catch (const api::ParseError&) {
      continue;
    }
    const auto ready = assembler.take_ready();
    released += ready.size();
    // Bounded work per input: the fuzzer looks for wrong behaviour, not long sessions.
    if (released > 20000) return 0;
    feed(engine, ready);
  }
  feed(engine, assembler.take_rest());
  engine.finish();
  (void)engine.take_steps();
  (void)engine.summary();
  try {
    (void)assembler.build();
  } catch (const api::ParseError&) {
  }
  return 0;
}
