// The calibration report: every number printed comes from calibration.json, which is written
// from the same CalibrationResult; the figures are drawn from the sweep points, fits and runs
// recorded there (docs/calibration.md says how to regenerate each).
#include "calibrate/report/calibration_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "calibrate/cache/eval_cache.h"
#include "calibrate/data/protocol.h"
#include "calibrate/io/result_files.h"
#include "calibrate/report/svg_plot.h"
#include "calibrate/simulators/dem_simulator.h"
#include "calibrate/solvers/surrogate.h"
#include "calibrate/stats/distributions.h"

namespace demcal::report {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

std::string fmt(double v, int digits = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

double paper_error_pct(const calib::MeasuredDataSet& data, const std::string& method, const std::string& exp) {
  const json& v = data.raw.value("calibration_results", json::object()).value("validation", json::object());
  if (!v.contains(method) || !v[method].contains(exp)) return NAN;
  return v[method][exp].value("relative_error_pct", NAN);
}

/// Fitted curve of a step from its fit description, evaluated by linear interpolation through
/// the sweep means when the fit coefficients are not polynomial.
double fit_value(const calib::CoefficientResult& c, double mu) {
  if ((c.fit.rfind("linear", 0) == 0 || c.fit.rfind("quadratic", 0) == 0) && !c.fit_coefficients.empty()) {
    double y = 0, p = 1;
    for (double a : c.fit_coefficients) y += a * p, p *= mu;
    return y;
  }
  return NAN;
}

}  // namespace

json calibration_json(const io::CalibrateJob& job, const calib::CalibrationResult& r, const calib::MeasuredDataSet& data) {
  json j;
  j["name"] = job.name;
  j["data"] = data.source;
  j["method"] = r.method;
  j["solver"] = r.solver;
  j["simulator"] = r.simulator;
  j["settings"] = {{"fit", job.settings.fit},
                   {"sweep", job.settings.sweep},
                   {"replicates", job.settings.replicates},
                   {"interval_tolerance", job.settings.interval_tolerance},
                   {"max_replicates", job.settings.max_replicates},
                   {"confirm", job.settings.confirm_always ? "always" : "determined"},
                   {"confidence", job.settings.confidence},
                   {"z_interval", calib::z_from_confidence(job.settings.confidence)},
                   {"observable", job.settings.observable},
                   {"bounds_default", {job.settings.default_bounds.lo, job.settings.default_bounds.hi}},
                   {"algorithm", job.settings.algorithm},
                   {"max_evaluations", job.settings.max_evaluations}};
  if (job.simulator == "dem") {
    j["dem"] = {{"stiffness_scale", job.dem.stiffness_scale}, {"count_scale", job.dem.count_scale},
                {"rayleigh_fraction", job.dem.rayleigh_fraction}, {"max_s", job.dem.max_s},
                {"seed", job.dem.base_seed}, {"rolling_model", job.dem.rolling_model},
                {"lever_arm", job.dem.lever_arm}, {"workers", job.dem.workers}};
  }
  if (job.settings.fidelity.enabled()) {
    j["settings"]["fidelity"] = {{"stiffness_scale", job.settings.fidelity.stiffness_scale},
                                 {"reference_replicates", job.settings.fidelity.reference_replicates}};
  }
  json coeffs = json::array();
  for (const calib::CoefficientResult& c : r.steps) {
    json sweep = json::array();
    for (const calib::SweepPoint& p : c.sweep) sweep.push_back({{"mu", p.mu}, {"values", p.values}, {"mean", p.mean}});
    json fidelity = nullptr;
    if (c.fidelity.used) {
      const calib::FidelityRecord& f = c.fidelity;
      json points = json::array();
      for (const calib::FidelityShift& p : f.points) {
        points.push_back({{"mu", p.mu}, {"reference", p.reference}, {"low", p.low}, {"shift_deg", p.shift}, {"se_deg", p.se}});
      }
      fidelity = {{"low_stiffness_scale", f.low_stiffness_scale}, {"points", points},
                  {"difference_deg", f.difference}, {"difference_se_deg", f.difference_se}, {"threshold", f.threshold},
                  {"constant", f.constant}, {"shift_deg", f.shift}, {"shift_se_deg", f.shift_se},
                  {"verdict", f.verdict}, {"low_runs", f.low_runs}, {"reference_runs", f.reference_runs}};
    }
    coeffs.push_back({{"pair", c.pair},
                      {"experiment", c.experiment},
                      {"value", c.value},
                      {"interval", {c.lo, c.hi}},
                      {"identifiable", c.identifiable},
                      {"status", c.status()},
                      {"one_sided", c.one_sided},
                      {"note", c.note},
                      {"target_deg", c.target},
                      {"target_std_error_deg", c.target_std_error},
                      {"sim_std_deg", c.sim_std},
                      {"slope_deg", c.slope},
                      {"fit", c.fit},
                      {"fit_coefficients", c.fit_coefficients},
                      {"confirm_deg", c.confirmed ? json(c.confirm) : json(nullptr)},
                      {"evaluations", c.requests},
                      {"simulations", c.simulations},
                      {"replicates", c.replicates},
                      {"design", c.design},
                      {"fidelity", fidelity},
                      {"sweep", sweep}});
  }
  j["coefficients"] = coeffs;
  j["table"] = r.coefficients;
  json val = json::array();
  for (const calib::ValidationRow& v : r.validation) {
    val.push_back({{"experiment", v.experiment},
                   {"measured_deg", v.measured},
                   {"simulated_deg", v.simulated},
                   {"simulated_std_deg", v.simulated_std},
                   {"relative_error_pct", 100 * v.relative_error},
                   {"paper_relative_error_pct", paper_error_pct(data, r.method, v.experiment)},
                   {"replicates", v.replicates}});
  }
  j["validation"] = val;
  j["requests"] = r.requests;
  j["simulations"] = r.simulations;
  j["wall_s"] = r.wall_s;
  j["notes"] = r.notes;
  if (job.simulator == "dem") j["protocol"] = calib::DemSimulator(data, job.dem, nullptr).protocols();
  return j;
}

void write_calibration_report(const std::string& out_dir, const io::CalibrateJob& job, const calib::CalibrationResult& r,
                              const calib::MeasuredDataSet& data, const std::string& runs_dir) {
  fs::create_directories(out_dir);
  const json cj = calibration_json(job, r, data);
  io::write_text(fs::path(out_dir) / "calibration.json", cj.dump(2) + "\n");

  std::ostringstream md;
  md << "# Calibration report" << (job.name.empty() ? "" : ": " + job.name) << "\n\n";
  md << "- data: `" << data.source << "`\n- method: **" << r.method << "**, solver: " << r.solver << " ("
     << job.settings.fit << " fit), simulator: " << r.simulator << "\n";
  md << "- replicates per parameter value: " << job.settings.replicates << ", confidence " << job.settings.confidence << "\n";
  if (job.simulator == "dem") {
    md << "- DEM profile: stiffness scale " << job.dem.stiffness_scale << " (shear modulus of the seeds × this), seed counts × "
       << job.dem.count_scale << ", rolling model " << job.dem.rolling_model << ", lever arm " << job.dem.lever_arm << "\n";
  }
  md << "- evaluations: " << r.requests << " requests, " << r.simulations << " simulations run (the rest from the cache), wall "
     << fmt(r.wall_s, 3) << " s\n";
  if (job.simulator == "dem") {
    const json protocols = calib::DemSimulator(data, job.dem, nullptr).protocols();
    for (auto it = protocols.begin(); it != protocols.end(); ++it) {
      md << "- protocol, " << it.key() << ": " << calib::protocol_line(it.value()) << "\n";
    }
  }
  md << "\n";
  md << "## Coefficients\n\n| pair | experiment | value | interval | status | target (deg) | slope (deg per unit) | packings per value | evaluations | note |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const calib::CoefficientResult& c : r.steps) {
    md << "| " << c.pair << " | " << c.experiment << " | " << fmt(c.value) << " | [" << fmt(c.lo) << ", " << fmt(c.hi) << "] | "
       << (c.identifiable && !c.one_sided ? c.status() : "**" + c.status() + "**") << " | " << fmt(c.target) << " ± "
       << fmt(c.target_std_error, 2) << " | " << fmt(c.slope, 3) << " | " << c.replicates << " (" << c.design << ") | "
       << c.requests << " | " << c.note << " |\n";
  }
  for (const calib::CoefficientResult& c : r.steps) {
    if (!c.fidelity.used) continue;
    const calib::FidelityRecord& f = c.fidelity;
    md << "\n**Multi-fidelity, " << c.pair << " on " << c.experiment << ":** sweep at stiffness scale "
       << fmt(f.low_stiffness_scale) << " (" << f.low_runs << " cheap runs), " << f.reference_runs
       << " runs at the reference fidelity (confirming runs included). " << f.verdict << ".\n\n"
       << "| mu | reference − cheap (deg) | packings |\n|---|---|---|\n";
    for (const calib::FidelityShift& p : f.points)
      md << "| " << fmt(p.mu) << " | " << fmt(p.shift, 3) << " ± " << fmt(p.se, 2) << " | " << p.reference.size() << " |\n";
    md << "\nDifference of the two shifts " << fmt(f.difference, 3) << " ± " << fmt(f.difference_se, 2) << " (constant if within "
       << fmt(f.threshold, 3) << " of its standard errors)"
       << (f.constant ? "; shift applied " + fmt(f.shift, 3) + " ± " + fmt(f.shift_se, 2) : "") << ".\n";
  }
  md << "\nResulting table: ";
  for (const auto& [pair, mu] : r.coefficients) md << pair << " " << fmt(mu) << "; ";
  md << "\n\n";
  const double z = calib::z_from_confidence(job.settings.confidence);
  for (const calib::CoefficientResult& c : r.steps) {
    Plot p;
    p.title = c.pair + " on " + c.experiment;
    p.x_label = "rolling friction coefficient";
    p.y_label = "angle of repose (deg)";
    // A multi-fidelity step draws its cheap runs with the shift added, and the reference runs.
    const bool shifted = c.fidelity.used && c.fidelity.constant;
    const double shift = c.fidelity.shift;
    Series reps{shifted ? "cheap runs + shift" : "replicates", {}, {}, "#7f7f7f", false, true};
    Series means{"mean", {}, {}, "#1f77b4", false, true};
    for (const calib::SweepPoint& s : c.sweep) {
      for (double v : s.values) reps.x.push_back(s.mu), reps.y.push_back(v + shift);
      means.x.push_back(s.mu), means.y.push_back(s.mean + shift);
    }
    p.series = {reps, means};
    if (shifted) {
      Series ref{"reference runs", {}, {}, "#9467bd", false, true};
      for (const calib::FidelityShift& f : c.fidelity.points)
        for (double v : f.reference) ref.x.push_back(f.mu), ref.y.push_back(v);
      p.series.push_back(ref);
    }
    if (!c.sweep.empty()) {
      Series fit{"fit", {}, {}, "#ff7f0e", true, false};
      const double a = c.sweep.front().mu, b = c.sweep.back().mu;
      for (int k = 0; k <= 50; ++k) {
        const double mu = std::min(a, c.lo) + (std::max(b, c.hi) - std::min(a, c.lo)) * k / 50.0;
        const double y = fit_value(c, mu);
        if (std::isfinite(y)) fit.x.push_back(mu), fit.y.push_back(y);
      }
      if (!fit.x.empty()) p.series.push_back(fit);
    }
    p.bands.push_back({c.target - z * c.target_std_error, c.target + z * c.target_std_error, "#d62728", "measured"});
    p.x_spans.push_back({c.lo, c.hi});
    if (c.identifiable) p.vlines.push_back({c.value, "#2ca02c", "root"});
    const std::string file = "curve_" + c.pair + ".svg";
    io::write_text(fs::path(out_dir) / file, to_svg(p));
    md << "![" << c.pair << "](" << file << ")\n\n";
  }
  if (!r.validation.empty()) {
    md << "## Validation (held out)\n\n| experiment | measured (deg) | simulated (deg) | relative error | paper's error (" << r.method
       << ") | replicates |\n|---|---|---|---|---|---|\n";
    for (const calib::ValidationRow& v : r.validation) {
      const double pe = paper_error_pct(data, r.method, v.experiment);
      md << "| " << v.experiment << " | " << fmt(v.measured) << " | " << fmt(v.simulated) << " ± " << fmt(v.simulated_std, 2)
         << " | " << fmt(100 * v.relative_error, 3) << " % | " << (std::isfinite(pe) ? fmt(pe, 3) + " %" : "—") << " | "
         << v.replicates << " |\n";
    }
    md << "\n";
  }
  // Process curves of the validation runs (replicate 0), as the paper's Figures 19–21.
  if (job.simulator == "dem" && !runs_dir.empty() && !r.validation.empty()) {
    calib::DemSimulator sim(data, job.dem, nullptr);
    std::ofstream csv(fs::path(out_dir) / "process.csv");
    csv << "experiment,t_s,plate_contacts,ke_rotation_j,potential_j\n";
    Plot contacts{"Seeds touching the bottom plate", "time (s)", "contacts", {}, {}, {}, {}};
    Plot rot{"Rotational kinetic energy", "time (s)", "energy (J)", {}, {}, {}, {}};
    Plot pot{"Potential energy", "time (s)", "energy (J)", {}, {}, {}, {}};
    const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
    int ci = 0;
    for (const calib::ValidationRow& v : r.validation) {
      calib::EvalRequest req{v.experiment, r.coefficients, 0, {}};
      const fs::path dir = fs::path(runs_dir) / calib::EvalCache::key_of(sim.key_text(req));
      std::ifstream ts(dir / "timeseries.csv");
      if (!ts) continue;
      std::string line;
      std::getline(ts, line);
      Series sc{v.experiment, {}, {}, colours[ci % 4]}, sr = sc, sp = sc;
      while (std::getline(ts, line)) {
        std::vector<double> f;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) f.push_back(std::atof(cell.c_str()));
        if (f.size() < 8) continue;
        csv << v.experiment << "," << f[0] << "," << f[3] << "," << f[6] << "," << f[7] << "\n";
        sc.x.push_back(f[0]), sc.y.push_back(f[3]);
        sr.x.push_back(f[0]), sr.y.push_back(f[6]);
        sp.x.push_back(f[0]), sp.y.push_back(f[7]);
      }
      contacts.series.push_back(sc);
      rot.series.push_back(sr);
      pot.series.push_back(sp);
      ++ci;
    }
    if (ci > 0) {
      io::write_text(fs::path(out_dir) / "process_plate_contacts.svg", to_svg(contacts));
      io::write_text(fs::path(out_dir) / "process_rotational_ke.svg", to_svg(rot));
      io::write_text(fs::path(out_dir) / "process_potential.svg", to_svg(pot));
      md << "## Process curves of the validation runs (paper Figures 19–21)\n\n"
         << "Data: `process.csv`.\n\n![contacts](process_plate_contacts.svg)\n\n![rotational KE](process_rotational_ke.svg)\n\n"
         << "![potential](process_potential.svg)\n\n";
    }
  }
  if (!r.notes.empty()) {
    md << "## Notes\n\n";
    for (const std::string& n : r.notes) md << "- " << n << "\n";
  }
  io::write_text(fs::path(out_dir) / "report.md", md.str());
}

}  // namespace demcal::report
