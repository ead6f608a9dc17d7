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

/// --executor and --mpi-silence: where the job's DEM evaluations run (docs/mpi.md).
void add_executor_options(CLI::App* sub, demcal::cli::ExecutorOptions& e) {
  sub->add_option("--executor", e.executor,
                  "Where the DEM evaluations run: local (threads here) or mpi (under mpirun: rank 0 runs the job, "
                  "the other ranks simulate; docs/mpi.md)")
      ->check(CLI::IsMember({"local", "mpi"}));
  sub->add_option("--mpi-silence", e.mpi_silence_s,
                  "Seconds a busy MPI worker may stay silent before its task goes to another rank (default 120)")
      ->check(CLI::Range(0.5, 86400.0));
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
  measure->add_option("--azimuths", mea.azimuths, "views over half a turn averaged into angle_deg (2 = x and y only)")
      ->check(CLI::Range(2, 360));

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
  add_executor_options(calibrate, cal.exec);

  demcal::cli::DiagnoseOptions dia;
  auto* diagnose = app.add_subcommand("diagnose", "Close the loop: residuals, trace them to a missing effect, add it");
  add_job_options(diagnose, "Diagnose job (JSON)", dia.job_path, "Output folder (diagnosis.json, diagnosis.md, runs/)",
                  dia.out_dir, dia.sets, dia.workers, dia.quiet);
  add_executor_options(diagnose, dia.exec);

  demcal::cli::StudyOptions stu;
  auto* study = app.add_subcommand("study", "Measure the effect of each modelling term on each observable, with error bars");
  add_job_options(study, "Study job (JSON)", stu.job_path, "Output folder (study.json, report.md, tornado_*.svg, runs/)",
                  stu.out_dir, stu.sets, stu.workers, stu.quiet);
  add_executor_options(study, stu.exec);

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
  // Sandbox, browser safety, store.
  serve->add_option("--data-root", srv.data_roots,
                    "Folder whose files job documents may name, by relative path (repeatable; default none: inline data only)")
      ->check(CLI::ExistingDirectory);
  serve->add_option("--max-file-mib", srv.max_file_mib, "Largest file read from a data root (MiB)")->check(CLI::Range(0.001, 4096.0));
  serve->add_flag("--token-for-reads", srv.token_for_reads, "Require the token on GET requests too");
  serve->add_option("--allowed-host", srv.allowed_hosts, "Host header value to answer besides the bound address (repeatable)");
  serve->add_option("--cors-origin", srv.cors_origins, "Origin allowed to call the API from a browser (repeatable; default none)");
  add_executor_options(serve, srv.exec);
  serve->add_option("--max-attempts", srv.max_attempts, "Crashes of the server while a job runs before the job is failed")
      ->check(CLI::Range(1, 1000));
  // Limits (docs/security.md).
  auto& L = srv.limits;
  auto& C = srv.connections;
  serve->add_option("--max-body-mib", srv.max_body_mib, "Largest request body (MiB)")->check(CLI::Range(0.001, 1024.0));
  serve->add_option("--max-json-depth", L.max_json_depth, "Deepest nesting of a JSON body")->check(CLI::Range(4, 1000));
  serve->add_option("--max-headers", L.max_headers, "Most header lines of a request")->check(CLI::Range(8, 1000));
  serve->add_option("--max-connections", C.max_connections, "Connections served at once")->check(CLI::Range(4, 4096));
  serve->add_option("--max-connections-per-client", C.max_connections_per_client, "Connections from one address")
      ->check(CLI::Range(1, 4096));
  serve->add_option("--header-timeout-s", C.header_timeout_s, "Time for a request's line and headers (s)")->check(CLI::Range(1, 600));
  serve->add_option("--body-timeout-s", C.body_timeout_s, "Time for a request's body (s)")->check(CLI::Range(1, 3600));
  serve->add_option("--io-timeout-s", srv.io_timeout_s, "Time for one read or write on a connection (s)")->check(CLI::Range(1, 600));
  serve->add_option("--max-streams", L.max_streams, "Open event streams in all")->check(CLI::Range(0, 4096));
  serve->add_option("--max-streams-per-client", L.max_streams_per_client, "Open event streams per address")->check(CLI::Range(0, 4096));
  serve->add_option("--max-queued", L.max_queued, "Jobs waiting in the queue")->check(CLI::Range(1, 1000000));
  serve->add_option("--max-jobs", L.max_jobs, "Jobs stored in all")->check(CLI::Range(1, 100000000));
  serve->add_option("--max-particles", L.max_particles, "Seeds of one simulation")->check(CLI::Range(1, 10000000));
  serve->add_option("--max-sim-s", L.max_sim_s, "Simulated time of one simulation (s)")->check(CLI::Range(0.001, 1e6));
  serve->add_option("--max-steps", L.max_steps, "Time steps of one simulation")->check(CLI::Range(1.0, 1e12));
  serve->add_option("--min-dt-fraction", L.min_dt_fraction, "Smallest time step as a fraction of the critical step")
      ->check(CLI::Range(1e-9, 1.0));
  serve->add_option("--max-samples", L.max_samples, "Time-series samples of one simulation")->check(CLI::Range(1.0, 1e9));
  serve->add_option("--max-sweep-points", L.max_sweep_points, "Points of one sweep list")->check(CLI::Range(2, 100000));
  serve->add_option("--max-sweep-evaluations", L.max_sweep_evaluations, "Points × replicates of one sweep list")
      ->check(CLI::Range(2, 10000000));
  serve->add_option("--max-study-simulations", L.max_study_simulations,
                    "Simulations of one study: (1 + term points) × experiments × replicates")
      ->check(CLI::Range(1, 100000000));
  serve->add_option("--max-threads", L.max_threads, "Largest dem.workers and dem.threads (default: the machine's cores)")
      ->check(CLI::Range(0, 4096));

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
  if (*study) return demcal::cli::run_study(stu);
  return 2;
}
