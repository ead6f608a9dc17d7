#include "calibrate/io/simulate_job.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "calibrate/io/json_reader.h"
#include "dem/contact/table.h"
#include "dem/shapes/seed_shapes.h"

namespace demcal::io {

using dem::InteractionDef;
using dem::Kind;
using dem::MaterialDef;

namespace {

constexpr double kMm = 1e-3;  // m per mm

Kind kind_at(int k) { return static_cast<Kind>(k); }
std::string model_key(Kind kind) { return std::string(dem::kind_name(kind)) + "_model"; }

std::string row_names(Kind kind) {
  std::string names;
  for (const dem::SubModelInfo* r : dem::rows(kind)) names += (names.empty() ? "" : ", ") + std::string(r->name);
  return names;
}


/// One interaction entry (or the interactions block's defaults when `defaults_only`): every
/// kind's `<kind>_model` and every parameter of the table by its job key, within its bounds.
InteractionDef parse_interaction(JsonReader& r, const InteractionDef& defaults, bool defaults_only) {
  InteractionDef d = defaults;
  for (int k = 0; k < dem::kKinds; ++k) {
    const Kind kind = kind_at(k);
    const std::string mk = model_key(kind);
    if (r.has(mk)) d[kind].model = model_index_or_throw(kind, r.string(mk), r.field(mk));
    const auto& ps = dem::kind_params(kind);
    for (size_t slot = 0; slot < ps.size(); ++slot) {
      const dem::ParamSpec& p = ps[slot];
      if (defaults_only && p.required) continue;  // given per entry
      if ((p.required && !defaults_only) || r.has(p.job_key)) {
        const double v = r.number(p.job_key);
        if (!dem::param_accepts(p, v)) throw InputError(r.field(p.job_key), dem::param_rule(p));
        d[kind].value[slot] = v;
      }
    }
  }
  return d;
}

json interaction_json(const InteractionDef& d) {
  json j = json::object();
  for (int k = 0; k < dem::kKinds; ++k) {
    const Kind kind = kind_at(k);
    if (dem::rows(kind).size() > 1) j[model_key(kind)] = d.model_name(kind);
    const auto& ps = dem::kind_params(kind);
    for (size_t slot = 0; slot < ps.size(); ++slot) j[ps[slot].job_key] = d[kind].value[slot];
  }
  return j;
}

void check_interaction(const InteractionDef& d, const std::string& field) {
  for (int k = 0; k < dem::kKinds; ++k) {
    const Kind kind = kind_at(k);
    if (d[kind].model < 0 || d[kind].model >= static_cast<int>(dem::rows(kind).size())) {
      throw InputError(field + "." + model_key(kind), "names no row of the table");
    }
    const auto& ps = dem::kind_params(kind);
    for (size_t slot = 0; slot < ps.size(); ++slot) {
      const double v = d[kind].value[slot];
      if (!dem::param_accepts(ps[slot], v)) {
        std::ostringstream rule;
        rule << dem::param_rule(ps[slot]) << " (got " << v << ")";
        throw InputError(field + "." + ps[slot].job_key, rule.str());
      }
    }
  }
}

ShapeSpec parse_shape(JsonReader r) {
  ShapeSpec spec;
  spec.type = r.string("type");
  auto mm = [&](const char* key) { return r.positive(key, r.number(key)) * kMm; };
  auto count = [&](int fallback, int lo, int hi) {
    const std::int64_t n = r.integer("n_spheres", fallback);
    if (n < lo || n > hi) {
      throw InputError(r.field("n_spheres"), "must be a whole number in [" + std::to_string(lo) + ", " +
                                                 std::to_string(hi) + "]");
    }
    return static_cast<int>(n);
  };
  if (spec.type == "sphere") {
    spec.diameter = mm("diameter_mm");
    r.finish();
    return spec;
  }
  if (spec.type == "horse_tooth") {
    dem::HorseToothDims& d = spec.horse_tooth;
    d.H = mm("H_mm");
    d.W1 = mm("W1_mm");
    d.W2 = mm("W2_mm");
    d.T = mm("T_mm");
    spec.n_spheres = count(11, 1, 64);
    r.finish();
    if (!(d.T < d.W1 && d.W1 <= d.W2 && d.T < d.H)) {
      throw InputError(r.path(), "needs T < W1 <= W2 and T < H");
    }
    return spec;
  }
  if (spec.type == "spherical_cone") {
    dem::SphericalConeDims& d = spec.spherical_cone;
    d.D1 = mm("D1_mm");
    d.D2 = mm("D2_mm");
    d.H = mm("H_mm");
    spec.n_spheres = count(3, 2, 64);
    r.finish();
    if (!(d.H > 0.5 * (d.D1 + d.D2))) throw InputError(r.field("H_mm"), "must exceed (D1 + D2) / 2");
    return spec;
  }
  if (spec.type == "clump") {
    const json& arr = r.array("spheres_mm");
    dem::SphereSet& set = spec.clump;
    for (size_t k = 0; k < arr.size(); ++k) {
      const json& e = arr[k];
      const std::string f = r.field("spheres_mm[" + std::to_string(k) + "]");
      if (!e.is_array() || e.size() != 4 || !e[0].is_number() || !e[1].is_number() || !e[2].is_number() ||
          !e[3].is_number() || !(e[3].get<double>() > 0)) {
        throw InputError(f, "must be [x, y, z, radius] in mm with radius > 0");
      }
      set.centres.emplace_back(e[0].get<double>() * kMm, e[1].get<double>() * kMm, e[2].get<double>() * kMm);
      set.radii.push_back(e[3].get<double>() * kMm);
    }
    r.finish();
    if (set.radii.empty()) throw InputError(r.field("spheres_mm"), "must list at least one sphere");
    return spec;
  }
  throw InputError(r.field("type"), "must be sphere, horse_tooth, spherical_cone or clump (got '" + spec.type + "')");
}

json shape_json(const ShapeSpec& s) {
  if (s.type == "sphere") return {{"type", "sphere"}, {"diameter_mm", s.diameter / kMm}};
  if (s.type == "horse_tooth") {
    const dem::HorseToothDims& d = s.horse_tooth;
    return {{"type", "horse_tooth"}, {"H_mm", d.H / kMm}, {"W1_mm", d.W1 / kMm}, {"W2_mm", d.W2 / kMm},
            {"T_mm", d.T / kMm}, {"n_spheres", s.n_spheres}};
  }
  if (s.type == "spherical_cone") {
    const dem::SphericalConeDims& d = s.spherical_cone;
    return {{"type", "spherical_cone"}, {"D1_mm", d.D1 / kMm}, {"D2_mm", d.D2 / kMm}, {"H_mm", d.H / kMm},
            {"n_spheres", s.n_spheres}};
  }
  json spheres = json::array();
  for (size_t k = 0; k < s.clump.radii.size(); ++k) {
    const dem::Vec3& c = s.clump.centres[k];
    spheres.push_back({c.x() / kMm, c.y() / kMm, c.z() / kMm, s.clump.radii[k] / kMm});
  }
  return {{"type", "clump"}, {"spheres_mm", spheres}};
}

}  // namespace

std::vector<dem::BodyDef> read_lammps_granular_data(const std::string& path, int species, double density) {
  std::ifstream in(path);
  if (!in) throw InputError("initial_state.lammps_data", "cannot open '" + path + "'");
  std::string line;
  bool atoms = false;
  std::vector<std::pair<long, dem::BodyDef>> rows;
  long line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto hash = line.find('#');
    const std::string body = line.substr(0, hash);
    std::istringstream ss(body);
    std::string first;
    if (!(ss >> first)) continue;
    if (!atoms) {
      atoms = first == "Atoms";
      continue;
    }
    if (!std::isdigit(static_cast<unsigned char>(first[0]))) break;  // next section
    std::istringstream row(body);
    long id;
    int type;
    double d, rho, x, y, z;
    if (!(row >> id >> type >> d >> rho >> x >> y >> z) || !(d > 0)) {
      throw InputError("initial_state.lammps_data", "line " + std::to_string(line_no) + " of '" + path + "' is not 'id type diameter density x y z' with diameter > 0");
    }
    rows.emplace_back(id, dem::sphere_body(species, 0.5 * d, density, dem::Vec3(x, y, z)));
  }
  if (rows.empty()) throw InputError("initial_state.lammps_data", "no Atoms in '" + path + "'");
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<dem::BodyDef> bodies;
  for (auto& r : rows) bodies.push_back(std::move(r.second));
  return bodies;
}

