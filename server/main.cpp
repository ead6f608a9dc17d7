// demcal: the single entry point. Subcommands call the same library functions the service does.
#include <CLI/CLI.hpp>

#include "server/cli/commands.h"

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
  calibrate->add_option("job", cal.job_path, "Calibration job (JSON)")->required()->check(CLI::ExistingFile);
  calibrate->add_option("--out", cal.out_dir, "Output folder (calibration.json, report.md, figures, runs/)")->required();
  calibrate->add_option("--set", cal.sets, "Override a job field: key.path=value (repeatable)");
  calibrate->add_flag("--replay", cal.replay, "Use the paper's simulated tables instead of the DEM");
  calibrate->add_option("--workers", cal.workers, "Simulations at once (default: the job's dem.workers)")
      ->check(CLI::Range(1, 256));
  calibrate->add_flag("--quiet", cal.quiet, "No progress on stderr");

  demcal::cli::DiagnoseOptions dia;
  auto* diagnose = app.add_subcommand("diagnose", "Close the loop: residuals, trace them to a missing effect, add it");
  diagnose->add_option("job", dia.job_path, "Diagnose job (JSON)")->required()->check(CLI::ExistingFile);
  diagnose->add_option("--out", dia.out_dir, "Output folder (diagnosis.json, diagnosis.md, runs/)")->required();
  diagnose->add_option("--set", dia.sets, "Override a job field: key.path=value (repeatable)");
  diagnose->add_option("--workers", dia.workers, "Simulations at once (default: the job's dem.workers)")
      ->check(CLI::Range(1, 256));
  diagnose->add_flag("--quiet", dia.quiet, "No progress on stderr");

  demcal::cli::SynthOptions syn;
  auto* synth = app.add_subcommand("synth", "Make a synthetic measured data set, optionally with a hidden effect");
  synth->add_option("job", syn.job_path, "Synth job (JSON)")->required()->check(CLI::ExistingFile);
  synth->add_option("--out", syn.out_path, "Data set file to write (interchange format)")->required();
  synth->add_option("--set", syn.sets, "Override a job field: key.path=value (repeatable)");
  synth->add_option("--workers", syn.workers, "Simulations at once (default: the job's dem.workers)")
      ->check(CLI::Range(1, 256));
  synth->add_flag("--quiet", syn.quiet, "No progress on stderr");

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
