"""The service under mpirun (docs/mpi.md, "The service under mpirun"), on loopback.

`demcal serve --executor mpi` is started under `mpirun -np 3` (rank 0: the HTTP server and the
jobs; ranks 1 and 2: the farm's workers) with two job threads, and two small DEM calibrations
(the service tests' tiny calibration with three sweep points; the second with two points and
another packing seed)
are submitted over HTTP at once, so that they share the farm. Each must succeed with the same
result document, the same evaluations and the same final progress as on a local server, bit
for bit (the parsed numbers compared exactly; only the wall-clock fields may differ); the
first one's event stream must show its evaluations counted up as they finish. A SIGTERM to
rank 0 (its pid is in the database's lock file) must then end the whole launch cleanly: the
workers told to stop, mpirun's exit status 0, within seconds.
"""
import copy
import json
import os
import pathlib
import shutil
import signal
import sys
import tempfile
import threading
import time
import unittest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "api"))
import service_harness as harness  # noqa: E402
from mpi_common import RESULT_TIMING, mpirun_prefix, without  # noqa: E402

TIMING = RESULT_TIMING | {"started_at", "finished_at", "created_at"}
TERMINAL = ("succeeded", "failed", "cancelled")


def without_timing(doc):
    return without(doc, TIMING)


def by_request(evals):
    """The evaluations in a fixed order: they are recorded as they finish, which on several
    workers need not be the order of the requests."""
    rows = [{k: v for k, v in without_timing(e).items() if k != "index"} for e in evals]
    return sorted(rows, key=lambda r: json.dumps(r, sort_keys=True))


def counts(progress):
    """A job's progress without the latest run's clock (sampled once a wall second)."""
    return {k: v for k, v in progress.items() if k not in ("sim_time_s", "sim_end_s")}


def jobs():
    a = harness.small_calibration()
    a["solver"]["sweep"] = [0.02, 0.1, 0.18]
    b = copy.deepcopy(a)
    b["name"] += ", two points, seed 2"
    b["solver"]["sweep"] = [0.05, 0.15]
    b["dem"]["seed"] = 2
    return [a, b]


class MpiServer(harness.Server):
    """harness.Server with the server started as `mpirun -np N demcal serve --executor mpi`."""

    def __init__(self, workdir, ranks):
        super().__init__(workdir, extra=["--executor", "mpi", "--workers", "2", "--quiet"])
        self.ranks = ranks

    start_timeout = 30  # seconds: mpirun starts the ranks first

    def command(self):
        return [*mpirun_prefix(self.ranks), *super().command()]

    def rank0_pid(self):
        return int(pathlib.Path(self.db + ".lock").read_text().split()[0])


def run_all(server, docs, events=None):
    """Submits every job at once; returns [(result, evaluations, final job record)]. `events`:
    a list that receives the first job's server-sent events, read while the jobs run."""
    ids = [server.post("/api/v1/jobs", d)[1]["id"] for d in docs]
    follow = None
    if events is not None:
        follow = threading.Thread(target=lambda: events.extend(server.events(ids[0], timeout=240)))
        follow.start()
    out = []
    for i in ids:
        j = server.wait(i, lambda j: j["state"] in TERMINAL, timeout=240, poll=0.2)
        assert j["state"] == "succeeded", j
        out.append((server.get(f"/api/v1/jobs/{i}/result")[1],
                    server.get(f"/api/v1/jobs/{i}/evaluations")[1]["evaluations"], j))
    if follow:
        follow.join(60)
    return out


class ServiceUnderMpirun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="demcal-mpi-service-"))
        (cls.tmp / "local").mkdir()
        local = harness.Server(str(cls.tmp / "local"), extra=["--workers", "2", "--quiet"]).start()
        try:
            cls.local = run_all(local, jobs())
        finally:
            local.stop()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_two_jobs_on_one_farm_agree_with_local_and_the_launch_ends_cleanly(self):
        (self.tmp / "mpi").mkdir()
        server = MpiServer(str(self.tmp / "mpi"), 3).start()
        try:
            events = []
            got = run_all(server, jobs(), events)
            log = pathlib.Path(server.log).read_text()
            self.assertIn("MPI task farm: 3 ranks", log)
            for (res, evals, rec), (lres, levals, lrec) in zip(got, self.local):
                self.assertEqual(without_timing(res), without_timing(lres))
                self.assertEqual(by_request(evals), by_request(levals))
                self.assertEqual(counts(rec["progress"]), counts(lrec["progress"]))
                self.assertGreater(rec["progress"]["simulations"], 0)
            # The browser's view: the evaluations counted up as they came back from the workers.
            self.assertEqual(events[-1][0], "end")
            self.assertEqual(events[-1][1]["state"], "succeeded")
            done = [d["progress"].get("done", 0) for e, d in events if d["state"] == "running" and d.get("progress")]
            self.assertEqual(done, sorted(done))
            self.assertGreaterEqual(len(set(done)), 3, done)
            # SIGTERM to rank 0: the service stops, its workers leave, mpirun ends with 0.
            t0 = time.time()
            os.kill(server.rank0_pid(), signal.SIGTERM)
            rc = server.proc.wait(30)
            self.assertEqual(rc, 0, pathlib.Path(server.log).read_text())
            self.assertLess(time.time() - t0, 20)
            self.assertIn("stopped", pathlib.Path(server.log).read_text())
        finally:
            server.stop()


if __name__ == "__main__":
    unittest.main()
