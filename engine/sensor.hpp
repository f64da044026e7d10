#pragma once
// The sensor streams the core takes, and arrays indexed by them (or by any enum whose values
// count from 0), so that a count or a validator is looked up by name, never by a bare 0–3.
#include <array>
#include <cstddef>

namespace traverse::engine {

// The IMU streams first: they are merged sample by sample (engine_stream.cpp).
enum class Sensor { accelerometer, gyroscope, magnetometer, barometer };
inline constexpr std::size_t kSensors = 4;
inline constexpr std::size_t kImuSensors = 3;
inline constexpr std::array<Sensor, kImuSensors> kImu = {Sensor::accelerometer, Sensor::gyroscope,
                                                         Sensor::magnetometer};

template <class T, class Enum, std::size_t N>
struct EnumArray {
  std::array<T, N> values{};
  T& operator[](Enum e) { return values[static_cast<std::size_t>(e)]; }
  const T& operator[](Enum e) const { return values[static_cast<std::size_t>(e)]; }
  auto begin() { return values.begin(); }
  auto end() { return values.end(); }
  auto begin() const { return values.begin(); }
  auto end() const { return values.end(); }
  bool operator==(const EnumArray&) const = default;
};

}  // namespace traverse::engine
