#include "engine/mag_calibration.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace traverse::engine {

namespace {

constexpr double kPi = std::numbers::pi;

// A horizontal ellipse that is believable: soft iron and tilt errors distort it by per cent, not
// by factors; and the calibrated magnitudes' RMS misfit, which tilt-compensation errors while
// walking raise to ~10 %, is ~40 % when the "ellipse" is fitted to a cloud of noise.
constexpr double kMaxEllipseAxisRatio = 2;
constexpr double kMaxEllipseRelativeResidual = 0.15;

std::string describe(double x, double y) {
  return "(" + std::to_string(x) + ", " + std::to_string(y) + ")";
}

std::string describe(Vec3 v) {
  return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

void require_finite(std::span<const HorizontalField> samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!std::isfinite(samples[i].x) || !std::isfinite(samples[i].y)) {
      throw std::invalid_argument("horizontal calibration: sample " + std::to_string(i) +
                                  " is not finite: " + describe(samples[i].x, samples[i].y));
    }
  }
}

void require_finite(std::span<const Vec3> samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!is_finite(samples[i])) {
      throw std::invalid_argument("magnetometer calibration: sample " + std::to_string(i) +
                                  " is not finite: " + describe(samples[i]) + " µT");
    }
  }
}

// Eigenvector of the smallest eigenvalue of the scatter Σ rowᵀ·row: the algebraic least-squares
// conic or quadric with unit coefficient norm.
template <int N>
Eigen::Matrix<double, N, 1> smallest_eigenvector(const Eigen::Matrix<double, N, N>& scatter) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> solver(scatter);
  return solver.eigenvectors().col(0);
}

// Data are centred on their mean and scaled to unit RMS radius before fitting so that the
// monomials are of comparable size and the scatter well conditioned.
struct Normalisation {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double scale = 1;
};

Normalisation normalisation(std::span<const Vec3> samples) {
  Normalisation n;
  for (const Vec3& s : samples) n.mean += Eigen::Vector3d(s.x, s.y, s.z);
  n.mean /= static_cast<double>(samples.size());
  double sum = 0;
  for (const Vec3& s : samples) sum += (Eigen::Vector3d(s.x, s.y, s.z) - n.mean).squaredNorm();
  n.scale = std::sqrt(sum / static_cast<double>(samples.size()));
  return n;
}

// The coverage test shared by both 3-D fits: residual and spread of corrected directions.
bool accept(IronCalibration& cal, std::span<const Vec3> samples, double min_direction_variance,
            const IronFitSettings& settings) {
  double misfit = 0;
  Eigen::Vector3d mean_u = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const Vec3& s : samples) {
    const Vec3 c = cal.apply(s);
    const double r = norm(c);
    misfit += (r - cal.field_ut) * (r - cal.field_ut);
    if (r == 0) continue;
    const Eigen::Vector3d u(c.x / r, c.y / r, c.z / r);
    mean_u += u;
    second += u * u.transpose();
  }
  const double n = static_cast<double>(samples.size());
  cal.residual_ut = std::sqrt(misfit / n);
  if (!(cal.residual_ut <= settings.max_relative_residual * cal.field_ut)) return false;
  mean_u /= n;
  const Eigen::Matrix3d covariance = second / n - mean_u * mean_u.transpose();
  const double least = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues()(0);
  return least >= min_direction_variance;
}

}  // namespace

// ---- 4-parameter horizontal calibration -------------------------------------------------------

double angular_coverage_deg(std::span<const HorizontalField> samples, HorizontalField centre) {
  std::vector<double> angles;
  angles.reserve(samples.size());
  for (const HorizontalField& h : samples) {
    const double dx = h.x - centre.x, dy = h.y - centre.y;
    if (dx == 0 && dy == 0) continue;
    angles.push_back(std::atan2(dy, dx));
  }
  if (angles.empty()) return 0;
  std::sort(angles.begin(), angles.end());
  double widest = angles.front() + 2 * kPi - angles.back();  // the gap across ±π
  for (std::size_t i = 1; i < angles.size(); ++i) {
    widest = std::max(widest, angles[i] - angles[i - 1]);
  }
  return 360.0 - widest * 180.0 / kPi;
}

