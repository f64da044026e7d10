#pragma once
// Magnetometer calibration: the seed's simplified 4-parameter horizontal calibration (§3,
// after Caruso 1997), and the rigorous 3-D hard/soft-iron one it alludes to (an ellipsoid fit),
// with collectors that keep bounded memory however long the session.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "engine/compass.hpp"
#include "engine/vec3.hpp"

namespace traverse::engine {

// ---- 4-parameter horizontal calibration -------------------------------------------------------

// The seed's Hx = Xsf·HXmes + X0, Hy = Ysf·HYmes + Y0, applied to the tilt-compensated field.
struct HorizontalCalibration {
  double x_scale = 1, y_scale = 1, x0 = 0, y0 = 0;
  HorizontalField apply(HorizontalField h) const {
    return {x_scale * h.x + x0, y_scale * h.y + y0};
  }
};

// Least-squares axis-aligned ellipse A·x² + B·y² + C·x + D·y + E = 0 through the samples; the
// scales map it onto a circle whose radius is the mean of its semi-axes (the mean horizontal
// magnitude is kept) and the offsets move its centre to the origin. nullopt when fewer than 8
// samples, when the fit is not an ellipse, is implausibly elongated (axis ratio above 2) or
// misses the samples by more than 15 % of the radius (RMS), or when the calibrated directions
// leave a gap wider than 360° − min_coverage_deg. Throws std::invalid_argument naming the first
// non-finite sample.
std::optional<HorizontalCalibration> fit_horizontal(std::span<const HorizontalField> samples,
                                                    double min_coverage_deg = 270);

// Angular coverage (degrees, 0–360) of the directions of samples about a centre: 360° minus
// the widest gap between consecutive directions.
double angular_coverage_deg(std::span<const HorizontalField> samples, HorizontalField centre);

// ---- 3-D hard and soft iron -------------------------------------------------------------------

enum class IronModel { sphere, ellipsoid };  // hard iron only, or hard and soft iron

struct IronCalibration {
  std::array<double, 3> offset{0, 0, 0};                  // hard iron, µT (device frame)
  std::array<double, 9> soft{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major, symmetric positive definite
  double field_ut = 0;     // radius of the sphere the corrected field lies on
  double residual_ut = 0;  // RMS of |apply(sample)| − field_ut over the fitted samples
  IronModel model = IronModel::sphere;

  // soft · (raw − offset)
  Vec3 apply(Vec3 raw) const;
};

// Thresholds that say when samples span "enough" orientations. Directions are those of the
// corrected samples on the unit sphere; their covariance has eigenvalues 1/3 for a uniform
// sphere, 1/12 along the axis of a uniform hemisphere or a ±30° belt, (1 − cos a)²/12 for a
// cap of half-angle a, and ~0 for samples in one plane.
struct IronFitSettings {
  double min_direction_variance = 0.05;          // ellipsoid: a cap of half-angle ≳ 77°
  double min_direction_variance_sphere = 0.015;  // sphere: a cap of half-angle ≳ 55°
  // RMS misfit / field: a fit to a noise cluster misses by ~40 %; the calibration gestures of
  // the IPIN 2023 phones by 1–5 %, or 7 % and more where the field was disturbed meanwhile.
  double max_relative_residual = 0.06;
  double max_axis_ratio = 1.5;  // longest / shortest semi-axis: soft iron is a few per cent
  std::size_t min_samples = 12;
};

// Ellipsoid (10-parameter quadric) least squares: offset = its centre, soft = the symmetric
// square root of its shape matrix scaled so corrected samples lie on a sphere of radius
// field_ut, or of the geometric mean of the semi-axes (volume kept) when field_ut is not given.
// nullopt when the quadric is not an ellipsoid or the settings' coverage checks fail. Throws
// std::invalid_argument naming the first non-finite sample.
std::optional<IronCalibration> fit_ellipsoid(std::span<const Vec3> samples,
                                             std::optional<double> field_ut = std::nullopt,
                                             const IronFitSettings& settings = {});

// Sphere (4-parameter) least squares, hard iron only, for moderate coverage.
std::optional<IronCalibration> fit_sphere(std::span<const Vec3> samples,
                                          const IronFitSettings& settings = {});

// ---- Collectors -------------------------------------------------------------------------------

// Raw device-frame samples binned by their direction about a reference centre on a grid of
// near-square cells about 15° across (12 bands of 15° in latitude, each cut into
// round(24·cos latitude) sectors: 184 cells), one running mean per cell: fixed memory, and a
// long walk in one direction fills one cell instead of swamping the fit. Compact cells shrink
// every cell mean towards the centre alike (≈ 0.6 % of the radius when a cell is filled
// uniformly), so they do not fake soft iron.
// Directions are taken about the reference centre: any point inside the ellipsoid will do (each
// direction then meets it once), and the origin is inside unless the hard iron exceeds the
// field. Once the cell means give an ellipsoid fit, the centre moves to the fitted offset (and the
// cells are re-binned) whenever the two differ by more than 5 % of the field, so that cells become
// uniform on the ellipsoid. Seed the centre with a stored hard iron when there is one: with the
// origin outside the ellipsoid two sides of it fold into the same cells and no fit succeeds.
class MagCalibrationCollector {
 public:
  static constexpr int kBands = 12, kBins = 184;
  static constexpr int kMinCellsToRecentre = 16;

