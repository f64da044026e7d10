#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/compass.hpp"
#include "engine/mag_calibration.hpp"
#include "tests/data_dir.hpp"

namespace traverse::engine {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// ---- 4-parameter horizontal calibration -------------------------------------------------------

// A turn on the spot seen through an axis-aligned ellipse of semi-axes (ax, ay) centred on
// (cx, cy): the true levelled field at azimuth ψ is H·(cosψ, −sinψ).
std::vector<HorizontalField> turn(double from_deg, double to_deg, double step_deg, double noise,
                                  unsigned seed = 1) {
  std::mt19937 rng(seed);
  // A normal distribution needs σ > 0 (libstdc++ asserts it): none at all when noise is 0.
  std::normal_distribution<double> n(0, noise > 0 ? noise : 1);
  auto e = [&] { return noise > 0 ? n(rng) : 0.0; };
  std::vector<HorizontalField> out;
  for (double a = from_deg; a < to_deg; a += step_deg) {
    out.push_back({5 + 22 * std::cos(a * kDeg) + e(), -3 - 18 * std::sin(a * kDeg) + e()});
  }
  return out;
}

TEST(HorizontalCalibration, RecoversScalesAndOffsetsExactly) {
  // Semi-axes 22 and 18 → mean radius 20: x_scale = 20/22 = 0.9090909, y_scale = 20/18 =
  // 1.1111111; offsets x0 = −0.9090909·5 = −4.5454545, y0 = −1.1111111·(−3) = 3.3333333.
  const auto samples = turn(0, 360, 5, 0);
  const auto cal = fit_horizontal(samples);
  ASSERT_TRUE(cal);
  EXPECT_NEAR(0.9090909, cal->x_scale, 1e-6);
  EXPECT_NEAR(1.1111111, cal->y_scale, 1e-6);
  EXPECT_NEAR(-4.5454545, cal->x0, 1e-6);
  EXPECT_NEAR(3.3333333, cal->y0, 1e-6);
  const HorizontalField east = cal->apply({5, -3 - 18});  // ψ = 90°
  EXPECT_NEAR(0, east.x, 1e-9);
  EXPECT_NEAR(-20, east.y, 1e-9);
}

TEST(HorizontalCalibration, NoisyTurnGivesAzimuthsWithinHalfADegree) {
  const auto samples = turn(0, 360, 1, 0.2);
  const auto cal = fit_horizontal(samples);
  ASSERT_TRUE(cal);
  EXPECT_NEAR(0.9090909, cal->x_scale, 0.005);
  EXPECT_NEAR(1.1111111, cal->y_scale, 0.005);
  EXPECT_NEAR(-4.5454545, cal->x0, 0.05);
  EXPECT_NEAR(3.3333333, cal->y0, 0.05);
  for (double a = 0; a < 360; a += 7) {
    const HorizontalField raw{5 + 22 * std::cos(a * kDeg), -3 - 18 * std::sin(a * kDeg)};
    const double error = std::remainder(magnetic_azimuth(cal->apply(raw)) - a * kDeg, 2 * kPi);
    EXPECT_LT(std::abs(error), 0.5 * kDeg) << a;
    // Uncalibrated, the same point is off by degrees (here more than 5° somewhere).
  }
  double worst_raw = 0;
  for (double a = 0; a < 360; a += 7) {
    const HorizontalField raw{5 + 22 * std::cos(a * kDeg), -3 - 18 * std::sin(a * kDeg)};
    worst_raw =
        std::max(worst_raw, std::abs(std::remainder(magnetic_azimuth(raw) - a * kDeg, 2 * kPi)));
  }
  EXPECT_GT(worst_raw, 5 * kDeg);
}

TEST(HorizontalCalibration, RefusesTooLittleOfATurn) {
  EXPECT_FALSE(fit_horizontal(turn(0, 180, 2, 0.1)));
  const auto three_quarters = turn(0, 300, 2, 0.1);  // 298° covered
  EXPECT_TRUE(fit_horizontal(three_quarters, 270));
  EXPECT_FALSE(fit_horizontal(three_quarters, 330));
  EXPECT_FALSE(fit_horizontal(turn(0, 360, 60, 0)));  // 6 samples: too few for 4 + 1 unknowns
}

TEST(HorizontalCalibration, RefusesACloudOfNoise) {
  // Standing still: the samples surround their own mean, but lie on no ellipse.
  std::mt19937 rng(2);
  std::normal_distribution<double> n(0, 1);
  std::vector<HorizontalField> cloud;
  for (int i = 0; i < 500; ++i) cloud.push_back({15 + n(rng), -8 + n(rng)});
  EXPECT_GT(angular_coverage_deg(cloud, {15, -8}), 350);
  EXPECT_FALSE(fit_horizontal(cloud));
}

TEST(HorizontalCalibration, AngularCoverageHandComputed) {
  // Directions 0°, 90°, 180° about the origin: widest gap 180° (180° → 360°) → 180° covered.
  const std::vector<HorizontalField> s{{1, 0}, {0, 1}, {-1, 0}};
  EXPECT_NEAR(180, angular_coverage_deg(s, {0, 0}), 1e-12);
  // About (0, 0.5) they are at −26.57°, 90°, −153.43° (atan 0.5 = 26.57°): gaps 116.57°,
  // 116.57° and 180° − 2·26.57° = 126.87°, so 360° − 126.87° = 233.13° covered.
  EXPECT_NEAR(180 + 2 * std::atan(0.5) / kDeg, angular_coverage_deg(s, {0, 0.5}), 1e-9);
  EXPECT_NEAR(233.1301, angular_coverage_deg(s, {0, 0.5}), 1e-4);
}

TEST(HorizontalCalibration, NonFiniteSampleIsNamed) {
  auto samples = turn(0, 360, 10, 0);
  samples[7].y = NAN;
  try {
    fit_horizontal(samples);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 7"), std::string::npos) << e.what();
  }
}

// ---- 3-D hard and soft iron -------------------------------------------------------------------

const Eigen::Vector3d kHardIron(12, -7, 20);

Eigen::Matrix3d distortion() {
  Eigen::Matrix3d d;
  d << 1.08, 0.04, -0.03, 0.04, 0.95, 0.02, -0.03, 0.02, 1.01;
  return d;
}

// Field of magnitude F over directions on the part of the sphere with z ≥ cos(cap)·F, through
// the distortion and the hard iron, with isotropic noise.
std::vector<Vec3> orientations(std::size_t count, double noise, double cap_deg = 180,
                               const Eigen::Matrix3d& d = distortion(),
                               const Eigen::Vector3d& offset = kHardIron, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::vector<Vec3> out;
  while (out.size() < count) {
    Eigen::Vector3d u(n(rng), n(rng), n(rng));
    u.normalize();
    if (u.z() < std::cos(cap_deg * kDeg)) continue;
    const Eigen::Vector3d raw = d * (48.0 * u) + offset;
    out.push_back({raw.x() + noise * n(rng), raw.y() + noise * n(rng), raw.z() + noise * n(rng)});
  }
  return out;
}

Eigen::Matrix3d soft_of(const IronCalibration& c) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(c.soft.data());
}