namespace {
// The defaults of the time block and the container, in the units of the job file.
constexpr double kRayleighFraction = 0.2, kStiffnessScale = 1.0, kMaxS = 10.0, kSettleMinS = 0.2,
                 kSettleMaxS = 1.0, kSettleSpeedMmS = 20.0, kRestSpeedMmS = 5.0, kRestWindowS = 0.1,
                 kSampleIntervalS = 0.01, kSkinMm = 0.0, kLiftSpeedMmS = 20.0, kFillFraction = 0.25;
}  // namespace

SimulateJob simulate_job_defaults() {
  SimulateJob job;
  dem::ReposeTestDef& def = job.def;
  def.seed = 1;
  def.world.rayleigh_fraction = kRayleighFraction;
  def.world.dt = 0.0;
  job.stiffness_scale = kStiffnessScale;
  def.max_time_s = kMaxS;
  def.settle_min_s = kSettleMinS;
  def.settle_max_s = kSettleMaxS;
  def.settle_speed = kSettleSpeedMmS * kMm;
  def.rest_speed = kRestSpeedMmS * kMm;
  def.rest_window_s = kRestWindowS;
  def.sample_interval_s = kSampleIntervalS;
  def.world.skin = kSkinMm * kMm;
  def.lift_speed = kLiftSpeedMmS * kMm;
  def.fill_fraction = kFillFraction;
  def.world.lever_arm = dem::LeverArm::kCentreOfMass;
  return job;
}

