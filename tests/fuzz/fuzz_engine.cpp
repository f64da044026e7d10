// The incremental engine fed directly, as a live session feeds it: no parser, no validation in
// front. The input is a run of 8-byte records, each one sample:
//   byte 0      stream (low 3 bits: 0, 5, 7 accelerometer; 1, 6 gyroscope; 2 magnetometer;
//               3 barometer; 4 GNSS fix); bit 3: one value is a raw float32 bit pattern (NaN,
//               infinities, denormals, 1e38) read from bytes 2–5, in the first place or, with
//               bit 4, the second
//   byte 1      time step: b × 1 ms, 255 = a 100 s gap
//   bytes 2–7   three int16 values, scaled per stream to realistic ranges
// The same samples then go through validate() and, when usable, reconstruct(): its real-time
// pass must decide exactly the steps the sample-by-sample feed decided (issue 3: "--mode realtime
// must give the same steps as feeding the samples one by one"; a difference aborts), and its
// post pass runs the adjustment and the heading smoother.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "engine/engine.hpp"
#include "engine/validation.hpp"

using namespace traverse;

namespace {

struct Sample {
  int stream = 0;
  double t = 0, v[3] = {0, 0, 0};
};

double scaled(std::int16_t raw, int stream, int axis) {
  switch (stream) {
    case 0:
      return raw / 1000.0;  // m/s², ±32 (gravity included)
    case 1:
      return raw / 5000.0;  // rad/s, ±6.5
    case 2:
      return raw / 300.0;  // µT, ±109
    case 3:
      return 1013.25 + raw / 100.0;  // hPa
    default:                         // GNSS: lat, lon around 46.5°N 6.6°E; accuracy m
      return axis == 0 ? 46.5 + raw * 1e-6 : axis == 1 ? 6.6 + raw * 1e-6 : raw / 1000.0;
  }
}

std::vector<Sample> decode(const std::uint8_t* data, std::size_t size) {
  static constexpr int kStream[8] = {0, 1, 2, 3, 4, 0, 1, 0};
  std::vector<Sample> out;
  double t = 0;
  for (std::size_t i = 0; i + 8 <= size && out.size() < 30000; i += 8) {
    const std::uint8_t* r = data + i;
    Sample s;
    s.stream = kStream[r[0] & 7];
    t += r[1] == 255 ? 100.0 : r[1] * 1e-3;
    s.t = t;
    std::int16_t w[3];
    std::memcpy(w, r + 2, 6);
    for (int a = 0; a < 3; ++a) s.v[a] = scaled(w[a], s.stream, a);
    if (r[0] & 8) {
      float f;
      std::memcpy(&f, r + 2, 4);
      s.v[r[0] >> 4 & 1] = f;  // one raw value, in the first or second place
    }
    out.push_back(s);
  }
  return out;
}

void add(engine::Vec3Series& series, const Sample& s) {
  series.t.push_back(s.t);
  series.x.push_back(s.v[0]);
  series.y.push_back(s.v[1]);
  series.z.push_back(s.v[2]);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<Sample> samples = decode(data, size);
  engine::Session session;
  for (const auto& s : samples) {
    switch (s.stream) {
      case 0:
        add(session.accelerometer, s);
        break;
      case 1:
        add(session.gyroscope, s);
        break;
      case 2:
        add(session.magnetometer, s);
        break;
      case 3:
        session.barometer.t.push_back(s.t);
        session.barometer.pressure_hpa.push_back(s.v[0]);
        break;
      default:
        for (auto* field :
             {&session.gnss.v_acc_m, &session.gnss.speed_mps, &session.gnss.course_deg})
          field->push_back(engine::kNaN);
        session.gnss.t.push_back(s.t);
        session.gnss.lat.push_back(s.v[0]);
        session.gnss.lon.push_back(s.v[1]);
        session.gnss.alt.push_back(400);
        session.gnss.h_acc_m.push_back(s.v[2]);
    }
  }
  engine::EngineConfig config = config_for(session);
  config.storey_height_m = 3.0;
  engine::Engine engine(config);
  std::vector<engine::Step> live;
  for (const auto& s : samples) {
    switch (s.stream) {
      case 0:
        engine.push_accelerometer(s.t, s.v[0], s.v[1], s.v[2]);
        break;
      case 1:
        engine.push_gyroscope(s.t, s.v[0], s.v[1], s.v[2]);
        break;
      case 2:
        engine.push_magnetometer(s.t, s.v[0], s.v[1], s.v[2]);
        break;
      case 3:
        engine.push_pressure(s.t, s.v[0]);
        break;
      default:
        engine.push_gnss({s.t, s.v[0], s.v[1], 400, s.v[2]});
    }
    for (auto& st : engine.take_steps()) live.push_back(st);
  }
  engine.finish();
  for (auto& st : engine.take_steps()) live.push_back(st);
  (void)engine.take_fixes();
  (void)engine.summary();
  if (!validate(session).usable()) return 0;
  const engine::Reconstruction realtime = reconstruct(session, config, engine::Mode::realtime);
  const auto& r = realtime.steps;
  for (std::size_t i = 0; i < std::max(r.size(), live.size()); ++i) {
    if (i < r.size() && i < live.size() && r[i].t == live[i].t && r[i].e_m == live[i].e_m &&
        r[i].n_m == live[i].n_m && r[i].azimuth_deg == live[i].azimuth_deg)
      continue;
    std::fprintf(stderr, "step %zu differs: reconstruct %zu steps, live %zu steps\n", i, r.size(),
                 live.size());
    if (i < r.size())
      std::fprintf(stderr, "  reconstruct t %.6f e %.6f n %.6f az %.6f\n", r[i].t, r[i].e_m,
                   r[i].n_m, r[i].azimuth_deg);
    if (i < live.size())
      std::fprintf(stderr, "  live        t %.6f e %.6f n %.6f az %.6f\n", live[i].t, live[i].e_m,
                   live[i].n_m, live[i].azimuth_deg);
    std::abort();
  }
  (void)reconstruct(session, config, engine::Mode::post);
  return 0;
}