TEST(EllipsoidFit, RecoversHardAndSoftIron) {
  const auto samples = orientations(1000, 0.2);
  const auto cal = fit_ellipsoid(samples, 48.0);
  ASSERT_TRUE(cal);
  EXPECT_EQ(IronModel::ellipsoid, cal->model);
  EXPECT_NEAR(12, cal->offset[0], 0.1);
  EXPECT_NEAR(-7, cal->offset[1], 0.1);
  EXPECT_NEAR(20, cal->offset[2], 0.1);
  // With the true magnitude given, the symmetric correction is the inverse distortion.
  const Eigen::Matrix3d expected = distortion().inverse();
  EXPECT_LT((soft_of(*cal) - expected).cwiseAbs().maxCoeff(), 0.005) << soft_of(*cal);
  EXPECT_LT((soft_of(*cal) - soft_of(*cal).transpose()).norm(), 1e-12);
  EXPECT_GT(cal->residual_ut, 0.1);  // the 0.2 µT noise shows …
  EXPECT_LT(cal->residual_ut, 0.4);  // … and nothing more
  for (const Vec3& s : samples) EXPECT_NEAR(48, norm(cal->apply(s)), 1.2);
}

TEST(EllipsoidFit, KeepsTheVolumeWhenNoMagnitudeIsGiven) {
  // Semi-axes are 48·eig(D); their geometric mean is 48·∛det D = 48·∛1.033309 = 48.5271.
  // The correction is then (F/48)·D⁻¹, so det(soft)·(48/F)³·det D = 1.
  const auto cal = fit_ellipsoid(orientations(1000, 0.05));
  ASSERT_TRUE(cal);
  EXPECT_NEAR(48.5271, cal->field_ut, 0.02);
  EXPECT_NEAR(
      1.0,
      soft_of(*cal).determinant() * std::pow(48.0 / cal->field_ut, 3) * distortion().determinant(),
      1e-3);
}