std::optional<HorizontalCalibration> fit_horizontal(std::span<const HorizontalField> samples,
                                                    double min_coverage_deg) {
  require_finite(samples);
  if (samples.size() < 8) return std::nullopt;
  double mx = 0, my = 0;
  for (const HorizontalField& h : samples) mx += h.x, my += h.y;
  const double n = static_cast<double>(samples.size());
  mx /= n, my /= n;
  double sum = 0;
  for (const HorizontalField& h : samples) sum += (h.x - mx) * (h.x - mx) + (h.y - my) * (h.y - my);
  const double s = std::sqrt(sum / n);
  if (!(s > 0)) return std::nullopt;

  // A·x² + B·y² + C·x + D·y + E = 0 in normalised coordinates.
  Eigen::Matrix<double, 5, 5> scatter = Eigen::Matrix<double, 5, 5>::Zero();
  for (const HorizontalField& h : samples) {
    const double x = (h.x - mx) / s, y = (h.y - my) / s;
    Eigen::Matrix<double, 5, 1> row(x * x, y * y, x, y, 1);
    scatter += row * row.transpose();
  }
  const Eigen::Matrix<double, 5, 1> p = smallest_eigenvector<5>(scatter);
  const double a = p(0), b = p(1);
  if (!(a * b > 0)) return std::nullopt;  // not an ellipse
  const double cx = -p(2) / (2 * a), cy = -p(3) / (2 * b);
  const double g = a * cx * cx + b * cy * cy - p(4);
  if (!(g / a > 0)) return std::nullopt;  // empty or degenerate
  const double ax = s * std::sqrt(g / a), ay = s * std::sqrt(g / b);
  if (std::max(ax, ay) > kMaxEllipseAxisRatio * std::min(ax, ay)) return std::nullopt;

  const double radius = (ax + ay) / 2;
  HorizontalCalibration cal;
  cal.x_scale = radius / ax;
  cal.y_scale = radius / ay;
  cal.x0 = -cal.x_scale * (mx + s * cx);
  cal.y0 = -cal.y_scale * (my + s * cy);

  std::vector<HorizontalField> corrected;
  corrected.reserve(samples.size());
  double misfit = 0;
  for (const HorizontalField& h : samples) {
    corrected.push_back(cal.apply(h));
    const double miss = std::hypot(corrected.back().x, corrected.back().y) - radius;
    misfit += miss * miss;
  }
  if (std::sqrt(misfit / n) > kMaxEllipseRelativeResidual * radius) return std::nullopt;
  if (angular_coverage_deg(corrected, {0, 0}) < min_coverage_deg) return std::nullopt;
  return cal;
}

// ---- 3-D hard and soft iron -------------------------------------------------------------------

Vec3 IronCalibration::apply(Vec3 raw) const {
  const Vec3 d{raw.x - offset[0], raw.y - offset[1], raw.z - offset[2]};
  return {soft[0] * d.x + soft[1] * d.y + soft[2] * d.z,
          soft[3] * d.x + soft[4] * d.y + soft[5] * d.z,
          soft[6] * d.x + soft[7] * d.y + soft[8] * d.z};
}

