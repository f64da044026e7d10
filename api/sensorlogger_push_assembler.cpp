// PushAssembler: messages in any order → one session (build) or a time-ordered live feed
// (take_ready). The live rule is deliberately simple: release by messageId, whole messages at
// a time, and drop what would go back in time.
#include <algorithm>
#include <cmath>
#include <limits>

#include "api/sensorlogger.hpp"
#include "api/sensorlogger_push.hpp"
#include "api/sensorlogger_records.hpp"
#include "engine/engine.hpp"

namespace traverse::api {
namespace {

using sensorlogger::Stream;

double valid_or_nan(double v) {
  return v >= 0 ? v : engine::kNaN;
}

// Release order for equal times: gravity before the accelerometer it completes.
int rank(std::string_view name) {
  return name == "gravity" ? 0 : 1;
}

// The messages' samples merged by time.
std::vector<const PushSample*> by_time(const std::vector<const PushMessage*>& batch) {
  std::vector<const PushSample*> samples;
  for (const PushMessage* m : batch)
    for (const PushSample& s : m->payload) samples.push_back(&s);
  std::stable_sort(samples.begin(), samples.end(), [](const PushSample* a, const PushSample* b) {
    if (a->time_ns != b->time_ns) return a->time_ns < b->time_ns;
    return rank(a->name) < rank(b->name);
  });
  return samples;
}

}  // namespace

PushAssembler::PushAssembler(PushAssemblerOptions options)
    : options_(options), next_id_(options.first_message_id) {}

bool PushAssembler::add(PushMessage message) {
  if (by_id_.empty()) {
    session_id_ = message.session_id;
    device_id_ = message.device_id;
  } else if (message.session_id != session_id_) {
    ParseLocation where;
    where.field = "sessionId";
    throw ParseError(std::move(where), "expected \"" + session_id_ +
                                           "\" (the session being assembled), found \"" +
                                           message.session_id + "\"");
  }
  const std::int64_t id = message.message_id;
  if (by_id_.contains(id)) {
    ++duplicates_;
    return false;
  }
  for (const auto& s : message.payload) total_seen_ |= s.name == "totalacceleration";
  by_id_.emplace(id, std::move(message));
  waiting_.insert(id);
  return true;
}

std::vector<SensorSample> PushAssembler::take_ready() {
  return release(false);
}
std::vector<SensorSample> PushAssembler::take_rest() {
  return release(true);
}

// Which messages go now: any that arrived after their id was given up (their samples are
// mostly late), then the run of consecutive ids, skipping a gap once it has been waited out.
std::vector<const PushMessage*> PushAssembler::next_messages(bool everything) {
  std::vector<const PushMessage*> batch;
  while (!waiting_.empty() && *waiting_.begin() < next_id_) {
    batch.push_back(&by_id_.at(*waiting_.begin()));
    waiting_.erase(waiting_.begin());
  }
  while (!waiting_.empty()) {
    const std::int64_t first = *waiting_.begin();
    if (first == next_id_) {
      batch.push_back(&by_id_.at(first));
      waiting_.erase(waiting_.begin());
      ++next_id_;
    } else if (everything || waiting_.size() > options_.max_wait_messages) {
      lost_count_ += static_cast<std::size_t>(first - next_id_);
      next_id_ = first;
    } else {
      break;
    }
  }
  return batch;
}

// False for a sample older than one released already (counted) or a repeat of its stream's
// last time; otherwise it is the newest released.
bool PushAssembler::admit(const PushSample& p) {
  if (released_any_ && p.time_ns < last_released_ns_) {
    ++late_samples_;
    return false;
  }
  auto& last_of_name = last_time_[p.name];
  if (last_of_name.first && last_of_name.second == p.time_ns) return false;  // a repeat
  last_of_name = {true, p.time_ns};
  released_any_ = true;
  last_released_ns_ = p.time_ns;
  return true;
}

// samples[i] as the engine takes it; false when it gives nothing of its own: gravity (kept for
// the accelerometer), an accelerometer sample with no gravity yet, a placeholder fix, a stream
// not used.
bool PushAssembler::to_sensor_sample(const std::vector<const PushSample*>& samples, std::size_t i,
                                     SensorSample& s) {
  const PushSample& p = *samples[i];
  const double sign = options_.ios_frames ? -1.0 : 1.0;
  s.time_ns = p.time_ns;
  s.t = static_cast<double>(p.time_ns - t0_ns_) * 1e-9;
  if (p.name == "gravity") {
    have_gravity_ = true;
    gravity_[0] = p.x, gravity_[1] = p.y, gravity_[2] = p.z;
    return false;
  }
  if (p.name == "totalacceleration" || (p.name == "accelerometer" && !total_seen_)) {
    s.kind = SensorSample::Kind::accelerometer;
    s.x = sign * p.x, s.y = sign * p.y, s.z = sign * p.z;
    if (p.name == "accelerometer") {
      if (!have_gravity_) {
        // No gravity released yet: borrow the first one further on in this batch.
        for (std::size_t j = i + 1; j < samples.size() && !have_gravity_; ++j)
          if (samples[j]->name == "gravity") {
            have_gravity_ = true;
            gravity_[0] = samples[j]->x, gravity_[1] = samples[j]->y, gravity_[2] = samples[j]->z;
          }
        if (!have_gravity_) {
          ++unmatched_samples_;
          return false;
        }
      }
      s.x += sign * gravity_[0], s.y += sign * gravity_[1], s.z += sign * gravity_[2];
    }
  } else if (p.name == "gyroscope") {
    s.kind = SensorSample::Kind::gyroscope;
    s.x = p.x, s.y = p.y, s.z = p.z;
  } else if (p.name == "magnetometer") {
    s.kind = SensorSample::Kind::magnetometer;
    s.x = p.x, s.y = p.y, s.z = p.z;
  } else if (p.name == "barometer") {
    s.kind = SensorSample::Kind::barometer;
    s.pressure_hpa = p.pressure_hpa;
  } else if (p.name == "location") {
    if (p.latitude == 0 && p.longitude == 0) return false;  // no fix yet
    s.kind = SensorSample::Kind::gnss;
    s.lat = p.latitude, s.lon = p.longitude, s.alt = p.altitude;
    s.h_acc_m = valid_or_nan(p.horizontal_accuracy);
    s.v_acc_m = valid_or_nan(p.vertical_accuracy);
    s.speed_mps = valid_or_nan(p.speed);
    s.course_deg = valid_or_nan(p.bearing);
  } else {
    return false;  // uncalibrated variants and accelerometer when totalacceleration is there
  }
  return true;
}

std::vector<SensorSample> PushAssembler::release(bool everything) {
  const std::vector<const PushSample*> samples = by_time(next_messages(everything));
  if (!released_any_ && !samples.empty()) t0_ns_ = samples.front()->time_ns;
  std::vector<SensorSample> out;
  out.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!admit(*samples[i])) continue;
    SensorSample s;
    if (to_sensor_sample(samples, i, s)) out.push_back(s);
  }
  return out;
}

