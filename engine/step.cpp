#include "engine/step.hpp"

namespace traverse::engine {

std::string_view to_string(AzimuthSource s) {
  switch (s) {
    case AzimuthSource::compass:
      return "compass";
    case AzimuthSource::gyro:
      return "gyro";
    case AzimuthSource::fused:
      return "fused";
    case AzimuthSource::held:
      return "held";
  }
  return "held";
}

}  // namespace traverse::engine
