#pragma once
// The ways of moving that the seed's pattern recognition tells apart (§2, Figure 2): the walker
// faces one way and may move forwards, backwards or sideways, climb or descend stairs, turn on
// the spot or stand. The vocabulary is shared by the classifier and the simulator's truth.
#include <array>
#include <cstddef>
#include <numbers>
#include <optional>
#include <string_view>

namespace traverse::engine {

enum class MotionType {
  forward,
  backward,
  side_left,
  side_right,
  stairs_up,
  stairs_down,
  turning,
  standing
};

inline constexpr std::size_t kMotionTypes = 8;

inline constexpr std::array<MotionType, kMotionTypes> kAllMotionTypes = {
    MotionType::forward,   MotionType::backward,    MotionType::side_left, MotionType::side_right,
    MotionType::stairs_up, MotionType::stairs_down, MotionType::turning,   MotionType::standing};

constexpr std::size_t index_of(MotionType m) {
  return static_cast<std::size_t>(m);
}

constexpr std::string_view to_string(MotionType m) {
  switch (m) {
    case MotionType::forward:
      return "forward";
    case MotionType::backward:
      return "backward";
    case MotionType::side_left:
      return "side_left";
    case MotionType::side_right:
      return "side_right";
    case MotionType::stairs_up:
      return "stairs_up";
    case MotionType::stairs_down:
      return "stairs_down";
    case MotionType::turning:
      return "turning";
    case MotionType::standing:
      return "standing";
  }
  return "forward";
}

constexpr std::optional<MotionType> motion_type_from_string(std::string_view s) {
  for (const MotionType m : kAllMotionTypes)
    if (to_string(m) == s) return m;
  return std::nullopt;
}

// Whether the step moves the walker over the ground: turning on the spot and standing do not
// (seed §5: no displacement, no growth of the uncertainty).
constexpr bool displaces(MotionType m) {
  return m != MotionType::turning && m != MotionType::standing;
}

// Direction of the displacement relative to the facing direction, clockwise (azimuths are
// clockwise from north): backwards +180°, a side-step to the right +90°, to the left −90°.
constexpr double azimuth_offset_rad(MotionType m) {
  switch (m) {
    case MotionType::backward:
      return std::numbers::pi;
    case MotionType::side_left:
      return -std::numbers::pi / 2;
    case MotionType::side_right:
      return std::numbers::pi / 2;
    default:
      return 0.0;
  }
}

}  // namespace traverse::engine