SimulateJob parse_simulate_job(const nlohmann::json& doc, const std::string& base_dir) {
  JsonReader top(doc, "");
  SimulateJob job;
  const std::string kind = top.string("kind", "simulate");
  if (kind != "simulate") throw InputError("kind", "must be 'simulate' for demcal simulate (got '" + kind + "')");
  job.name = top.string("name", "");
  job.scenario = top.string("scenario");
  if (job.scenario != "cylinder_lift" && job.scenario != "box_baffle") {
    throw InputError("scenario", "must be cylinder_lift or box_baffle (got '" + job.scenario + "')");
  }
  dem::ReposeTestDef& def = job.def;
  const std::int64_t seed = top.integer("seed", 1);
  if (seed < 0) throw InputError("seed", "must be >= 0");
  def.seed = static_cast<std::uint64_t>(seed);

  // Numerics first: the stiffness scale applies to particle materials.
  const json empty = json::object();
  const json* time_j = top.optional_value("time");
  JsonReader time(time_j ? *time_j : empty, "time");
  def.world.rayleigh_fraction = time.in_range("rayleigh_fraction", time.number("rayleigh_fraction", kRayleighFraction), 1e-4, 1.0);
  def.world.dt = time.number("dt_s", 0.0);
  if (def.world.dt < 0) throw InputError("time.dt_s", "must be >= 0 (0 = from rayleigh_fraction)");
  job.stiffness_scale = time.in_range("stiffness_scale", time.number("stiffness_scale", kStiffnessScale), 1e-6, 1.0);
  def.max_time_s = time.positive("max_s", time.number("max_s", kMaxS));
  def.settle_min_s = time.number("settle_min_s", kSettleMinS);
  def.settle_max_s = time.positive("settle_max_s", time.number("settle_max_s", kSettleMaxS));
  def.settle_speed = time.positive("settle_speed_mm_s", time.number("settle_speed_mm_s", kSettleSpeedMmS)) * kMm;
  def.rest_speed = time.positive("rest_speed_mm_s", time.number("rest_speed_mm_s", kRestSpeedMmS)) * kMm;
  def.rest_window_s = time.positive("rest_window_s", time.number("rest_window_s", kRestWindowS));
  def.rest_time_s = time.number("rest_time_s", 0.0);
  if (!(def.rest_time_s >= 0)) throw InputError("time.rest_time_s", "must be >= 0 (0 = until at rest)");
  def.sample_interval_s = time.positive("sample_interval_s", time.number("sample_interval_s", kSampleIntervalS));
  def.world.skin = time.number("skin_mm", kSkinMm) * kMm;
  time.finish();

  // Materials.
  std::map<std::string, int> material_index;
  {
    JsonReader mats(top.object("materials"), "materials");
    for (auto it = doc["materials"].begin(); it != doc["materials"].end(); ++it) {
      JsonReader m(it.value(), mats.field(it.key()));
      MaterialDef md;
      md.name = it.key();
      md.shear_modulus = m.positive("shear_modulus_pa", m.number("shear_modulus_pa"));
      md.poisson = m.in_range("poisson", m.number("poisson"), -0.99, 0.499);
      md.density = m.positive("density_kg_m3", m.number("density_kg_m3"));
      m.finish();
      material_index[md.name] = static_cast<int>(def.world.materials.size());
      def.world.materials.push_back(md);
      mats.optional_value(it.key());
    }
    mats.finish();
  }
  auto material_of = [&](const std::string& field, const std::string& name) {
    auto it = material_index.find(name);
    if (it == material_index.end()) throw InputError(field, "names no material in 'materials' ('" + name + "')");
    return it->second;
  };

  // Species and composition.
  std::map<std::string, int> species_index;
  {
    JsonReader sp(top.object("species"), "species");
    for (auto it = doc["species"].begin(); it != doc["species"].end(); ++it) {
      JsonReader s(it.value(), sp.field(it.key()));
      SpeciesSpec ss;
      ss.name = it.key();
      ss.material = material_of(s.field("material"), s.string("material"));
      ss.shape = parse_shape(JsonReader(s.object("shape"), s.field("shape")));
      ss.volume_std_fraction = s.in_range("volume_std_fraction", s.number("volume_std_fraction", 0.0), 0.0, 0.33);
      s.finish();
      species_index[ss.name] = static_cast<int>(job.species.size());
      def.world.species.push_back({ss.name, ss.material});
      job.species.push_back(std::move(ss));
      sp.optional_value(it.key());
    }
    sp.finish();
    if (job.species.empty()) throw InputError("species", "must define at least one species");
  }
  auto species_of = [&](const std::string& field, const std::string& name) {
    auto it = species_index.find(name);
    if (it == species_index.end()) throw InputError(field, "names no species in 'species' ('" + name + "')");
    return it->second;
  };
  {
    JsonReader comp(top.object("composition"), "composition");
    bool any = false;
    for (auto it = doc["composition"].begin(); it != doc["composition"].end(); ++it) {
      const std::string f = comp.field(it.key());
      const int s = species_of(f, it.key());
      if (!it.value().is_number_integer() || it.value().get<std::int64_t>() < 0) {
        throw InputError(f, "must be a non-negative whole number of seeds");
      }
      job.species[s].count = it.value().get<int>();
      any = any || job.species[s].count > 0;
      comp.optional_value(it.key());
    }
    comp.finish();
    if (!any) throw InputError("composition", "must hold at least one seed");
  }

  // Container.
  {
    JsonReader c(top.object("container"), "container");
    const std::string type = c.string("type");
    def.container_material = material_of(c.field("material"), c.string("material"));
    def.plate_material = material_of(c.field("plate_material"), c.string("plate_material"));
    def.lift_speed = c.positive("lift_speed_mm_s", c.number("lift_speed_mm_s", kLiftSpeedMmS)) * kMm;
    def.fill_fraction = c.in_range("fill_fraction", c.number("fill_fraction", kFillFraction), 0.01, 0.5);
    def.lift_end_height = c.number("lift_end_mm", 0.0) * kMm;
    if (!(def.lift_end_height >= 0)) throw InputError("container.lift_end_mm", "must be >= 0 (0 = one particle diameter above the pile)");
    if (type == "cylinder") {
      if (job.scenario != "cylinder_lift") throw InputError("container.type", "cylinder needs scenario cylinder_lift");
      def.container = dem::ContainerKind::kCylinder;
      def.tube_inner_diameter = c.positive("inner_diameter_mm", c.number("inner_diameter_mm")) * kMm;
      def.tube_height = c.positive("height_mm", c.number("height_mm")) * kMm;
    } else if (type == "box") {
      if (job.scenario != "box_baffle") throw InputError("container.type", "box needs scenario box_baffle");
      def.container = dem::ContainerKind::kBox;
      def.box_size = dem::Vec3(c.positive("length_mm", c.number("length_mm")) * kMm,
                               c.positive("width_mm", c.number("width_mm")) * kMm,
                               c.positive("height_mm", c.number("height_mm")) * kMm);
    } else {
      throw InputError("container.type", "must be cylinder or box (got '" + type + "')");
    }
    c.finish();
  }

  // Interactions: every species pair and every species × wall material in use must be given.
  {
    JsonReader in(top.object("interactions"), "interactions");
    const InteractionDef defaults = parse_interaction(in, InteractionDef{}, true);
    def.world.lever_arm = parse_lever_arm(in.string("lever_arm", "centre_of_mass"), in.field("lever_arm"));
    const int ns = static_cast<int>(def.world.species.size());
    const int nm = static_cast<int>(def.world.materials.size());
    def.world.interactions.resize(ns, nm);
    std::vector<char> have_pair(ns * ns, 0), have_wall(ns * nm, 0);
    const json& pairs = in.array("pairs");
    for (size_t k = 0; k < pairs.size(); ++k) {
      JsonReader p(pairs[k], in.field("pairs[" + std::to_string(k) + "]"));
      const json& between = p.array("between");
      if (between.size() != 2 || !between[0].is_string() || !between[1].is_string()) {
        throw InputError(p.field("between"), "must be two species names");
      }
      const int a = species_of(p.field("between"), between[0].get<std::string>());
      const int b = species_of(p.field("between"), between[1].get<std::string>());
      def.world.interactions.set_pair(a, b, parse_interaction(p, defaults, false));
      have_pair[a * ns + b] = have_pair[b * ns + a] = 1;
      p.finish();
    }
    const json& walls = in.array("walls");
    for (size_t k = 0; k < walls.size(); ++k) {
      JsonReader w(walls[k], in.field("walls[" + std::to_string(k) + "]"));
      const int s = species_of(w.field("species"), w.string("species"));
      const int m = material_of(w.field("material"), w.string("material"));
      def.world.interactions.set_wall(s, m, parse_interaction(w, defaults, false));
      have_wall[s * nm + m] = 1;
      w.finish();
    }
    in.finish();
    for (int a = 0; a < ns; ++a) {
      if (job.species[a].count == 0) continue;
      for (int b = 0; b < ns; ++b) {
        if (job.species[b].count > 0 && !have_pair[a * ns + b]) {
          throw InputError("interactions.pairs", "no entry between " + job.species[a].name + " and " + job.species[b].name);
        }
      }
      for (int m : {def.container_material, def.plate_material}) {
        if (!have_wall[a * nm + m]) {
          throw InputError("interactions.walls", "no entry for " + job.species[a].name + " against " +
                                                     def.world.materials[m].name);
        }
      }
    }
  }
  // The measurement: views of the pile averaged into its angle.
  if (const json* meas = top.optional_value("measurement")) {
    JsonReader m(*meas, "measurement");
    const std::int64_t n = m.integer("azimuths", def.measure_azimuths);
    if (n < 2 || n > 360) throw InputError("measurement.azimuths", "must be an integer in [2, 360]");
    def.measure_azimuths = static_cast<int>(n);
    m.finish();
  }
  // Optional initial state from another engine's data file (spheres of one species).
  if (const json* init = top.optional_value("initial_state")) {
    JsonReader r(*init, "initial_state");
    job.initial_state_file = r.string("lammps_data");
    job.initial_state_species = r.string("species");
    const std::filesystem::path file = resolve_path(job.initial_state_file, base_dir);
    const int s = species_of(r.field("species"), job.initial_state_species);
    r.finish();
    if (make_template(job.species[s].shape).radii.size() != 1) {
      throw InputError(r.field("species"), "must be a sphere species");
    }
    def.initial_bodies = read_lammps_granular_data(file.string(), s, def.world.materials[job.species[s].material].density);
  }
  top.finish();
  return job;
}