ParsedSession PushAssembler::assemble_all() const {
  sensorlogger::Recording rec;
  rec.platform = options_.ios_frames ? "ios" : "android";
  if (options_.ios_frames) rec.standardised = false;
  rec.session_id = session_id_;
  rec.device_id = device_id_;
  std::map<std::string, std::size_t> unused;
  for (const auto& [id, m] : by_id_) {
    for (const auto& [name, n] : m.unused) unused[name] += n;
    for (const PushSample& p : m.payload) {
      const auto* info = sensorlogger::stream_for_push(p.name);
      if (info == nullptr) continue;
      auto& r = rec[info->stream];
      if (r.source.empty()) r.source = "push " + std::string(info->push);
      r.time.push_back(p.time_ns);
      switch (info->stream) {
        case Stream::barometer:
          r.values.push_back(p.pressure_hpa);
          break;
        case Stream::location:
          r.values.insert(r.values.end(),
                          {p.latitude, p.longitude, p.altitude, p.horizontal_accuracy,
                           p.vertical_accuracy, p.speed, p.bearing});
          break;
        default:
          r.values.insert(r.values.end(), {p.x, p.y, p.z});
      }
    }
  }
  for (const auto& [name, n] : unused)
    rec.unused["push " + name] = "(" + std::to_string(n) + " readings)";
  if (!by_id_.empty()) {
    const std::int64_t first = by_id_.begin()->first, last = by_id_.rbegin()->first;
    const auto missing = static_cast<std::size_t>(last - first + 1) - by_id_.size();
    std::string note = std::to_string(by_id_.size()) + " push messages (messageId " +
                       std::to_string(first) + " to " + std::to_string(last) + ")";
    if (missing > 0) note += ", " + std::to_string(missing) + " missing (lost in delivery)";
    if (duplicates_ > 0) note += ", " + std::to_string(duplicates_) + " repeats ignored";
    rec.notes.push_back(note);
  }
  if (!options_.ios_frames)
    rec.notes.push_back(
        "push messages carry no platform: Android's axis conventions assumed (an iPhone "
        "without \"Standardise Units & Frames\" needs PushAssemblerOptions::ios_frames)");
  return sensorlogger::assemble(std::move(rec), kSensorLoggerPushFormat);
}

engine::Session PushAssembler::build() const {
  return assemble_all().session;
}
std::vector<std::string> PushAssembler::notes() const {
  return assemble_all().notes;
}

void push_to(engine::Engine& engine, const SensorSample& s) {
  using K = SensorSample::Kind;
  switch (s.kind) {
    case K::accelerometer:
      engine.push_accelerometer(s.t, s.x, s.y, s.z);
      break;
    case K::gyroscope:
      engine.push_gyroscope(s.t, s.x, s.y, s.z);
      break;
    case K::magnetometer:
      engine.push_magnetometer(s.t, s.x, s.y, s.z);
      break;
    case K::barometer:
      engine.push_pressure(s.t, s.pressure_hpa);
      break;
    case K::gnss:
      engine.push_gnss({s.t, s.lat, s.lon, s.alt, s.h_acc_m, s.speed_mps});
      break;
  }
}

}  // namespace traverse::api