  explicit MagCalibrationCollector(Vec3 initial_centre_ut = {}) : centre_(initial_centre_ut) {}

  void add(Vec3 raw_ut);    // throws std::invalid_argument for a non-finite sample
  double coverage() const;  // fraction of the solid angle in occupied cells
  int occupied_bins() const { return occupied_; }
  std::uint64_t samples() const { return samples_; }
  Vec3 centre() const { return centre_; }
  // Ellipsoid on the cell means, else sphere (with the cells it misses most set aside when
  // it misses: fit_sphere_trimmed in the .cpp), else nullopt.
  std::optional<IronCalibration> fit(std::optional<double> field_ut = std::nullopt,
                                     const IronFitSettings& settings = {}) const;

 private:
  struct Bin {
    Vec3 mean;
    std::uint64_t count = 0;
  };
  int bin_of(Vec3 raw) const;
  void recentre();

  std::array<Bin, kBins> bins_{};
  Vec3 centre_{};
  int occupied_ = 0;
  std::uint64_t samples_ = 0;
};

// Tilt-compensated horizontal samples binned by direction about a reference centre in 36
// sectors of 10°, for the 4-parameter fit. The horizontal field is only ~20 µT, so a hard iron
// easily puts the origin outside the ellipse: while the centre lies outside the box bounding
// every sample and that box spans at least 10 µT (more than a still sensor's noise), the centre
// moves to the box's middle; after that it follows the fitted ellipse like
// MagCalibrationCollector's. A known offset can seed it.
class HorizontalCalibrationCollector {
 public:
  static constexpr int kBins = 36;
  static constexpr int kMinCellsToRecentre = 12;
  static constexpr double kMinSpanToMoveInside = 10;  // µT

  explicit HorizontalCalibrationCollector(HorizontalField initial_centre_ut = {})
      : centre_(initial_centre_ut) {}

  void add(HorizontalField h);  // throws std::invalid_argument for a non-finite sample
  double coverage() const { return static_cast<double>(occupied_) / kBins; }
  int occupied_bins() const { return occupied_; }
  std::uint64_t samples() const { return samples_; }
  HorizontalField centre() const { return centre_; }
  std::optional<HorizontalCalibration> fit(double min_coverage_deg = 270) const;

 private:
  struct Bin {
    HorizontalField mean;
    std::uint64_t count = 0;
  };
  int bin_of(HorizontalField h) const;
  void recentre();
  void rebin(HorizontalField centre);

  std::array<Bin, kBins> bins_{};
  HorizontalField centre_{};
  HorizontalField lo_{}, hi_{};  // the box bounding every sample
  int occupied_ = 0;
  std::uint64_t samples_ = 0;
};

}  // namespace traverse::engine