TEST(EllipsoidFit, RefusesPlanesAndClusters) {
  // Turning about one axis only: every sample in one plane through the centre.
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.2);
  std::vector<Vec3> plane, cluster;
  for (int i = 0; i < 500; ++i) {
    const double a = i * 2 * kPi / 500;
    plane.push_back({12 + 48 * std::cos(a) + n(rng), -7 + 48 * std::sin(a) + n(rng), 20 + n(rng)});
    cluster.push_back({30 + 2 * n(rng), 10 + 2 * n(rng), -25 + 2 * n(rng)});
  }
  EXPECT_FALSE(fit_ellipsoid(plane));
  EXPECT_FALSE(fit_sphere(plane));
  EXPECT_FALSE(fit_ellipsoid(cluster));
  EXPECT_FALSE(fit_sphere(cluster));
  // A plane with a ±5° wobble is still not enough for either.
  std::vector<Vec3> wobble;
  for (int i = 0; i < 500; ++i) {
    const double a = i * 2 * kPi / 500, tilt = 5 * kDeg * std::sin(7 * a);
    wobble.push_back({12 + 48 * std::cos(tilt) * std::cos(a) + n(rng),
                      -7 + 48 * std::cos(tilt) * std::sin(a) + n(rng),
                      20 + 48 * std::sin(tilt) + n(rng)});
  }
  EXPECT_FALSE(fit_ellipsoid(wobble));
  EXPECT_FALSE(fit_sphere(wobble));
  EXPECT_FALSE(fit_ellipsoid(orientations(9, 0)));  // fewer samples than unknowns
}

TEST(EllipsoidFit, CapOfSeventyDegreesFallsBackToSphere) {
  // Direction variance along the cap's axis: (1 − cos70°)²/12 = 0.036, between the sphere's
  // 0.015 and the ellipsoid's 0.05.
  const auto samples = orientations(800, 0.2, 70, Eigen::Matrix3d::Identity());
  EXPECT_FALSE(fit_ellipsoid(samples));
  const auto cal = fit_sphere(samples);
  ASSERT_TRUE(cal);
  EXPECT_EQ(IronModel::sphere, cal->model);
  EXPECT_NEAR(12, cal->offset[0], 0.5);
  EXPECT_NEAR(-7, cal->offset[1], 0.5);
  EXPECT_NEAR(20, cal->offset[2], 0.5);
  EXPECT_NEAR(48, cal->field_ut, 0.5);
  EXPECT_EQ(1.0, cal->soft[0]);
  EXPECT_EQ(0.0, cal->soft[1]);
}

TEST(EllipsoidFit, NonFiniteSampleIsNamed) {
  auto samples = orientations(100, 0);
  samples[42].z = INFINITY;
  try {
    fit_ellipsoid(samples);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 42"), std::string::npos) << e.what();
  }
  EXPECT_THROW(fit_sphere(samples), std::invalid_argument);
  EXPECT_THROW(fit_ellipsoid(orientations(100, 0), -3.0), std::invalid_argument);
}

// ---- Collectors -------------------------------------------------------------------------------

TEST(MagCalibrationCollector, LongWalkInOneDirectionDoesNotSwampTheFit) {
  const auto spread = orientations(1000, 0.2);
  MagCalibrationCollector reference;
  for (const Vec3& s : spread) reference.add(s);

  MagCalibrationCollector c;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 0.3);
  // A field 3 µT off the ellipsoid (a disturbance) in one cell, a million times.
  const Eigen::Vector3d heading = distortion() * Eigen::Vector3d(51, 0, 0) + kHardIron;
  for (int i = 0; i < 1'000'000; ++i) {
    c.add({heading.x() + n(rng), heading.y() + n(rng), heading.z() + n(rng)});
  }
  EXPECT_LE(c.occupied_bins(), 2);
  EXPECT_LT(c.coverage(), 0.02);
  EXPECT_FALSE(c.fit());
  for (const Vec3& s : spread) c.add(s);

  EXPECT_EQ(1'001'000u, c.samples());
  EXPECT_LE(c.occupied_bins(), MagCalibrationCollector::kBins);
  EXPECT_GT(c.coverage(), 0.95);
  const auto cal = c.fit(48.0);
  const auto ref = reference.fit(48.0);
  ASSERT_TRUE(cal);
  ASSERT_TRUE(ref);
  EXPECT_EQ(IronModel::ellipsoid, cal->model);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(ref->offset[i], cal->offset[i], 0.15) << i;
    EXPECT_NEAR(kHardIron(static_cast<int>(i)), cal->offset[i], 0.3) << i;
  }
  EXPECT_LT((soft_of(*cal) - distortion().inverse()).cwiseAbs().maxCoeff(), 0.02);
}