std::optional<IronCalibration> fit_ellipsoid(std::span<const Vec3> samples,
                                             std::optional<double> field_ut,
                                             const IronFitSettings& settings) {
  require_finite(samples);
  if (field_ut && !(*field_ut > 0 && std::isfinite(*field_ut))) {
    throw std::invalid_argument("magnetometer calibration: field magnitude must be positive, got " +
                                std::to_string(*field_ut) + " µT");
  }
  if (samples.size() < std::max<std::size_t>(settings.min_samples, 10)) return std::nullopt;
  const Normalisation norm_ = normalisation(samples);
  if (!(norm_.scale > 0)) return std::nullopt;

  // xᵀ·M·x + 2·vᵀ·x + j = 0 with M = [a d e; d b f; e f c], v = (g, h, i).
  Eigen::Matrix<double, 10, 10> scatter = Eigen::Matrix<double, 10, 10>::Zero();
  for (const Vec3& s : samples) {
    const Eigen::Vector3d q = (Eigen::Vector3d(s.x, s.y, s.z) - norm_.mean) / norm_.scale;
    const double x = q.x(), y = q.y(), z = q.z();
    Eigen::Matrix<double, 10, 1> row;
    row << x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z, 2 * x, 2 * y, 2 * z, 1;
    scatter += row * row.transpose();
  }
  const Eigen::Matrix<double, 10, 1> p = smallest_eigenvector<10>(scatter);
  Eigen::Matrix3d m;
  m << p(0), p(3), p(4), p(3), p(1), p(5), p(4), p(5), p(2);
  const Eigen::Vector3d v(p(6), p(7), p(8));
  Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Vector3d centre = -lu.solve(v);
  const double k = centre.dot(m * centre) - p(9);
  if (!(k != 0)) return std::nullopt;
  // (x − c)ᵀ·(M/k)·(x − c) = 1: an ellipsoid iff M/k is positive definite.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> shape(m / k);
  const Eigen::Vector3d lambda = shape.eigenvalues();
  if (!(lambda(0) > 0)) return std::nullopt;
  const Eigen::Vector3d semi_axes = norm_.scale * lambda.cwiseSqrt().cwiseInverse();
  if (semi_axes.maxCoeff() > settings.max_axis_ratio * semi_axes.minCoeff()) return std::nullopt;

  IronCalibration cal;
  cal.model = IronModel::ellipsoid;
  cal.field_ut = field_ut ? *field_ut : std::cbrt(semi_axes.prod());
  const Eigen::Vector3d offset = norm_.mean + norm_.scale * centre;
  // soft = F·(shape matrix)^½, the symmetric root, so |soft·(x − offset)| = F on the ellipsoid.
  const Eigen::Matrix3d root = shape.eigenvectors() *
                               (cal.field_ut * lambda.cwiseSqrt() / norm_.scale).asDiagonal() *
                               shape.eigenvectors().transpose();
  for (int i = 0; i < 3; ++i) {
    cal.offset[static_cast<std::size_t>(i)] = offset(i);
    for (int j = 0; j < 3; ++j) cal.soft[static_cast<std::size_t>(3 * i + j)] = root(i, j);
  }
  if (!accept(cal, samples, settings.min_direction_variance, settings)) return std::nullopt;
  return cal;
}

std::optional<IronCalibration> fit_sphere(std::span<const Vec3> samples,
                                          const IronFitSettings& settings) {
  require_finite(samples);
  if (samples.size() < std::max<std::size_t>(settings.min_samples, 4)) return std::nullopt;
  const Normalisation norm_ = normalisation(samples);
  if (!(norm_.scale > 0)) return std::nullopt;

  // |x|² = 2·cᵀ·x + (R² − |c|²): linear in (c, R² − |c|²).
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (const Vec3& s : samples) {
    const Eigen::Vector3d q = (Eigen::Vector3d(s.x, s.y, s.z) - norm_.mean) / norm_.scale;
    const Eigen::Vector4d row(2 * q.x(), 2 * q.y(), 2 * q.z(), 1);
    normal += row * row.transpose();
    rhs += row * q.squaredNorm();
  }
  Eigen::FullPivLU<Eigen::Matrix4d> lu(normal);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Vector4d x = lu.solve(rhs);
  const Eigen::Vector3d centre = x.head<3>();
  const double radius_squared = x(3) + centre.squaredNorm();
  if (!(radius_squared > 0)) return std::nullopt;

  IronCalibration cal;
  cal.model = IronModel::sphere;
  cal.field_ut = norm_.scale * std::sqrt(radius_squared);
  const Eigen::Vector3d offset = norm_.mean + norm_.scale * centre;
  for (int i = 0; i < 3; ++i) cal.offset[static_cast<std::size_t>(i)] = offset(i);
  if (!accept(cal, samples, settings.min_direction_variance_sphere, settings)) return std::nullopt;
  return cal;
}

