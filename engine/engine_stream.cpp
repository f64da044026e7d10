// The time-ordered merge of the streams: samples go in stream by stream, in any interleaving,
// and are processed in time order, in reconstruct()'s order at equal times.
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/engine_impl.hpp"

namespace traverse::engine {

void Engine::Impl::push_vec3(Sensor s, double t, Vec3 v) {
  static const char* const kFields[] = {"x", "y", "z"};
  const double xyz[3] = {v.x, v.y, v.z};
  if (!merge.validators[s].check(t, xyz, kFields, 3)) return;
  if (!merge.started) {
    // Every IMU stream is expected from the first sample of any: one not seen yet holds the
    // others back for up to max_stream_lag_s, then counts as absent (stalled).
    // Just before t, so that another stream's sample at the same instant is still awaited.
    merge.started = true;
    for (double& lp : merge.last_pushed) lp = std::nextafter(t, -1e300);
  }
  if (t < merge.processed_t) {  // behind a stream treated as stalled: too late to use
    note_late(s, t);
    return;
  }
  merge.last_pushed[s] = std::max(merge.last_pushed[s], t);
  merge.newest_any = std::max(merge.newest_any, t);
  if (config.time_ordered_input) {
    merge.processed_t = t;
    process(s, {t, v});
    return;
  }
  merge.queue[s].push_back({t, v});
  drain(false);
}

void Engine::Impl::note_late(Sensor s, double t) {
  ++merge.late_samples;
  ++merge.late[s];
  const StreamValidator& v = merge.validators[s];
  if (merge.late_samples == 1)
    late_issues.push_back({Severity::warning, v.stream(), v.seen() - 1, "t", t, "late",
                           v.stream() + "[" + std::to_string(v.seen() - 1) +
                               "] at t = " + std::to_string(t) +
                               " arrived after the engine had processed later samples "
                               "(the stream lagged more than max_stream_lag_s); dropped",
                           1});
  else
    late_issues.front().count = merge.late_samples;
}

void Engine::Impl::push_pressure(double t, double hpa) {
  static const char* const kFields[] = {"pressure_hpa"};
  if (!merge.validators[Sensor::barometer].check(t, &hpa, kFields, 1)) return;
  if (config.time_ordered_input || !merge.started) {
    altitude.update_pressure(t, hpa);
    return;
  }
  merge.newest_any = std::max(merge.newest_any, t);
  merge.pressure_queue.push_back({t, hpa});
  drain(false);
}

void Engine::Impl::push_gnss(const GnssFix& f) {
  if (config.time_ordered_input || !merge.started || !std::isfinite(f.t)) {
    on_gnss(f);
    return;
  }
  merge.newest_any = std::max(merge.newest_any, f.t);
  merge.gnss_queue.push_back(f);
  drain(false);
}

// Processes queued samples in time order as far as every active IMU stream allows; one that
// lags the newest sample by more than max_stream_lag_s no longer holds the others back.
void Engine::Impl::drain(bool all) {
  enum class Next { none, imu, pressure, fix };
  const auto& lp = merge.last_pushed;
  const double newest_imu =
      std::max({lp[Sensor::accelerometer], lp[Sensor::gyroscope], lp[Sensor::magnetometer]});
  while (true) {
    Next next = Next::none;
    Sensor imu = Sensor::accelerometer;
    double t = 1e300;
    for (const Sensor s : kImu)
      if (!merge.queue[s].empty() && (next == Next::none || merge.queue[s].front().t < t)) {
        next = Next::imu;
        imu = s;
        t = merge.queue[s].front().t;
      }
    if (!merge.pressure_queue.empty() &&
        (next == Next::none || merge.pressure_queue.front().t < t)) {
      next = Next::pressure;
      t = merge.pressure_queue.front().t;
    }
    if (!merge.gnss_queue.empty() && (next == Next::none || merge.gnss_queue.front().t < t)) {
      next = Next::fix;
      t = merge.gnss_queue.front().t;
    }
    if (next == Next::none) return;
    if (!all) {
      // The barometer and GNSS do not hold the IMU back; the IMU holds them back. A stalled
      // stream resumes, if ever, at or after the newest time pushed: a sample at that time
      // waits for the next one, so that the order at equal times stays reconstruct()'s.
      const double newest = next == Next::imu ? newest_imu : merge.newest_any;
      bool ready = true;
      for (const Sensor s : kImu) {
        if ((next == Next::imu && s == imu) || !merge.queue[s].empty() || lp[s] >= t) continue;
        const bool stalled = newest - lp[s] > config.max_stream_lag_s;
        if (!stalled || t >= newest) ready = false;
      }
      if (!ready) return;
    }
    if (next == Next::pressure) {
      const PressureSample p = merge.pressure_queue.front();
      merge.pressure_queue.pop_front();
      altitude.update_pressure(p.t, p.hpa);
    } else if (next == Next::fix) {
      const GnssFix f = merge.gnss_queue.front();
      merge.gnss_queue.pop_front();
      on_gnss(f);
    } else {
      const Sample smp = merge.queue[imu].front();
      merge.queue[imu].pop_front();
      merge.processed_t = t;
      process(imu, smp);
    }
  }
}

void Engine::Impl::process(Sensor s, const Sample& smp) {
  merge.seen[s] = true;  // when processed, not pushed: the samples before it see it absent
  switch (s) {
    case Sensor::accelerometer:
      on_accel(smp.t, smp.v);
      break;
    case Sensor::gyroscope:
      on_gyro(smp.t, smp.v);
      break;
    case Sensor::magnetometer:
      on_mag(smp.t, smp.v);
      break;
    case Sensor::barometer:
      break;
  }
}

void Engine::Impl::finish_all() {
  if (merge.finished) return;
  merge.finished = true;
  drain(true);
  steps.finish();
  for (const auto& ev : steps.take_steps()) on_step(ev);
  if (anchor.kind != Anchor::Kind::none && !anchor.resolved) resolve_anchor_before(1e300);
  pass_control_points_before(1e300);  // those after the last step: the walk ends there
  for (auto& ride : altitude.take_rides()) sum.elevator_rides.push_back(ride);
}

}  // namespace traverse::engine