int model_index_or_throw(Kind kind, const std::string& name, const std::string& field) {
  const int m = dem::model_index(kind, name);
  if (m < 0) throw InputError(field, "must be one of " + row_names(kind) + " (got '" + name + "')");
  return m;
}

dem::LeverArm parse_lever_arm(const std::string& name, const std::string& field) {
  if (name == "centre_of_mass") return dem::LeverArm::kCentreOfMass;
  if (name == "sub_sphere_radius") return dem::LeverArm::kSubSphereRadius;
  if (name == "effective_radius") return dem::LeverArm::kEffectiveRadius;
  throw InputError(field, "must be centre_of_mass, sub_sphere_radius or effective_radius");
}

dem::ParticleTemplate make_template(const ShapeSpec& s) {
  if (s.type == "sphere") return dem::sphere_template(s.diameter);
  if (s.type == "horse_tooth") return dem::horse_tooth_shape(s.horse_tooth, s.n_spheres).tmpl;
  if (s.type == "spherical_cone") return dem::spherical_cone_shape(s.spherical_cone, s.n_spheres).tmpl;
  if (s.type == "clump") return dem::clump_template(s.clump);
  throw InputError("shape.type", "must be sphere, horse_tooth, spherical_cone or clump (got '" + s.type + "')");
}