// ---- Collectors -------------------------------------------------------------------------------

namespace {

// Cells filled before the platform's own calibration settled (Android's output shifts in its
// first seconds), or inside a disturbance, lie off the sphere the other cells agree on. When
// the fit misses, the cells it misses most (beyond twice its RMS, at most a quarter of them)
// are set aside and the fit is tried again, up to three times; the checks stay the same.
std::optional<IronCalibration> fit_sphere_trimmed(std::vector<Vec3> means,
                                                  const IronFitSettings& settings) {
  IronFitSettings loose = settings;
  loose.max_relative_residual = 1;
  const std::size_t min_kept = means.size() - means.size() / 4;
  for (int round = 0; round < 3; ++round) {
    const auto rough = fit_sphere(means, loose);
    if (!rough) return std::nullopt;
    const Vec3 c{rough->offset[0], rough->offset[1], rough->offset[2]};
    std::vector<std::pair<double, std::size_t>> miss(means.size());
    for (std::size_t i = 0; i < means.size(); ++i)
      miss[i] = {std::abs(norm(means[i] - c) - rough->field_ut), i};
    std::sort(miss.begin(), miss.end(), std::greater<>());
    std::size_t drop = 0;
    while (drop < miss.size() && miss[drop].first > 2 * rough->residual_ut &&
           means.size() - drop > min_kept)
      ++drop;
    if (drop == 0) return std::nullopt;
    std::vector<Vec3> kept;
    for (std::size_t k = drop; k < miss.size(); ++k) kept.push_back(means[miss[k].second]);
    means = std::move(kept);
    if (auto cal = fit_sphere(means, settings)) return cal;
  }
  return std::nullopt;
}

// Sectors per 15° latitude band (south to north): round(24·cos(band centre)).
// Binning needs the direction to a fraction of a bin (10° and more), not to the last digit: a
// rational approximation of atan2 (error below 0.3°) keeps the per-sample cost of the
// collectors low.
double coarse_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double mx = std::max(ax, ay);
  if (mx == 0) return 0;
  const double a = std::min(ax, ay) / mx;      // [0, 1]
  double r = a * (kPi / 4 + 0.273 * (1 - a));  // atan(a) to within 0.0038 rad
  if (ay > ax) r = kPi / 2 - r;
  if (x < 0) r = kPi - r;
  return y < 0 ? -r : r;
}

constexpr std::array<int, MagCalibrationCollector::kBands> kSectors{3,  9,  15, 19, 22, 24,
                                                                    24, 22, 19, 15, 9,  3};
constexpr std::array<int, MagCalibrationCollector::kBands + 1> kFirstBin = [] {
  std::array<int, MagCalibrationCollector::kBands + 1> first{};
  for (std::size_t b = 0; b < kSectors.size(); ++b) first[b + 1] = first[b] + kSectors[b];
  return first;
}();
static_assert(kFirstBin.back() == MagCalibrationCollector::kBins);

// Solid angle of one cell of a band, as a fraction of the sphere: (sin top − sin bottom) / 2 / n.
double cell_fraction(int band) {
  const double bottom = (-90.0 + 15.0 * band) * kPi / 180.0;
  const double top = bottom + 15.0 * kPi / 180.0;
  return (std::sin(top) - std::sin(bottom)) / 2.0 / kSectors[static_cast<std::size_t>(band)];
}

