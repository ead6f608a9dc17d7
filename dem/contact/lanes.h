// The contact law on four contacts at once: the world's commonest contact (Hertz, EDEM damping,
// Mindlin, cdt or no rolling resistance, no cohesion) between two sub-spheres or between a
// sub-sphere and a wall, with its geometry, written over lanes of four doubles.
//
// Guarantee: bit for bit what World::pair_forces and World::wall_forces compute one contact at a
// time with the table's kernels (model.h): every lane runs the same operations in the same order
// as the scalar code (Eigen's dot products are (x + y) + z, branches become selections between
// values computed both ways), and no build fuses a multiply and an add. The tests Lanes.*
// (tests/dem/lanes_test.cpp) compare whole runs with and without the lanes.
//
// Two builds of the same kernels (lanes_kernel.inc): one for the baseline x86-64 instruction set
// (a lane of four is two SSE2 registers) and one for AVX2 (one register), chosen at run time
// by what the processor supports. This header holds no Eigen type, so that no inline function
// compiled for AVX2 can be merged into the baseline program.
#pragma once

namespace demcal::dem::lanes {

/// Contacts computed together (eight, two groups of four interleaved, ran 1.5-1.9 times slower
/// on AVX2: its 16 registers spill; docs/BENCHMARKS.md §14).
inline constexpr int kWidth = 4;

/// The law's constants of one species pair (ContactConstants' slots, in plain form).
struct LawConstants {
  double E_star = 0;  ///< Hertz: effective Young's modulus (unit: Pa)
  double beta = 0;    ///< EDEM damping β (unit: dimensionless)
  double G_star = 0;  ///< Mindlin: effective shear modulus (unit: Pa)
  double mu_s = 0;    ///< sliding friction (unit: dimensionless)
  double mu_r = 0;    ///< cdt rolling friction, used only where `rolling` (unit: dimensionless)
  double rolling = 0; ///< 1: cdt on, 0: no rolling resistance
};

/// The world's arrays the kernel reads and writes, as plain doubles and ints: a Vec3 is three
/// doubles, a pair (i, j) two ints, a history its tangential elongation δ_t, three doubles
/// (HistoryStore's; the rows the lanes serve keep no spring torque), a pair result nine (force
/// on i, torque on i, torque on j), the pair constants two (R*, m*). Indices are storage slots.
struct Arrays {
  const double* sub_x = nullptr;
  const double* sub_r = nullptr;
  const int* sub_body = nullptr;
  const double* x = nullptr;
  const double* v = nullptr;
  const double* w = nullptr;
  const char* single_sphere = nullptr;
  const double* inv_I_min = nullptr;
  const int* species = nullptr;
  const int* pair_ij = nullptr;
  const double* pair_star = nullptr;
  double* hist = nullptr;
  double* result = nullptr;
  double* f = nullptr;    ///< when set, the pairs' results go onto the bodies' forces (three per body) ...
  double* tau = nullptr;  ///< ... and torques, pair after pair, instead of into `result`
  /// With f: per pair, bit 0 / bit 1: its i / j side goes to the result slot (whole) instead
  /// of onto that body (a team's pair whose body an earlier share adds onto: World::index_body_pairs).
  const char* slot_side = nullptr;
  const LawConstants* law = nullptr;  ///< n_species² entries
  int n_species = 0;
  // Walls (the wall kernel only).
  const double* m = nullptr;              ///< body masses
  const double* wall_velocity = nullptr;  ///< three per wall
  const LawConstants* wall_law = nullptr; ///< n_species × n_walls entries
  double* wall_hist = nullptr;            ///< δ_t, three per sub-sphere and wall
  int n_walls = 0;
  int lever = 0;  ///< LeverArm as int: 0 centre of mass, 1 sub-sphere radius, 2 effective radius
  /// Every body is one sphere at its centre of mass: sub-sphere slot = body slot, and the
  /// sub-sphere's position is the body's to the bit.
  bool spheres = false;
  /// Software prefetch ahead of the pair lanes (World sets it for piles larger than the caches).
  bool prefetch = false;
  double dt = 0;
};

/// A sub-sphere touching a wall: the wall's query (WallHit's normal, then its distance).
struct WallContact {
  int sub = 0, wall = 0;
  double hit[4] = {0, 0, 0, 0};
};

struct Kernels {
  /// Computes the touching pairs pairs[0..n) (every pair touching and of a species pair the
  /// lanes serve; the list has room for a multiple of kWidth, filled with its last pair again):
  /// each pair's history, and its result slot or, with Arrays::f, the additions onto its two
  /// bodies in list order (World::add_pair_result's).
  void (*pairs)(const Arrays& a, const int* pairs, int n) = nullptr;
  /// Computes the wall contacts c[0..n) (n a multiple of 4; a contact may be repeated to fill
  /// the last four): their histories, and out[6 k ...] = the force on the sub-sphere's body and
  /// its torque about the centre of mass, rolling resistance included.
  void (*walls)(const Arrays& a, const WallContact* c, double* out, int n) = nullptr;
};

/// The build for this processor: AVX2 where it has it, else the baseline one.
const Kernels& kernels();
/// The baseline build (for tests that compare the two).
const Kernels& baseline_kernels();

}  // namespace demcal::dem::lanes