std::vector<std::string> SimulateJob::species_names() const {
  std::vector<std::string> names;
  for (const SpeciesSpec& s : species) names.push_back(s.name);
  return names;
}

dem::ReposeTestDef SimulateJob::run_def() const {
  dem::ReposeTestDef d = def;
  d.population.clear();
  for (size_t s = 0; s < species.size(); ++s) {
    if (species[s].count == 0) continue;
    dem::PopulationEntry pe;
    pe.species = static_cast<int>(s);
    pe.count = species[s].count;
    pe.shape = make_template(species[s].shape);
    pe.volume_std_fraction = species[s].volume_std_fraction;
    d.population.push_back(std::move(pe));
  }
  // Explicit stiffness scaling: the particle materials only (walls keep their moduli).
  if (stiffness_scale != 1.0) {
    std::vector<char> scaled(d.world.materials.size(), 0);
    for (const SpeciesSpec& sp : species) {
      if (!scaled[sp.material]) {
        d.world.materials[sp.material].shear_modulus *= stiffness_scale;
        scaled[sp.material] = 1;
      }
    }
  }
  return d;
}

json encode_simulate_job(const SimulateJob& job) {
  const dem::ReposeTestDef& d = job.def;
  json doc;
  doc["kind"] = "simulate";
  doc["name"] = job.name;
  doc["scenario"] = job.scenario;
  doc["seed"] = d.seed;
  doc["time"] = {{"rayleigh_fraction", d.world.rayleigh_fraction}, {"dt_s", d.world.dt},
                 {"stiffness_scale", job.stiffness_scale},         {"max_s", d.max_time_s},
                 {"settle_min_s", d.settle_min_s},                 {"settle_max_s", d.settle_max_s},
                 {"settle_speed_mm_s", d.settle_speed / kMm},      {"rest_speed_mm_s", d.rest_speed / kMm},
                 {"rest_window_s", d.rest_window_s},               {"rest_time_s", d.rest_time_s},
                 {"sample_interval_s", d.sample_interval_s},
                 {"skin_mm", d.world.skin / kMm}};
  json materials = json::object();
  for (const MaterialDef& m : d.world.materials) {
    materials[m.name] = {{"shear_modulus_pa", m.shear_modulus}, {"poisson", m.poisson}, {"density_kg_m3", m.density}};
  }
  doc["materials"] = materials;
  json species = json::object(), composition = json::object();
  for (const SpeciesSpec& s : job.species) {
    species[s.name] = {{"material", d.world.materials.at(s.material).name},
                       {"shape", shape_json(s.shape)},
                       {"volume_std_fraction", s.volume_std_fraction}};
    composition[s.name] = s.count;
  }
  doc["species"] = species;
  doc["composition"] = composition;
  json c = {{"material", d.world.materials.at(d.container_material).name},
            {"plate_material", d.world.materials.at(d.plate_material).name},
            {"lift_speed_mm_s", d.lift_speed / kMm},
            {"fill_fraction", d.fill_fraction},
            {"lift_end_mm", d.lift_end_height / kMm}};
  if (d.container == dem::ContainerKind::kCylinder) {
    c["type"] = "cylinder";
    c["inner_diameter_mm"] = d.tube_inner_diameter / kMm;
    c["height_mm"] = d.tube_height / kMm;
  } else {
    c["type"] = "box";
    c["length_mm"] = d.box_size.x() / kMm;
    c["width_mm"] = d.box_size.y() / kMm;
    c["height_mm"] = d.box_size.z() / kMm;
  }
  doc["container"] = c;
  doc["measurement"] = {{"azimuths", d.measure_azimuths}};
  const char* lever = d.world.lever_arm == dem::LeverArm::kCentreOfMass      ? "centre_of_mass"
                      : d.world.lever_arm == dem::LeverArm::kSubSphereRadius ? "sub_sphere_radius"
                                                                             : "effective_radius";
  json pairs = json::array(), walls = json::array();
  const int ns = static_cast<int>(job.species.size());
  for (int a = 0; a < ns; ++a) {
    for (int b = a; b < ns; ++b) {
      json e = interaction_json(d.world.interactions.get_pair(a, b));
      e["between"] = {job.species[a].name, job.species[b].name};
      pairs.push_back(e);
    }
  }
  std::vector<int> used{d.container_material};
  if (d.plate_material != d.container_material) used.push_back(d.plate_material);
  for (int a = 0; a < ns; ++a) {
    for (int m : used) {
      json e = interaction_json(d.world.interactions.get_wall(a, m));
      e["species"] = job.species[a].name;
      e["material"] = d.world.materials[m].name;
      walls.push_back(e);
    }
  }
  doc["interactions"] = {{"lever_arm", lever}, {"pairs", pairs}, {"walls", walls}};
  if (!job.initial_state_file.empty()) {
    doc["initial_state"] = {{"lammps_data", job.initial_state_file}, {"species", job.initial_state_species}};
  }
  return doc;
}

