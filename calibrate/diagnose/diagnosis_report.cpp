#include "calibrate/diagnose/diagnosis_report.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "calibrate/io/result_files.h"
#include "calibrate/solvers/surrogate.h"

namespace demcal::report {

namespace fs = std::filesystem;
using nlohmann::json;
using calib::fmt;

namespace {

json fit_json(const calib::FitSummary& f) {
  return {{"coefficient", f.mu},       {"chi2", f.chi2},
          {"chi2_fitted", f.chi2_fitted}, {"chi2_held_out", f.chi2_held_out},
          {"n_fitted", f.n_fitted},    {"n_held_out", f.n_held_out},
          {"parameters", f.k},         {"dof", std::max(1, f.n_fitted + f.n_held_out - f.k)},
          {"p_value", f.p_value},      {"bic", f.bic}};
}

double rms_z(const calib::FitSummary& f, bool fitted) {
  double s = 0;
  int n = 0;
  for (const calib::ResidualRow& r : f.rows) {
    if (r.fitted != fitted) continue;
    s += r.z * r.z;
    ++n;
  }
  return n ? std::sqrt(s / n) : 0.0;
}

std::string unit_of(const std::string& obs) { return obs.rfind("angle", 0) == 0 ? "deg" : "mm"; }

}  // namespace

json diagnosis_json(const io::DiagnoseJob& job, const calib::DiagnosisResult& r, const calib::MeasuredDataSet& data) {
  json j;
  j["kind"] = "diagnose";
  j["name"] = job.name;
  j["data"] = data.source;
  j["declared_model"] = {{"model", "unified rolling friction, every pair"},
                         {"start", job.settings.start},
                         {"bounds", {job.settings.bounds.lo, job.settings.bounds.hi}},
                         {"rolling_model", job.dem.rolling_model}};
  j["settings"] = {{"observables", job.settings.observables},   {"replicates", job.settings.replicates},
                   {"significance", job.settings.significance}, {"confidence", job.settings.confidence},
                   {"min_delta_bic", job.settings.min_delta_bic}};
  j["dem"] = {{"stiffness_scale", job.dem.stiffness_scale}, {"count_scale", job.dem.count_scale},
              {"max_s", job.dem.max_s}, {"seed", job.dem.base_seed}, {"workers", job.dem.workers}};
  j["declared"] = fit_json(r.declared);
  j["misfit"] = r.misfit;
  j["threshold_z"] = r.threshold_z;
  json ranking = json::array();
  for (const calib::CandidateResult& c : r.ranking) {
    ranking.push_back({{"effect", c.effect},
                       {"description", c.description},
                       {"parameter", c.parameter},
                       {"unit", c.unit},
                       {"absent_value", c.off},
                       {"identifiable", c.identifiable},
                       {"note", c.note},
                       {"verification", c.verification},
                       {"value", c.predicted.value},
                       {"coefficient", c.predicted.mu},
                       {"chi2_fitted", c.predicted.chi2_fitted},
                       {"chi2_held_out", c.predicted.chi2_held_out},
                       {"p_value", c.predicted.p_value},
                       {"bic", c.predicted.bic},
                       {"delta_bic", c.delta_bic},
                       {"signature_norm", c.sensitivity_norm}});
  }
  j["ranking"] = ranking;
  if (r.added.empty()) {
    j["added"] = nullptr;
  } else {
    const calib::CandidateResult& c = r.ranking.front();
    j["added"] = {{"effect", r.added},
                  {"parameter", c.parameter},
                  {"unit", c.unit},
                  {"value", r.after.value},
                  {"interval", {r.after.lo, r.after.hi}},
                  {"coefficient", r.after.mu},
                  {"verification", c.verification}};
  }
  if (!r.added_second.empty()) {
    j["added_second"] = {{"effect", r.added_second}, {"value", r.after.value2}, {"interval", {r.after.lo2, r.after.hi2}}};
  }
  if (r.declared_model != "unified") {
    json c = json::object();
    for (size_t k = 0; k < r.coefficient_pairs.size(); ++k) c[r.coefficient_pairs[k]] = r.after.coefficients[k];
    j["coefficients"] = c;
  }
  if (!r.pairs.empty()) {
    json pairs = json::array();
    for (const calib::CandidateResult& c : r.pairs) {
      pairs.push_back({{"effects", {c.effect, c.second}}, {"values", {c.predicted.value, c.predicted.value2}},
                       {"chi2_fitted", c.predicted.chi2_fitted}, {"p_fitted", c.predicted.p_fitted},
                       {"bic", c.predicted.bic}, {"delta_bic", c.delta_bic}});
    }
    j["pairs"] = pairs;
  }
  if (!r.rejected.empty()) {
    j["rejected"] = {{"effect", r.rejected}, {"value", r.rejected_fit.value}, {"coefficient", r.rejected_fit.mu},
                     {"fit", fit_json(r.rejected_fit)}};
  }
  j["after"] = fit_json(r.after);
  j["after"]["within_noise"] = r.within_noise_after;
  json rows = json::array();
  for (size_t i = 0; i < r.declared.rows.size(); ++i) {
    const calib::ResidualRow& b = r.declared.rows[i];
    const calib::ResidualRow& a = r.after.rows[i];
    rows.push_back({{"experiment", b.experiment},
                    {"observable", b.observable},
                    {"unit", unit_of(b.observable)},
                    {"fitted", b.fitted},
                    {"measured", b.measured},
                    {"measured_se", b.measured_se},
                    {"before", b.simulated},
                    {"before_z", b.z},
                    {"sigma_before", b.sigma},
                    {"after", a.simulated},
                    {"after_z", a.z},
                    {"sigma_after", a.sigma},
                    {"sigma", a.sigma},
                    {"param_sd_before", b.param_sd},
                    {"param_sd_after", a.param_sd},
                    {"sim_std", a.sim_std}});
  }
  j["observables"] = rows;
  j["rms_z"] = {{"fitted_before", rms_z(r.declared, true)}, {"held_out_before", rms_z(r.declared, false)},
                {"fitted_after", rms_z(r.after, true)},     {"held_out_after", rms_z(r.after, false)}};
  json path = json::array();
  for (const calib::PathPoint& p : r.path) {
    path.push_back({{"model", p.model}, {"coefficient", p.mu}, {"value", p.value}, {"chi2_fitted", p.chi2_fitted}, {"chi2", p.chi2}});
  }
  j["path"] = path;
  j["runs"] = {{"points", r.points}, {"requests", r.requests}, {"simulations", r.simulations}, {"wall_s", r.wall_s}};
  j["notes"] = r.notes;
  return j;
}

void write_diagnosis_report(const std::string& out_dir, const io::DiagnoseJob& job, const calib::DiagnosisResult& r,
                            const calib::MeasuredDataSet& data) {
  const json j = diagnosis_json(job, r, data);
  io::write_text(fs::path(out_dir) / "diagnosis.json", j.dump(2) + "\n");
  std::ostringstream md;
  md << "# Diagnosis" << (job.name.empty() ? "" : ": " + job.name) << "\n\n";
  md << "Data: `" << data.source << "`. Declared model: one rolling-friction coefficient for every pair ("
     << job.dem.rolling_model << "), fitted to " << job.settings.replicates << " replicates per point at stiffness × "
     << job.dem.stiffness_scale << ", seeds × " << job.dem.count_scale << ".\n\n";
  md << "## Misfit of the declared model\n\n";
  md << "Coefficient " << fmt(r.declared.mu) << "; χ² = " << fmt(r.declared.chi2) << " (fitted " << fmt(r.declared.chi2_fitted)
     << " over " << r.declared.n_fitted << " observables, held out " << fmt(r.declared.chi2_held_out) << " over "
     << r.declared.n_held_out << "), dof " << std::max(1, r.declared.n_fitted + r.declared.n_held_out - 1)
     << ", p = " << fmt(r.declared.p_value, 3) << ": "
     << (r.misfit ? "**the misfit exceeds noise**" : "within noise") << " (α = " << job.settings.significance << ").\n\n";
  if (!r.ranking.empty()) {
    md << "## Candidate effects, ranked by BIC (fitted experiments)\n\n";
    md << "| rank | effect | parameter | fitted value | coefficient | χ² fitted | χ² held out | BIC | ΔBIC | note |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|\n";
    int k = 1;
    for (const calib::CandidateResult& c : r.ranking) {
      md << "| " << k++ << " | " << c.effect << " | " << (c.parameter.empty() ? "(switch)" : c.parameter) << " | "
         << (c.parameter.empty() ? "on" : fmt(c.predicted.value) + " " + c.unit) << " | " << fmt(c.predicted.mu) << " | "
         << fmt(c.predicted.chi2_fitted) << " | " << fmt(c.predicted.chi2_held_out) << " | " << fmt(c.predicted.bic)
         << " | " << fmt(c.delta_bic) << " | " << c.note << " |\n";
    }
    md << "\nDeclared model: BIC " << fmt(r.declared.bic) << ". Values are those of the linearised refit; the added "
          "effect's are from its DEM refinement below.\n\n";
  }
  md << "## Result\n\n";
  if (r.added.empty()) {
    md << "No effect added.\n\n";
  } else {
    const calib::CandidateResult& c = r.ranking.front();
    md << "Added **" << r.added << "**";
    if (!c.parameter.empty()) {
      md << ": " << c.parameter << " = " << fmt(r.after.value) << " " << c.unit << ", " << 100 * job.settings.confidence
         << " % interval [" << fmt(r.after.lo) << ", " << fmt(r.after.hi) << "]";
    }
    md << "; rolling-friction coefficient refitted to " << fmt(r.after.mu) << ". χ² after = " << fmt(r.after.chi2)
       << " (fitted " << fmt(r.after.chi2_fitted) << ", held out " << fmt(r.after.chi2_held_out) << "), p = "
       << fmt(r.after.p_value, 3) << "; every observable within noise (|z| ≤ " << fmt(r.threshold_z, 3)
       << "): " << (r.within_noise_after ? "yes" : "no") << ". Its sub-model is checked by `demcal verify --filter "
       << c.verification << "`.\n\n";
  }
  md << "## Error per observable, before and after\n\n";
  md << "z = (measured − simulated) / σ, σ² = SE(measured)² + s_sim² / R, and for a held-out observable + J C Jᵀ, "
        "the variance of the prediction from the fitted parameters' linearised covariance C.\n\n";
  md << "| experiment | set | observable | measured | before | z before | after | z after |\n|---|---|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < r.declared.rows.size(); ++i) {
    const calib::ResidualRow& b = r.declared.rows[i];
    const calib::ResidualRow& a = r.after.rows[i];
    md << "| " << b.experiment << " | " << (b.fitted ? "fitted" : "held out") << " | " << b.observable << " ("
       << unit_of(b.observable) << ") | " << fmt(b.measured) << " ± " << fmt(b.measured_se, 2) << " | " << fmt(b.simulated)
       << " | " << fmt(b.z, 3) << " | " << fmt(a.simulated) << " | " << fmt(a.z, 3) << " |\n";
  }
  md << "\n## DEM points evaluated\n\n| # | model | coefficient | effect value | χ² fitted | χ² all |\n|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < r.path.size(); ++i) {
    const calib::PathPoint& p = r.path[i];
    md << "| " << i + 1 << " | " << p.model << " | " << fmt(p.mu) << " | " << fmt(p.value) << " | " << fmt(p.chi2_fitted)
       << " | " << fmt(p.chi2) << " |\n";
  }
  md << "\n" << r.points << " parameter points, " << r.requests << " evaluations, " << r.simulations
     << " DEM simulations, " << fmt(r.wall_s, 3) << " s.\n";
  if (!r.notes.empty()) {
    md << "\n## Notes\n\n";
    for (const std::string& n : r.notes) md << "- " << n << "\n";
  }
  io::write_text(fs::path(out_dir) / "diagnosis.md", md.str());
}

}  // namespace demcal::report
