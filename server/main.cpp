// demcal: the single entry point. Subcommands call the same library functions the service does.
#include <CLI/CLI.hpp>

#include "server/cli/commands.h"

namespace {

/// The options every job-running subcommand takes: the job file, --out, --set, --workers, --quiet.
void add_job_options(CLI::App* sub, const char* job_help, std::string& job, const char* out_help, std::string& out,
                     std::vector<std::string>& sets, int& workers, bool& quiet) {
  sub->add_option("job", job, job_help)->required()->check(CLI::ExistingFile);
  sub->add_option("--out", out, out_help)->required();
  sub->add_option("--set", sets, "Override a job field: key.path=value (repeatable)");
  sub->add_option("--workers", workers, "Simulations at once (default: the job's dem.workers)")->check(CLI::Range(1, 256));
  sub->add_flag("--quiet", quiet, "No progress on stderr");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"demcal: DEM angle-of-repose simulation and rolling-friction calibration"};
  app.require_subcommand(1);

  demcal::cli::SimulateOptions sim;
  auto* simulate = app.add_subcommand("simulate", "Run one angle-of-repose test from a job file");
  simulate->add_option("job", sim.job_path, "Job file (JSON)")->required()->check(CLI::ExistingFile);
  simulate->add_option("--out", sim.out_dir, "Output folder (result.json, timeseries.csv, final.vtu)")->required();
  simulate->add_option("--threads", sim.threads, "OpenMP threads for the contact loops")->check(CLI::Range(1, 256));
  simulate->add_option("--set", sim.sets, "Override a job field: key.path=value (repeatable)");
  simulate->add_flag("--quiet", sim.quiet, "No progress on stderr");

  demcal::cli::VerifyOptions ver;
  auto* verify = app.add_subcommand("verify", "Run the verification suite against analytic values");
  verify->add_flag("--json", ver.json, "Print {\"tests\": [...]} as JSON");
  verify->add_option("--filter", ver.filter, "Only checks whose name contains this text");
  verify->add_option("--threads", ver.threads, "OpenMP threads")->check(CLI::Range(1, 256));

  demcal::cli::MeasureOptions mea;
  auto* measure = app.add_subcommand("measure", "Measure the pile in a LAMMPS/LIGGGHTS dump file");
  measure->add_option("dump", mea.dump_path, "dump custom file with x y z radius|diameter")->required()->check(CLI::ExistingFile);
  measure->add_option("--plate-z-mm", mea.plate_z_mm, "height of the bottom plate (mm)");

  demcal::cli::ShapesOptions sha;
  auto* shapes = app.add_subcommand("shapes", "Seed templates against the paper's solids; VTU/STL files");
  shapes->add_option("--out", sha.out_dir, "Write each template as VTU and STL here");
  shapes->add_option("--horse-tooth-spheres", sha.horse_tooth_spheres, "Sub-spheres of the horse-tooth template")
      ->check(CLI::Range(1, 64));
  shapes->add_option("--spherical-cone-spheres", sha.spherical_cone_spheres, "Sub-spheres of the spherical cone")
      ->check(CLI::Range(2, 64));

  demcal::cli::CalibrateOptions cal;
  auto* calibrate = app.add_subcommand("calibrate", "Calibrate rolling-friction coefficients from measured angles");
  add_job_options(calibrate, "Calibration job (JSON)", cal.job_path, "Output folder (calibration.json, report.md, figures, runs/)",
                  cal.out_dir, cal.sets, cal.workers, cal.quiet);
  calibrate->add_flag("--replay", cal.replay, "Use the paper's simulated tables instead of the DEM");

  demcal::cli::DiagnoseOptions dia;
  auto* diagnose = app.add_subcommand("diagnose", "Close the loop: residuals, trace them to a missing effect, add it");
  add_job_options(diagnose, "Diagnose job (JSON)", dia.job_path, "Output folder (diagnosis.json, diagnosis.md, runs/)",
                  dia.out_dir, dia.sets, dia.workers, dia.quiet);

  demcal::cli::SynthOptions syn;
  auto* synth = app.add_subcommand("synth", "Make a synthetic measured data set, optionally with a hidden effect");
  add_job_options(synth, "Synth job (JSON)", syn.job_path, "Data set file to write (interchange format)", syn.out_path,
                  syn.sets, syn.workers, syn.quiet);

  demcal::cli::ServeOptions srv;
  auto* serve = app.add_subcommand("serve", "Run the calibration service: REST API, job store, status page");
  serve->add_option("--port", srv.port, "TCP port")->check(CLI::Range(1, 65535));
  serve->add_option("--bind", srv.bind, "Address to listen on (other than loopback needs --token)");
  serve->add_option("--db", srv.db, "SQLite file of jobs, evaluations and the evaluation cache");
  serve->add_option("--jobs-dir", srv.jobs_dir, "Folder of the jobs' files (default: jobs/ beside the database)");
  serve->add_option("--web", srv.web_root, "Folder of the status page (default: the built one)");
  serve->add_option("--token", srv.token, "Bearer token required on POST requests (or DEMCAL_TOKEN)");
  serve->add_option("--workers", srv.workers, "Jobs run at once")->check(CLI::Range(1, 64));
  serve->add_option("--sim-workers", srv.sim_workers, "Simulations at once per calibration (default: the job's dem.workers)")
      ->check(CLI::Range(0, 256));
  serve->add_flag("--quiet", srv.quiet, "No request log");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  if (*simulate) return demcal::cli::run_simulate(sim);
  if (*verify) return demcal::cli::run_verify(ver);
  if (*measure) return demcal::cli::run_measure(mea);
  if (*shapes) return demcal::cli::run_shapes(sha);
  if (*calibrate) return demcal::cli::run_calibrate(cal);
  if (*serve) return demcal::cli::run_serve(srv);
  if (*diagnose) return demcal::cli::run_diagnose(dia);
  if (*synth) return demcal::cli::run_synth(syn);
  return 2;
}
