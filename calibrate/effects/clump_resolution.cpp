// Clump resolution: the number of sub-spheres of one multi-sphere seed shape (dem/shapes/seed_shapes.h),
// one effect per such shape of the data set (its `shapes` entry, whose template builder is
// horse_tooth or spherical_cone) that some measured pile holds (`clump_spheres:<shape>`). The templates keep the seeds'
// measured dimensions whatever the count — the horse-tooth's spheres have radius T/2 and centres
// inside the trapezoid, the spherical cone's end spheres are its hemispheres — so the count
// changes the surface between them: few spheres leave deep grooves (a bumpy seed that
// interlocks and resists rolling), many make the analytic solid's smooth flanks.
//
// Ranges: horse-tooth 8–22 (the paper's 11), spherical cone 2–9 (the paper's 3; 2 is the two
// hemispheres alone). Over them the union's bounding box (principal frame) stays within 1 % of
// the solid's, H × W2 × T and H × D2 × D2 (measured: ≤ 0.1 % for the horse-tooth, exact for the
// cone; tests/calibrate/effects_test.cpp), while the union's volume goes from −12 % to −3 % of the
// horse-tooth solid (−8 % at 11) and from −9 % to +1 % of the cone. Below 8 the tooth loses more
// than an eighth of its volume (−21 % at 6): a lighter seed rather than a bumpier one. The top
// ends double and triple the paper's counts, and with them the pairs a step computes. The
// parameter is continuous for the closing loop; a job takes the nearest whole count.
#include <algorithm>
#include <cmath>

#include "calibrate/data/measured.h"
#include "calibrate/effects/effect.h"
#include "calibrate/io/simulate_job.h"

namespace demcal::calib {

namespace {

/// Whether some measured experiment of the data set has seeds of `shape` (an effect on a shape
/// that no pile holds would have no signature).
bool in_some_pile(const nlohmann::json& data, const std::string& shape) {
  if (!data.contains("measured") || !data["measured"].is_array()) return false;
  for (const nlohmann::json& m : data["measured"]) {
    if (m.is_object() && m.contains("composition") && m["composition"].is_object() && m["composition"].contains(shape)) {
      return true;
    }
  }
  return false;
}

}  // namespace

std::vector<Effect> clump_resolution_effects(const EffectContext& context) {
  struct Range {
    const char* builder;
    int paper, lo, hi;  ///< sub-sphere counts
  };
  constexpr Range kRanges[] = {{"horse_tooth", 11, 8, 22}, {"spherical_cone", 3, 2, 9}};
  std::vector<Effect> out;
  if (!context.data.contains("shapes") || !context.data["shapes"].is_object()) return out;
  for (const Species& sp : data_species(context.data)) {
    const Range* r = nullptr;
    for (const Range& k : kRanges) r = sp.builder == k.builder ? &k : r;
    if (!r || !context.data["shapes"].contains(sp.shape) || !in_some_pile(context.data, sp.shape)) continue;
    const std::string shape = sp.shape, builder = sp.builder;
    Effect e;
    e.name = "clump_spheres:" + shape;
    e.description = "sub-spheres of the " + shape + " template (surface smoothness at the measured dimensions)";
    e.parameter = "n_spheres_" + shape;
    e.unit = "";
    e.off = context.data["shapes"][shape].value("sub_spheres_in_paper_model", r->paper);
    e.lo = std::min<double>(r->lo, e.off);
    e.hi = std::max<double>(r->hi, e.off);
    e.step = 4;
    e.verification = "clump";  // multi-sphere mass properties, rotation, rest and tipping
    const std::string code = sp.code;
    e.apply = [code](io::SimulateJob& job, double n) {
      for (io::SpeciesSpec& s : job.species) {
        if (s.name == code) s.shape.n_spheres = static_cast<int>(std::lround(n));
      }
    };
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace demcal::calib
