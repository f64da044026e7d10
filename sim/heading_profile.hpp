#pragma once
// The walker's heading through time: a C¹ cubic Hermite curve through knots, so the gyroscope
// sees a smooth turn rate and the heading change is exactly the integral of that rate.
#include <cmath>
#include <limits>
#include <vector>

namespace traverse::sim {

struct HeadingKnot {
  double t = 0;
  double azimuth_rad = 0;  // clockwise from true north, unwrapped (a full turn adds 2π)
  double rate_rad_s = std::numeric_limits<double>::quiet_NaN();  // NaN: Catmull–Rom from neighbours
};

class HeadingProfile {
 public:
  HeadingProfile() = default;
  explicit HeadingProfile(std::vector<HeadingKnot> knots);  // times strictly increasing

  double azimuth(double t) const;  // held constant before the first and after the last knot
  double rate(double t) const;

 private:
  std::size_t segment(double t) const;  // index i with knots_[i].t <= t < knots_[i+1].t
  std::vector<HeadingKnot> knots_;
};

}  // namespace traverse::sim
