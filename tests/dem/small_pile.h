// A small cylinder lift of maize spheres on aluminium (the S-Al test, 40 mm tube), for the tests
// that compare whole runs bit for bit: settling and the start of the lift, where contacts slide,
// roll and part.
#pragma once

#include "dem/body/particle_template.h"
#include "dem/scenarios/repose_test.h"
#include "dem/verify/single_body.h"

namespace demcal::dem::test_piles {

inline ReposeTestDef small_sphere_pile(int threads, int count, std::uint64_t seed, double max_time_s,
                                       double settle_max_s) {
  InteractionDef pp;
  pp.set("damping.restitution", 0.37);
  pp.set("tangential.mu_s", 0.2);
  pp.set("rolling.mu_r", 0.13);
  ReposeTestDef def;
  def.world = verify::test_world({3.8e6, 0.4, 1180}, pp, {}, 0.2, Vec3(0, 0, -9.81));
  def.world.materials[1].rigid = false;
  def.world.materials[1].shear_modulus = 2.5e10;
  def.world.threads = threads;
  def.container_material = def.plate_material = 1;
  PopulationEntry pe;
  pe.count = count;
  pe.shape = sphere_template(0.007);
  pe.volume_std_fraction = 0.19;
  def.population = {pe};
  def.tube_inner_diameter = 0.04;
  def.tube_height = 0.2;
  def.max_time_s = max_time_s;
  def.settle_max_s = settle_max_s;
  def.seed = seed;
  return def;
}

/// The same pile of three-sphere clumps instead (each body rotates and gathers the pairs and walls
/// of all its sub-spheres).
inline void use_clumps(ReposeTestDef& def, int count, double max_time_s) {
  SphereSet s;
  s.centres = {Vec3(0, 0, 0), Vec3(0.004, 0.001, 0), Vec3(0.001, 0.003, 0.001)};
  s.radii = {0.003, 0.0025, 0.002};
  def.population[0].count = count;
  def.population[0].shape = clump_template(s, 20.0);
  def.max_time_s = max_time_s;
}

}  // namespace demcal::dem::test_piles