int band_of_bin(int bin) {
  int band = 0;
  while (kFirstBin[static_cast<std::size_t>(band + 1)] <= bin) ++band;
  return band;
}

template <typename Point>
void accumulate(Point& mean, std::uint64_t& count, Point x, std::uint64_t weight);

template <>
void accumulate(Vec3& mean, std::uint64_t& count, Vec3 x, std::uint64_t weight) {
  count += weight;
  mean = mean + (static_cast<double>(weight) / static_cast<double>(count)) * (x - mean);
}

template <>
void accumulate(HorizontalField& mean, std::uint64_t& count, HorizontalField x,
                std::uint64_t weight) {
  count += weight;
  const double w = static_cast<double>(weight) / static_cast<double>(count);
  mean = {mean.x + w * (x.x - mean.x), mean.y + w * (x.y - mean.y)};
}

// Moves every cell's mean into the cell it falls in now (after the centre moved); returns the
// number of occupied cells.
template <class Bins, class BinOf>
int rebin_cells(Bins& bins, BinOf bin_of) {
  const Bins old = bins;
  bins = {};
  int occupied = 0;
  for (const auto& b : old) {
    if (b.count == 0) continue;
    auto& target = bins[static_cast<std::size_t>(bin_of(b.mean))];
    if (target.count == 0) ++occupied;
    accumulate(target.mean, target.count, b.mean, b.count);
  }
  return occupied;
}

}  // namespace

int MagCalibrationCollector::bin_of(Vec3 raw) const {
  const Vec3 u = raw - centre_;
  const double r = norm(u);
  static const std::array<double, kBands + 1> edges = [] {
    std::array<double, kBands + 1> e{};
    for (int b = 0; b <= kBands; ++b)
      e[static_cast<std::size_t>(b)] = std::sin(-kPi / 2 + b * kPi / kBands);
    return e;
  }();
  const double sz = r > 0 ? u.z / r : 0.0;
  int band = 0;
  while (band < kBands - 1 && sz >= edges[static_cast<std::size_t>(band + 1)]) ++band;
  const int sectors = kSectors[static_cast<std::size_t>(band)];
  const double longitude = coarse_atan2(u.y, u.x) + kPi;  // [0, 2π]
  const int sector = std::clamp(static_cast<int>(longitude / (2 * kPi) * sectors), 0, sectors - 1);
  return kFirstBin[static_cast<std::size_t>(band)] + sector;
}

void MagCalibrationCollector::add(Vec3 raw_ut) {
  if (!is_finite(raw_ut)) {
    throw std::invalid_argument("magnetometer calibration: sample " + std::to_string(samples_) +
                                " is not finite: " + describe(raw_ut) + " µT");
  }
  ++samples_;
  Bin& bin = bins_[static_cast<std::size_t>(bin_of(raw_ut))];
  const bool fresh = bin.count == 0;
  accumulate(bin.mean, bin.count, raw_ut, 1);
  if (!fresh) return;
  ++occupied_;
  if (occupied_ >= kMinCellsToRecentre) recentre();
}

void MagCalibrationCollector::recentre() {
  // Only the ellipsoid's stricter coverage: a centre moved outside the ellipsoid would fold it.
  std::vector<Vec3> means;
  means.reserve(kBins);
  for (const Bin& b : bins_) {
    if (b.count > 0) means.push_back(b.mean);
  }
  const auto cal = fit_ellipsoid(means);
  if (!cal) return;
  const Vec3 offset{cal->offset[0], cal->offset[1], cal->offset[2]};
  // Re-binning merges cells, so move only for a shift worth a good part of a cell.
  if (norm(offset - centre_) <= 0.05 * cal->field_ut) return;
  centre_ = offset;
  occupied_ = rebin_cells(bins_, [this](auto v) { return bin_of(v); });
}

double MagCalibrationCollector::coverage() const {
  double fraction = 0;
  for (int i = 0; i < kBins; ++i) {
    if (bins_[static_cast<std::size_t>(i)].count > 0) fraction += cell_fraction(band_of_bin(i));
  }
  return fraction;
}

