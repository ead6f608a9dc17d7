#include "calibrate/study/study_report.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <sstream>

#include "calibrate/io/result_files.h"
#include "calibrate/report/svg_plot.h"
#include "calibrate/solvers/surrogate.h"

namespace demcal::report {

namespace fs = std::filesystem;
using nlohmann::json;
using calib::fmt;

namespace {

std::string unit_of(const std::string& obs) { return obs.rfind("angle", 0) == 0 ? "deg" : "mm"; }

/// The measured value of one (experiment, observable) and its standard error; none where the
/// data set has none, or for a pile size at a reduced seed count (a pile's size scales with it).
struct Measured {
  double mean = 0, se = 0;
};
std::optional<Measured> measured_of(const calib::MeasuredDataSet& data, const io::StudyJob& job,
                                    const std::string& experiment, const std::string& observable) {
  if (job.dem.count_scale < 1.0 && observable.rfind("pile_", 0) == 0) return std::nullopt;
  const calib::Experiment& e = data.experiment(experiment);
  const auto it = e.observed.find(observable);
  if (it == e.observed.end()) return std::nullopt;
  return Measured{it->second.mean, it->second.std_error(0.0)};
}

json value_or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

/// One bar of a panel: from the low point's delta to the high point's (from 0 for a switch or
/// a lone value), widened to any point between them whose delta lies beyond the ends.
Bar tornado_bar(const calib::StudyTermResult& t, size_t cell) {
  struct End {
    double delta = 0, se = 0;
  };
  const calib::StudyEffect& first = t.points.front().effects[cell];
  const calib::StudyEffect& last = t.points.back().effects[cell];
  End start = t.points.size() == 1 ? End{} : End{first.delta, first.se}, end{last.delta, last.se};
  End* lower = start.delta <= end.delta ? &start : &end;
  End* upper = lower == &start ? &end : &start;
  for (const calib::StudyPoint& p : t.points) {
    const calib::StudyEffect& e = p.effects[cell];
    if (e.delta < lower->delta) *lower = {e.delta, e.se};
    if (e.delta > upper->delta) *upper = {e.delta, e.se};
  }
  Bar b;
  b.label = t.term.name;
  b.lo = start.delta, b.lo_err = start.se;
  b.hi = end.delta, b.hi_err = end.se;
  b.colour = end.delta >= start.delta ? "#1f77b4" : "#ff7f0e";  // rises with the term : falls
  return b;
}

}  // namespace

std::string tornado_file(const std::string& experiment, const std::string& observable) {
  std::string id = experiment;
  for (char& c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '_';
  }
  return "tornado_" + id + "_" + observable + ".svg";
}

json study_json(const io::StudyJob& job, const calib::StudyResult& r, const calib::MeasuredDataSet& data) {
  const calib::StudySettings& s = job.settings;
  json j;
  j["kind"] = "study";
  j["name"] = job.name;
  j["data"] = data.source;
  j["settings"] = {{"experiments", s.experiments}, {"observables", s.observables}, {"replicates", s.replicates},
                   {"seed", s.seed}, {"coefficients", s.coefficients}};
  j["dem"] = {{"stiffness_scale", job.dem.stiffness_scale}, {"count_scale", job.dem.count_scale},
              {"max_s", job.dem.max_s}, {"rolling_model", job.dem.rolling_model}, {"workers", job.dem.workers}};
  json baseline = json::array();
  for (const calib::StudyBaseline& b : r.baseline) {
    const std::optional<Measured> m = measured_of(data, job, b.experiment, b.observable);
    baseline.push_back({{"experiment", b.experiment}, {"observable", b.observable}, {"mean", b.mean}, {"std", b.std},
                        {"se", b.se}, {"n", b.n}, {"measured", m ? json(m->mean) : json(nullptr)},
                        {"measured_se", m ? json(m->se) : json(nullptr)}, {"unit", unit_of(b.observable)}});
  }
  j["baseline"] = baseline;
  json terms = json::array();
  for (const calib::StudyTermResult& t : r.terms) {
    json points = json::array();
    for (const calib::StudyPoint& p : t.points) {
      json effects = json::array();
      for (const calib::StudyEffect& e : p.effects) {
        effects.push_back({{"experiment", e.experiment}, {"observable", e.observable}, {"mean", e.mean},
                           {"delta", e.delta}, {"se", e.se}, {"z", e.z}});
      }
      points.push_back({{"label", p.label}, {"value", t.term.is_switch ? json(nullptr) : json(p.value)},
                        {"effects", effects}});
    }
    terms.push_back({{"name", t.term.name}, {"description", t.term.description}, {"parameter", t.term.parameter},
                     {"unit", t.term.unit}, {"base_value", value_or_null(t.term.base_value)}, {"points", points}});
  }
  j["terms"] = terms;
  j["requests"] = r.requests;
  j["simulations"] = r.simulations;
  j["cached"] = r.cached;
  j["wall_s"] = r.wall_s;
  return j;
}

void write_study_report(const std::string& out_dir, const io::StudyJob& job, const calib::StudyResult& r,
                        const calib::MeasuredDataSet& data) {
  const calib::StudySettings& s = job.settings;
  io::write_text(fs::path(out_dir) / "study.json", study_json(job, r, data).dump(2) + "\n");
  std::ostringstream md;
  md << "# Study" << (job.name.empty() ? "" : ": " + job.name) << "\n\n";
  md << "Data: `" << data.source << "`. Base model: the " << job.dem.rolling_model << " rolling law with the table";
  for (const auto& [pair, mu] : s.coefficients) md << " " << pair << " " << fmt(mu);
  md << "; stiffness × " << job.dem.stiffness_scale << ", seeds × " << job.dem.count_scale << ". " << s.replicates
     << " replicates per point, replicate k packed with seed " << s.seed << " + k at every point (common random "
     << "numbers): each delta is the mean of the paired differences point − baseline, se their std / √"
     << s.replicates << ", z = delta / se.\n\n";
  md << "## Baseline\n\n| experiment | observable | mean | std | se | measured |\n|---|---|---|---|---|---|\n";
  for (const calib::StudyBaseline& b : r.baseline) {
    const std::optional<Measured> m = measured_of(data, job, b.experiment, b.observable);
    md << "| " << b.experiment << " | " << b.observable << " (" << unit_of(b.observable) << ") | " << fmt(b.mean) << " | "
       << fmt(b.std, 3) << " | " << fmt(b.se, 3) << " | " << (m ? fmt(m->mean) + " ± " + fmt(m->se, 2) : "—") << " |\n";
  }
  md << "\n## Terms\n\n";
  for (const calib::StudyTermResult& t : r.terms) {
    md << "### " << t.term.name << "\n\n" << t.term.description;
    if (!t.term.parameter.empty()) {
      md << " (" << t.term.parameter << (t.term.unit.empty() ? "" : ", " + t.term.unit)
         << "; base value " << (t.term.base_value ? fmt(*t.term.base_value) : "differs between entries") << ")";
    } else {
      md << " (a switch)";
    }
    md << ".\n\n| point | value | experiment | observable | mean | delta ± se | z |\n|---|---|---|---|---|---|---|\n";
    for (const calib::StudyPoint& p : t.points) {
      for (const calib::StudyEffect& e : p.effects) {
        md << "| " << p.label << " | " << (t.term.is_switch ? "on" : fmt(p.value)) << " | " << e.experiment << " | "
           << e.observable << " | " << fmt(e.mean) << " | " << fmt(e.delta, 3) << " ± " << fmt(e.se, 2) << " | "
           << fmt(e.z, 3) << " |\n";
      }
    }
    md << "\n";
  }
  md << "## Tornado charts\n\nOne bar per term across its points' deltas (0 … on for a switch), whiskers ±se, "
        "longest on top; the red line is the measured value minus the baseline.\n\n";
  for (size_t cell = 0; cell < r.baseline.size(); ++cell) {
    const calib::StudyBaseline& b = r.baseline[cell];
    BarChart c;
    c.title = b.experiment + ": " + b.observable + " (" + unit_of(b.observable) + "), baseline " + fmt(b.mean);
    c.x_label = "change of " + b.observable + " from the baseline (" + unit_of(b.observable) + ")";
    for (const calib::StudyTermResult& t : r.terms) c.bars.push_back(tornado_bar(t, cell));
    std::stable_sort(c.bars.begin(), c.bars.end(), [](const Bar& x, const Bar& y) {
      return std::abs(x.hi - x.lo) > std::abs(y.hi - y.lo);
    });
    c.vlines.push_back({0.0, "#555555", "baseline"});
    if (const std::optional<Measured> m = measured_of(data, job, b.experiment, b.observable)) {
      c.vlines.push_back({m->mean - b.mean, "#d62728", "measured − baseline"});
    }
    const std::string file = tornado_file(b.experiment, b.observable);
    io::write_text(fs::path(out_dir) / file, to_svg(c));
    md << "![" << b.experiment << " " << b.observable << "](" << file << ")\n\n";
  }
  md << r.requests << " evaluations, " << r.simulations << " DEM simulations, " << r.cached << " from the cache, "
     << fmt(r.wall_s, 3) << " s.\n";
  io::write_text(fs::path(out_dir) / "report.md", md.str());
}

}  // namespace demcal::report