TEST(MagCalibrationCollector, CellsFromBeforeTheOffsetChangedAreSetAside) {
  // Android's calibrated field shifts in its first seconds (IPIN 2023 trial 23: by 24 µT):
  // a few seconds of a gesture with one offset, then a wider one with another. The cells only
  // the first part filled lie off the sphere the others agree on.
  const Eigen::Vector3d before(-7, 19, -5), after(1, -4, 2);
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(110 * kDeg, Eigen::Vector3d::UnitY()).matrix();
  MagCalibrationCollector c;
  for (const Vec3& s : orientations(400, 0.2, 40, tilted, before, 3)) c.add(s);
  for (const Vec3& s : orientations(3000, 0.2, 75, Eigen::Matrix3d::Identity(), after, 4)) c.add(s);
  const auto cal = c.fit();
  ASSERT_TRUE(cal);
  EXPECT_EQ(IronModel::sphere, cal->model);  // a 75° cap: too little for the soft iron
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(after(static_cast<int>(i)), cal->offset[i], 1.5) << i;
  EXPECT_NEAR(48, cal->field_ut, 1.5);
  // The later gesture alone, for comparison, and the earlier one never wins.
  MagCalibrationCollector later;
  for (const Vec3& s : orientations(3000, 0.2, 75, Eigen::Matrix3d::Identity(), after, 4))
    later.add(s);
  ASSERT_TRUE(later.fit());
  EXPECT_LT(std::abs(later.fit()->offset[1] - cal->offset[1]), 1.5);
}

TEST(MagCalibrationCollector, RecentresOnALargeHardIron) {
  // |offset| = 78 µT > 48 µT: the origin is outside the ellipsoid, so each direction about the
  // origin crosses it twice until the first fit moves the centre inside.
  const Eigen::Vector3d offset(60, -40, 30);
  const auto samples = orientations(3000, 0.2, 180, distortion(), offset, 5);
  MagCalibrationCollector c;
  for (const Vec3& s : samples) c.add(s);
  const auto cal = c.fit(48.0);
  ASSERT_TRUE(cal);
  EXPECT_NEAR(60, cal->offset[0], 0.3);
  EXPECT_NEAR(-40, cal->offset[1], 0.3);
  EXPECT_NEAR(30, cal->offset[2], 0.3);
  EXPECT_LT(cal->residual_ut, 0.6);
  EXPECT_NEAR(60, c.centre().x, 3);  // directions are now taken about the fitted centre
  EXPECT_NEAR(-40, c.centre().y, 3);
  EXPECT_NEAR(30, c.centre().z, 3);
}

TEST(MagCalibrationCollector, CoverageIsASolidAngleFraction) {
  MagCalibrationCollector c;
  EXPECT_EQ(0, c.coverage());
  // The north polar band (75°–90°) has 3 cells: each (1 − sin75°)/2/3 = 0.0056 of the sphere.
  c.add({0, 0, 50});
  EXPECT_NEAR((1 - std::sin(75 * kDeg)) / 6, c.coverage(), 1e-12);
  // The whole sphere, densely: every cell.
  for (const Vec3& s :
       orientations(20000, 0, 180, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())) {
    c.add(s);
  }
  EXPECT_EQ(MagCalibrationCollector::kBins, c.occupied_bins());
  EXPECT_NEAR(1.0, c.coverage(), 1e-12);
  EXPECT_THROW(c.add({NAN, 0, 0}), std::invalid_argument);
}

