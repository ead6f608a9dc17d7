"""The MPI task farm against the local executor (docs/mpi.md), on loopback with mpirun.

A small DEM calibration (the quick unified example at 4 % of the seeds, three sweep points, two
replicates: about eight piles of a second each) is run with the local executor and under
`mpirun -np 2` and `-np 3`; the coefficients, the validation and every run's result document
must agree bit for bit (the parsed numbers compared exactly; only the wall-clock fields may
differ). The dead-worker case kills worker rank 2 with SIGKILL on its first task: under
`mpirun --enable-recovery` the job must finish with the same results, its task reassigned, and
its evaluation cache must hold only complete results (a local rerun on it simulates nothing and
gives the same table); under a plain mpirun the launcher ends the job, which must fail quickly
with the launcher's reason and leave no calibration.json behind.
"""
import json
import os
import pathlib
import shutil
import subprocess
import tempfile
import unittest

from mpi_common import RESULT_TIMING, mpirun_prefix, without

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = os.environ.get("DEMCAL_BIN", str(ROOT / "build" / "demcal"))
JOB = str(ROOT / "examples" / "calibrate" / "paper-unified-quick.json")
TINY = ["--quiet", "--set", "dem.count_scale=0.04", "--set", "dem.max_s=4", "--set", "dem.workers=1",
        "--set", "replicates=2", "--set", "solver.sweep=[0.02,0.1,0.18]"]


def mpirun(n, *extra):
    return [*mpirun_prefix(n, *extra), BIN]


def calibrate(out, cache, prefix=(), args=(), env=None, timeout=300):
    cmd = [*prefix, *([] if prefix else [BIN]), "calibrate", JOB, "--out", str(out), "--set", f"cache={cache}",
           *TINY, *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})})


def without_timing(doc):
    return without(doc, RESULT_TIMING)


def runs_of(out):
    """Every run's files: result.json without its timing, the others as bytes."""
    runs = {}
    for f in sorted((out / "runs").rglob("*")):
        if f.is_file():
            key = str(f.relative_to(out))
            runs[key] = without_timing(json.loads(f.read_text())) if f.name == "result.json" else f.read_bytes()
    return runs


class FarmCase(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = pathlib.Path(tempfile.mkdtemp(prefix="demcal-mpi-"))
        r = calibrate(cls.tmp / "local", cls.tmp / "local.db")
        assert r.returncode == 0, r.stderr
        cls.local = json.loads((cls.tmp / "local" / "calibration.json").read_text())
        cls.local_runs = runs_of(cls.tmp / "local")
        assert cls.local["simulations"] >= 6, cls.local["simulations"]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def assert_same_as_local(self, out):
        doc = json.loads((out / "calibration.json").read_text())
        self.assertEqual(without_timing(doc), without_timing(self.local))
        self.assertEqual(runs_of(out), self.local_runs)


class BitIdentical(FarmCase):
    def test_two_and_three_ranks_agree_with_local(self):
        for n in (2, 3):
            with self.subTest(ranks=n):
                out = self.tmp / f"np{n}"
                r = calibrate(out, self.tmp / f"np{n}.db", mpirun(n), ["--executor", "mpi"])
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertIn(f"MPI task farm: {n} ranks", r.stderr + r.stdout)
                self.assert_same_as_local(out)


class DeadWorker(FarmCase):
    def test_killed_worker_is_replaced_and_the_cache_is_intact(self):
        out, cache = self.tmp / "dead", self.tmp / "dead.db"
        r = calibrate(out, cache, mpirun(3, "--enable-recovery"), ["--executor", "mpi", "--mpi-silence", "3"],
                      env={"DEMCAL_MPI_TEST_KILL_RANK": "2"}, timeout=240)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("worker rank 2 sent nothing for 3 s; its task goes back to the queue", r.stderr)
        self.assert_same_as_local(out)
        again = calibrate(self.tmp / "again", cache)  # only complete results were cached
        self.assertEqual(again.returncode, 0, again.stderr)
        doc = json.loads((self.tmp / "again" / "calibration.json").read_text())
        self.assertEqual(doc["simulations"], 0)
        values = lambda d: [(c["pair"], c["value"], c["interval"]) for c in d["coefficients"]]
        self.assertEqual(values(doc), values(self.local))

    def test_without_recovery_the_launcher_ends_the_job_with_its_reason(self):
        out = self.tmp / "abort"
        r = calibrate(out, self.tmp / "abort.db", mpirun(3), ["--executor", "mpi"],
                      env={"DEMCAL_MPI_TEST_KILL_RANK": "2"}, timeout=120)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("exited on signal 9", r.stderr + r.stdout)
        self.assertFalse((out / "calibration.json").exists())


if __name__ == "__main__":
    unittest.main()
