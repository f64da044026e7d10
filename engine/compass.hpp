#pragma once
// The magnetic compass of the seed (§3): tilt compensation (Eq. 1), magnetic azimuth (Eq. 2)
// and the azimuth error caused by attitude errors (Eq. 4).
//
// Convention (body frame x forward, y right, z down; see body_frame.hpp): the levelled field is
// h = Ry(ϕ)·Rx(θ)·b, whose first two rows are exactly Eq. 1. In a frame whose x axis points to
// magnetic north the Earth's field is H·(1, 0, tanδ) (Eq. 3 with α = 0), so a unit at azimuth α
// measures, once levelled, H·(cosα, −sinα, tanδ): hence α = atan2(−Hy, Hx) (Eq. 2).
#include "engine/body_frame.hpp"
#include "engine/vec3.hpp"

namespace traverse::engine {

struct HorizontalField {  // the levelled field's horizontal components, µT
  double x = 0, y = 0;
};

// The whole levelled field: x, y are Eq. 1; z is the vertical (down) component.
Vec3 level(Vec3 b_body, Attitude a);
Vec3 level(Vec3 b_body, const AttitudeTrig& t);

// Eq. 1: Hx = bx·cosϕ + by·sinθ·sinϕ + bz·cosθ·sinϕ, Hy = by·cosθ − bz·sinθ.
HorizontalField tilt_compensate(Vec3 b_body, Attitude a);
inline HorizontalField horizontal_of(Vec3 levelled) {
  return {levelled.x, levelled.y};
}

// Eq. 2: α = arctan(−Hy / Hx), quadrant resolved, rad in [0, 2π), clockwise from magnetic north.
double magnetic_azimuth(HorizontalField h);

// The dip δ (inclination, positive downwards) seen by the sensor, rad: atan(Hz / |H|).
double magnetic_dip(Vec3 b_body, Attitude a);
double dip_of(Vec3 levelled);

// Eq. 4, the first-order azimuth error (rad) when the attitude used for tilt compensation is
// wrong by d_roll = Δθ and d_pitch = Δϕ (estimate minus truth, rad), at azimuth α and dip δ:
//   Δα = Δθ·(sinϕ + cosϕ·tanδ·cosα) − Δϕ·tanδ·sinα.
// At the nominal level attitude (ϕ = 0) this is Eq. 4 except for the sign of the roll term: the
// seed prints −Δθ·tanδ·cosα, but differentiating its own Eq. 1 and Eq. 2 gives +Δθ·tanδ·cosα
// (checked by finite differences in the tests). The sinϕ term is the part of a roll error that is
// a rotation about the vertical when the unit is pitched; Eq. 4 assumes ϕ ≈ 0.
double azimuth_error(double d_roll, double d_pitch, double azimuth, double dip, double pitch = 0);

// 1-σ azimuth error (rad) from independent 1-σ roll and pitch errors, by propagating Eq. 4.
double azimuth_sigma(double sigma_roll, double sigma_pitch, double azimuth, double dip,
                     double pitch = 0);

}  // namespace traverse::engine