void check_simulate_job(const SimulateJob& job) {
  const int ns = static_cast<int>(job.species.size());
  const auto& it = job.def.world.interactions;
  for (int a = 0; a < ns; ++a) {
    for (int b = a; b < ns; ++b) check_interaction(it.get_pair(a, b), "interactions." + job.species[a].name + "-" + job.species[b].name);
    for (int m = 0; m < it.n_materials; ++m) {
      check_interaction(it.get_wall(a, m), "interactions." + job.species[a].name + "-" + job.def.world.materials[m].name);
    }
  }
}

// --- parameter paths ---------------------------------------------------------------------------

namespace {

struct ParsedPath {
  Kind kind = Kind::kNormal;
  std::string leaf;             ///< parameter name or "model"
  std::vector<std::pair<int, int>> pairs;  ///< (species, species)
  std::vector<std::pair<int, int>> walls;  ///< (species, material)
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const auto p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) return out;
    start = p + 1;
  }
}

ParsedPath parse_path(const SimulateJob& job, const std::string& path) {
  const std::vector<std::string> parts = split(path, '.');
  if (parts.size() != 4 || parts[0] != "interactions") {
    throw InputError(path, "a parameter path is interactions.<a>-<b>.<kind>.<parameter>");
  }
  ParsedPath out;
  if (!dem::kind_from_name(parts[2], out.kind)) {
    throw InputError(path, "'" + parts[2] + "' is no kind of sub-model (normal, damping, tangential, rolling, cohesion)");
  }
  out.leaf = parts[3];
  if (out.leaf != "model" && dem::param_slot(out.kind, out.leaf) < 0) {
    std::string known;
    for (const dem::ParamSpec& p : dem::kind_params(out.kind)) known += std::string(p.name) + ", ";
    throw InputError(path, "the " + parts[2] + " kind has the parameters " + known + "and model");
  }
  const int ns = static_cast<int>(job.species.size());
  const int nm = static_cast<int>(job.def.world.materials.size());
  auto species_named = [&](const std::string& n) {
    std::vector<int> v;
    for (int s = 0; s < ns; ++s) {
      if (n == "*" || job.species[s].name == n) v.push_back(s);
    }
    return v;
  };
  auto materials_named = [&](const std::string& n) {
    std::vector<int> v;
    for (int m = 0; m < nm; ++m) {
      if (n == "*" || job.def.world.materials[m].name == n) v.push_back(m);
    }
    return v;
  };
  // Names may hold '-': try every split of "<a>-<b>".
  const std::string& ab = parts[1];
  for (size_t dash = ab.find('-'); dash != std::string::npos; dash = ab.find('-', dash + 1)) {
    const std::string a = ab.substr(0, dash), b = ab.substr(dash + 1);
    const auto left = species_named(a);
    if (left.empty()) continue;
    for (int x : left) {
      for (int y : species_named(b)) out.pairs.emplace_back(x, y);
      for (int m : materials_named(b)) out.walls.emplace_back(x, m);
    }
    if (!out.pairs.empty() || !out.walls.empty()) return out;
  }
  throw InputError(path, "'" + ab + "' names no species pair and no species against a wall material of this job");
}