TEST(HorizontalCalibrationCollector, TurnAfterALongStraightWalk) {
  HorizontalCalibrationCollector c;
  for (int i = 0; i < 100'000; ++i) c.add({5 + 22 * std::cos(0.3), -3 - 18 * std::sin(0.3)});
  EXPECT_EQ(1, c.occupied_bins());
  EXPECT_FALSE(c.fit());
  for (const HorizontalField& h : turn(0, 360, 1, 0.2)) c.add(h);
  // Re-centring part-way merges sectors filled before; a second turn fills every one.
  EXPECT_GE(c.occupied_bins(), 20);
  for (const HorizontalField& h : turn(0, 360, 1, 0.2, 9)) c.add(h);
  EXPECT_EQ(36, c.occupied_bins());
  EXPECT_NEAR(1.0, c.coverage(), 1e-12);
  EXPECT_NEAR(5, c.centre().x, 0.1);  // directions now taken about the ellipse's centre
  EXPECT_NEAR(-3, c.centre().y, 0.1);
  const auto cal = c.fit();
  ASSERT_TRUE(cal);
  EXPECT_NEAR(0.9090909, cal->x_scale, 0.01);
  EXPECT_NEAR(1.1111111, cal->y_scale, 0.01);
  EXPECT_NEAR(-4.5454545, cal->x0, 0.1);
  EXPECT_NEAR(3.3333333, cal->y0, 0.1);
  EXPECT_THROW(c.add({0, NAN}), std::invalid_argument);
}

// The IPIN 2023 recordings start with 20–40 s of arbitrary phone motion (a calibration gesture).
// Android reports a magnetometer already corrected for hard iron, and the museum's machinery
// bends the field indoors, so an accepted fit must find a small offset and a field of plausible
// size, and most recordings must yield one.
TEST(MagCalibrationCollector, CalibrationGestureOfRealRecordings) {
  const auto data = testing::shared_data_dir();
  if (!data || !std::filesystem::is_directory(*data / "ipin2023-t3")) {
    GTEST_SKIP() << "no ipin2023-t3 recordings under ../shared/data or $TRAVERSE_DATA";
  }
  int files = 0, fitted = 0;
  for (const auto& entry : std::filesystem::directory_iterator(*data / "ipin2023-t3")) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("IPIN2023_T3_", 0) != 0 || entry.path().extension() != ".txt") continue;
    ++files;
    std::ifstream in(entry.path());
    MagCalibrationCollector c;
    std::string line;
    while (std::getline(in, line)) {
      double t = 0, sensor_t = 0, x = 0, y = 0, z = 0;
      if (line.rfind("MAGN;", 0) != 0) continue;
      ASSERT_EQ(5, std::sscanf(line.c_str(), "MAGN;%lf;%lf;%lf;%lf;%lf", &t, &sensor_t, &x, &y, &z))
          << name << ": " << line;
      if (t < 40) c.add({x, y, z});
    }
    const auto cal = c.fit();
    if (!cal) continue;
    ++fitted;
    EXPECT_LT(norm({cal->offset[0], cal->offset[1], cal->offset[2]}), 5.0) << name;
    EXPECT_GT(cal->field_ut, 15.0) << name;
    EXPECT_LT(cal->field_ut, 65.0) << name;
    EXPECT_LE(cal->residual_ut, 0.06 * cal->field_ut) << name;
  }
  ASSERT_GT(files, 0);
  EXPECT_GE(2 * fitted, files) << fitted << " of " << files << " recordings calibrated";
}

TEST(HorizontalCalibrationCollector, HardIronLargerThanTheHorizontalField) {
  // Centre (30, −25), semi-axes 22 and 18: the origin is outside the ellipse. Standing still
  // first (a cloud of noise, which must not move the centre onto itself), then two turns.
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 0.3);
  HorizontalCalibrationCollector c;
  for (int i = 0; i < 5000; ++i) c.add({30 + 22 + n(rng), -25 + n(rng)});
  EXPECT_EQ(0, c.centre().x);
  for (int k = 0; k < 2; ++k) {
    for (double a = 0; a < 360; a += 1) {
      c.add({30 + 22 * std::cos(a * kDeg) + n(rng), -25 - 18 * std::sin(a * kDeg) + n(rng)});
    }
  }
  EXPECT_NEAR(30, c.centre().x, 0.5);
  EXPECT_NEAR(-25, c.centre().y, 0.5);
  const auto cal = c.fit();
  ASSERT_TRUE(cal);
  // Mean radius 20: x_scale = 20/22, y_scale = 20/18, x0 = −30·20/22 = −27.2727,
  // y0 = 25·20/18 = 27.7778.
  EXPECT_NEAR(0.9090909, cal->x_scale, 0.01);
  EXPECT_NEAR(1.1111111, cal->y_scale, 0.01);
  EXPECT_NEAR(-27.2727, cal->x0, 0.3);
  EXPECT_NEAR(27.7778, cal->y0, 0.3);
}

}  // namespace
}  // namespace traverse::engine