std::optional<IronCalibration> MagCalibrationCollector::fit(std::optional<double> field_ut,
                                                            const IronFitSettings& settings) const {
  std::vector<Vec3> means;
  means.reserve(kBins);
  for (const Bin& b : bins_) {
    if (b.count > 0) means.push_back(b.mean);
  }
  if (auto cal = fit_ellipsoid(means, field_ut, settings)) return cal;
  auto cal = fit_sphere(means, settings);
  if (!cal) cal = fit_sphere_trimmed(means, settings);
  if (cal && field_ut) {
    // Keep the requested magnitude: a sphere fit's scale is its radius.
    const double s = *field_ut / cal->field_ut;
    for (std::size_t i : {0u, 4u, 8u}) cal->soft[i] = s;
    cal->residual_ut *= s;
    cal->field_ut = *field_ut;
  }
  return cal;
}

int HorizontalCalibrationCollector::bin_of(HorizontalField h) const {
  const double angle = coarse_atan2(h.y - centre_.y, h.x - centre_.x) + kPi;  // [0, 2π]
  return std::clamp(static_cast<int>(angle / (2 * kPi) * kBins), 0, kBins - 1);
}

void HorizontalCalibrationCollector::add(HorizontalField h) {
  if (!std::isfinite(h.x) || !std::isfinite(h.y)) {
    throw std::invalid_argument("horizontal calibration: sample " + std::to_string(samples_) +
                                " is not finite: " + describe(h.x, h.y));
  }
  lo_ = samples_ == 0 ? h : HorizontalField{std::min(lo_.x, h.x), std::min(lo_.y, h.y)};
  hi_ = samples_ == 0 ? h : HorizontalField{std::max(hi_.x, h.x), std::max(hi_.y, h.y)};
  ++samples_;
  Bin& bin = bins_[static_cast<std::size_t>(bin_of(h))];
  const bool fresh = bin.count == 0;
  accumulate(bin.mean, bin.count, h, 1);
  if (!fresh) return;
  ++occupied_;
  const bool outside =
      centre_.x < lo_.x || centre_.x > hi_.x || centre_.y < lo_.y || centre_.y > hi_.y;
  if (outside && std::hypot(hi_.x - lo_.x, hi_.y - lo_.y) >= kMinSpanToMoveInside) {
    // The centre is outside every sample's box, hence outside the ellipse: the middle of an
    // arc's box is inside it.
    rebin({(lo_.x + hi_.x) / 2, (lo_.y + hi_.y) / 2});
  } else if (occupied_ >= kMinCellsToRecentre) {
    recentre();
  }
}

void HorizontalCalibrationCollector::recentre() {
  const auto cal = fit();
  if (!cal) return;
  const HorizontalField centre{-cal->x0 / cal->x_scale, -cal->y0 / cal->y_scale};
  double radius = 0;
  for (const Bin& b : bins_) {
    if (b.count > 0) radius += std::hypot(b.mean.x - centre.x, b.mean.y - centre.y);
  }
  radius /= occupied_;
  // Re-binning merges cells, so move only for a shift worth a good part of a cell.
  if (std::hypot(centre.x - centre_.x, centre.y - centre_.y) > 0.05 * radius) rebin(centre);
}

void HorizontalCalibrationCollector::rebin(HorizontalField centre) {
  centre_ = centre;
  occupied_ = rebin_cells(bins_, [this](auto v) { return bin_of(v); });
}

std::optional<HorizontalCalibration> HorizontalCalibrationCollector::fit(
    double min_coverage_deg) const {
  std::vector<HorizontalField> means;
  means.reserve(kBins);
  for (const Bin& b : bins_) {
    if (b.count > 0) means.push_back(b.mean);
  }
  return fit_horizontal(means, min_coverage_deg);
}

}  // namespace traverse::engine