template <class F>
int for_each_entry(SimulateJob& job, const ParsedPath& p, F&& f) {
  auto& it = job.def.world.interactions;
  int n = 0;
  for (const auto& [a, b] : p.pairs) {
    dem::InteractionDef d = it.get_pair(a, b);
    f(d);
    it.set_pair(a, b, d);
    ++n;
  }
  for (const auto& [a, m] : p.walls) {
    dem::InteractionDef d = it.get_wall(a, m);
    f(d);
    it.set_wall(a, m, d);
    ++n;
  }
  return n;
}

}  // namespace

bool is_parameter_path(const std::string& path) {
  const std::vector<std::string> parts = split(path, '.');
  Kind k;
  return parts.size() == 4 && parts[0] == "interactions" && parts[1].find('-') != std::string::npos &&
         dem::kind_from_name(parts[2], k);
}

int set_parameter(SimulateJob& job, const std::string& path, double value) {
  const ParsedPath p = parse_path(job, path);
  if (p.leaf == "model") throw InputError(path, "takes a sub-model name: " + row_names(p.kind));
  const int slot = dem::param_slot(p.kind, p.leaf);
  const dem::ParamSpec& spec = dem::kind_params(p.kind)[slot];
  if (!dem::param_accepts(spec, value)) throw InputError(path, dem::param_rule(spec));
  return for_each_entry(job, p, [&](dem::InteractionDef& d) { d[p.kind].value[slot] = value; });
}

int set_parameter(SimulateJob& job, const std::string& path, const std::string& value) {
  const ParsedPath p = parse_path(job, path);
  if (p.leaf == "model") {
    const int m = model_index_or_throw(p.kind, value, path);
    return for_each_entry(job, p, [&](dem::InteractionDef& d) { d[p.kind].model = m; });
  }
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size()) throw InputError(path, "must be a number (got '" + value + "')");
  return set_parameter(job, path, v);
}

double get_parameter(const SimulateJob& job, const std::string& path) {
  const ParsedPath p = parse_path(job, path);
  if (p.pairs.size() + p.walls.size() != 1) throw InputError(path, "must name exactly one interaction entry");
  const auto& it = job.def.world.interactions;
  const dem::InteractionDef& d = p.pairs.empty() ? it.get_wall(p.walls[0].first, p.walls[0].second)
                                                 : it.get_pair(p.pairs[0].first, p.pairs[0].second);
  if (p.leaf == "model") return d[p.kind].model;  // the row index
  return d[p.kind].value[dem::param_slot(p.kind, p.leaf)];
}

}  // namespace demcal::io
