"""API tests against a real `demcal serve` on a loopback port (no mocks).

Each test starts its own server on a fresh SQLite file. The resume test kills the server with
SIGKILL in the middle of a DEM calibration, starts it again on the same file, and checks with
the evaluation cache that no finished simulation is repeated and that the result is the one an
uninterrupted run gives.
"""
import http.client
import json
import os
import sqlite3
import statistics
import tempfile
import time
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from service_harness import Server, load, long_simulation, reference_result, small_calibration, small_simulation

TERMINAL = ("succeeded", "failed", "cancelled")


class ServerCase(unittest.TestCase):
    """A fresh `demcal serve` on a loopback port in a temporary folder for every test."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="demcal-api-")
        self.server = Server(self.tmp.name).start()

    def tearDown(self):
        self.server.stop()
        self.tmp.cleanup()


class ServiceTest(ServerCase):
    def submit(self, doc):
        status, body = self.server.post("/api/v1/jobs", doc)
        self.assertEqual(status, 201, body)
        return body["id"]

    # --- contract -------------------------------------------------------------------------
    def test_health_and_openapi_describe_every_route(self):
        status, h = self.server.get("/api/v1/health")
        self.assertEqual(status, 200)
        self.assertEqual(h["status"], "ok")
        self.assertEqual(sum(h["jobs"].values()), 0)
        status, spec = self.server.get("/api/v1/openapi.json")
        self.assertEqual(status, 200)
        for path in ["/health", "/openapi.json", "/jobs", "/jobs/{id}", "/jobs/{id}/events", "/jobs/{id}/cancel",
                     "/jobs/{id}/result", "/jobs/{id}/artifacts", "/jobs/{id}/artifacts/{name}", "/jobs/{id}/evaluations"]:
            self.assertIn(path, spec["paths"])

    def test_the_status_page_modules_are_served_as_javascript_and_nothing_above_them(self):
        # A browser runs an ES module only when it is served as JavaScript; every module of
        # web/ must be there (the build copies web/ next to the vendored chart library).
        web = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "web")
        modules = sorted(f for f in os.listdir(web) if f.endswith(".js"))
        self.assertIn("app.js", modules)
        status, page, headers = self.server.request("GET", "/")
        self.assertEqual(status, 200)
        self.assertIn('<script type="module" src="/app.js">', page)
        for f in modules:
            status, text, headers = self.server.request("GET", "/" + f)
            self.assertEqual(status, 200, f)
            self.assertEqual(headers.get_content_type(), "text/javascript", f)
            with open(os.path.join(web, f)) as src:
                self.assertEqual(text, src.read(), f)
        # The paths are sent as they are (no client-side normalisation): nothing outside the
        # page's folder is served.
        for bad in ["/../CMakeLists.txt", "/%2e%2e/CMakeLists.txt", "/vendor/../../CMakeLists.txt", "/..%2fCMakeLists.txt"]:
            conn = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=10)
            try:
                conn.request("GET", bad)
                r = conn.getresponse()
                body = r.read()
            finally:
                conn.close()
            self.assertNotEqual(r.status, 200, bad)
            self.assertNotIn(b"cmake_minimum_required", body, bad)

    def test_bad_input_is_400_naming_the_field_and_nothing_is_stored(self):
        cases = [
            (b"{\"kind\": \"calib", "(body)"),
            (json.dumps({"name": "no kind"}).encode(), "kind"),
            (json.dumps({"kind": "bake"}).encode(), "kind"),
            (json.dumps(dict(small_calibration(), method="guess")).encode(), "method"),
            (json.dumps(dict(small_calibration(), data="examples/no-such-data.json")).encode(), "data"),
            (json.dumps(dict(small_calibration(), replicates=0)).encode(), "replicates"),
            (json.dumps(dict(small_simulation(), composition={"S": -3})).encode(), "composition.S"),
            (json.dumps({"kind": "diagnose", "data": load("examples/diagnose/data-none.json"), "candidates": ["magic"]}).encode(),
             "candidates[0]"),
            (json.dumps({"kind": "diagnose", "data": load("examples/diagnose/data-none.json"), "replicates": 1}).encode(),
             "replicates"),
        ]
        for raw, field in cases:
            status, body = self.server.post("/api/v1/jobs", raw=raw)
            self.assertEqual(status, 400, (raw[:60], body))
            self.assertEqual(body["error"]["field"], field, body)
            self.assertTrue(body["error"]["rule"], body)
        status, big = self.server.post("/api/v1/jobs", raw=b"{\"kind\": \"simulate\", \"pad\": \"" + b"x" * (17 << 20) + b"\"}")
        self.assertEqual(status, 413)
        self.assertEqual(self.server.get("/api/v1/jobs")[1]["total"], 0)
        self.assertEqual(self.server.get("/api/v1/jobs/1")[0], 404)
        self.assertEqual(self.server.post("/api/v1/jobs/1/cancel")[0], 404)

    # --- a simulation, followed by its events -----------------------------------------------
    def test_simulation_progress_events_result_and_artifacts(self):
        # The DEM loop reports its clock once a second of wall time, so the pile must take a few
        # seconds for the events to show the clock moving: the whole S-Al pile at a tenth of the
        # stiffness takes about 7 s on the reference machine (400 spheres at G/100 took 1.3 s).
        job_id = self.submit(small_simulation(count=845, stiffness_scale=0.1))
        events = self.server.events(job_id)
        self.assertEqual(events[-1][0], "end")
        final = events[-1][1]
        self.assertEqual(final["state"], "succeeded", final)
        clocks = [d["progress"]["sim_time_s"] for e, d in events if d["state"] == "running"]
        self.assertGreaterEqual(len(set(clocks)), 2, "the simulated time should advance across events")
        self.assertEqual(clocks, sorted(clocks))
        status, result = self.server.get(f"/api/v1/jobs/{job_id}/result")
        self.assertEqual(status, 200)
        self.assertGreater(result["angle_deg"], 0)
        names = [a["name"] for a in self.server.get(f"/api/v1/jobs/{job_id}/artifacts")[1]["artifacts"]]
        for n in ["result.json", "timeseries.csv", "silhouette.csv", "final.vtu"]:
            self.assertIn(n, names)
        status, csv = self.server.get(f"/api/v1/jobs/{job_id}/artifacts/timeseries.csv")
        self.assertEqual(status, 200)
        self.assertTrue(csv.startswith("t_s,"))
        for bad in ["../demcal.db", "%2e%2e/demcal.db", "/etc/passwd", "runs/../../demcal.db"]:
            self.assertIn(self.server.get(f"/api/v1/jobs/{job_id}/artifacts/{bad}")[0], (400, 404), bad)
        listed = self.server.get("/api/v1/jobs?state=succeeded")[1]
        self.assertEqual([j["id"] for j in listed["jobs"]], [job_id])
        self.assertEqual(self.server.get("/api/v1/jobs?state=running")[1]["total"], 0)
        self.assertEqual(self.server.get("/api/v1/jobs?state=bogus")[0], 400)
        self.assertEqual(self.server.post(f"/api/v1/jobs/{job_id}/cancel")[0], 409)

    # --- cancel and failure ------------------------------------------------------------------
    def test_cancel_running_within_seconds_and_queued_at_once(self):
        long_id = self.submit(long_simulation())
        queued_id = self.submit(long_simulation(seed=2))
        self.server.wait(long_id, lambda j: j["state"] == "running" and j["progress"]["sim_time_s"] > 0.05, timeout=60)
        status, body = self.server.post(f"/api/v1/jobs/{queued_id}/cancel")
        self.assertEqual(status, 202)
        self.assertEqual(body["state"], "cancelled")
        t0 = time.time()
        status, body = self.server.post(f"/api/v1/jobs/{long_id}/cancel")
        self.assertEqual(status, 202)
        j = self.server.wait(long_id, lambda j: j["state"] in TERMINAL, timeout=10)
        self.assertEqual(j["state"], "cancelled")
        self.assertLess(time.time() - t0, 5.0)
        self.assertEqual(self.server.get(f"/api/v1/jobs/{long_id}/result")[0], 409)

    def test_a_failing_simulation_fails_its_job_not_the_server(self):
        bad = small_simulation()
        bad["time"]["dt_s"] = 0.01  # above the critical step: found when the world is built
        bad_id = self.submit(bad)
        j = self.server.wait(bad_id, lambda j: j["state"] in TERMINAL, timeout=60)
        self.assertEqual(j["state"], "failed")
        self.assertIn("critical step", j["error"])
        self.assertEqual(self.server.get("/api/v1/health")[1]["status"], "ok")
        good_id = self.submit(small_simulation(count=20, max_s=1.5))
        self.assertEqual(self.server.wait(good_id, lambda j: j["state"] in TERMINAL)["state"], "succeeded")


def tiny_study():
    """The example study cut to one experiment at a quarter of the seeds and one switch: 8 small piles
    (this test about 8 s on the reference machine). The status events come at most four times a
    second: at 4 % of the seeds the switch's four piles took under 0.25 s and were missed."""
    job = load("examples/study/paper-terms.json")
    job["data"] = load("examples/paper/paper-maize-2020.json")
    del job["cache"]  # the server's own evaluation cache
    job.update(experiments=["S-Al"], observables=["angle"], terms=[{"effect": "rolling_model:rvd"}])
    job["dem"].update(count_scale=0.25, max_s=4, workers=1)
    return job


class StudyTest(ServerCase):
    """A study job through the service: refused naming the field, capped, run, followed, fetched."""

    def test_tiny_study_events_result_chart_and_cache(self):
        job = tiny_study()
        huge = dict(job, replicates=64, experiments=[m["id"] for m in job["data"]["measured"]])
        del huge["terms"]  # every effect of the registry at its bounds
        for doc, field in [(dict(job, replicates=3), "replicates"),
                           (dict(job, terms=[{"effect": "magic"}]), "terms[0].effect"),
                           (dict(job, terms=[{"effect": "cohesion", "values": [-1]}]), "terms[0].values[0]"),
                           (huge, "terms")]:
            status, body = self.server.post("/api/v1/jobs", doc)
            self.assertEqual(status, 400, body)
            self.assertEqual(body["error"]["field"], field, body)
        self.assertIn("--max-study-simulations", body["error"]["rule"])
        self.assertEqual(self.server.get("/api/v1/jobs")[1]["total"], 0)

        status, body = self.server.post("/api/v1/jobs", job)
        self.assertEqual(status, 201, body)
        events = self.server.events(body["id"])
        self.assertEqual(events[-1][1]["state"], "succeeded", events[-1][1])
        phases = {d["progress"]["phase"] for e, d in events if d["state"] == "running" and d["progress"]}
        self.assertIn("term 1/1 rolling_model:rvd, point on, experiment S-Al", phases)
        status, result = self.server.get(f"/api/v1/jobs/{body['id']}/result")
        self.assertEqual(status, 200)
        self.assertEqual(result["kind"], "study")
        self.assertEqual(result["simulations"], 2 * 4)
        self.assertEqual(result["settings"]["replicates"], 4)
        base = result["baseline"][0]
        measured = next(m for m in job["data"]["measured"] if m["id"] == "S-Al")
        self.assertEqual((base["experiment"], base["observable"], base["n"]), ("S-Al", "angle", 4))
        self.assertAlmostEqual(base["measured"], measured["mean_deg"], delta=0.005)  # printed to 0.01 deg
        on = result["terms"][0]["points"][0]
        self.assertEqual(on["label"], "on")
        effect = on["effects"][0]
        self.assertAlmostEqual(effect["z"], effect["delta"] / effect["se"] if effect["se"] > 0 else 0.0)
        names = [a["name"] for a in self.server.get(f"/api/v1/jobs/{body['id']}/artifacts")[1]["artifacts"]]
        for n in ["study.json", "report.md", "tornado_S-Al_angle.svg"]:
            self.assertIn(n, names)
        status, svg = self.server.get(f"/api/v1/jobs/{body['id']}/artifacts/tornado_S-Al_angle.svg")
        self.assertEqual(status, 200)
        self.assertTrue(svg.startswith("<svg"))

        # The same study again: every point comes from the server's evaluation cache.
        again = self.server.post("/api/v1/jobs", job)[1]["id"]
        j = self.server.wait(again, lambda j: j["state"] in TERMINAL, timeout=300)
        self.assertEqual(j["state"], "succeeded", j)
        second = self.server.get(f"/api/v1/jobs/{again}/result")[1]
        self.assertEqual((second["simulations"], second["cached"]), (0, 2 * 4))
        self.assertEqual(second["terms"], result["terms"])


class ResumeTest(unittest.TestCase):
    """kill -9 in the middle of a calibration; restart; the job finishes with the same result."""

    def test_resume_after_sigkill_repeats_no_finished_simulation(self):
        with tempfile.TemporaryDirectory(prefix="demcal-ref-") as ref_dir, \
                tempfile.TemporaryDirectory(prefix="demcal-kill-") as kill_dir:
            reference = reference_result(ref_dir, small_calibration(), poll=0.5)
            n_total = reference["simulations"]
            self.assertGreaterEqual(n_total, 6)

            srv = Server(kill_dir).start()
            jid = srv.post("/api/v1/jobs", small_calibration())[1]["id"]
            srv.wait(jid, lambda j: j["progress"]["simulations"] >= 3, timeout=600, poll=0.05)
            srv.kill9()
            with sqlite3.connect(srv.db) as db:
                finished_before = db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
                state = db.execute("SELECT state FROM jobs WHERE id = ?", (jid,)).fetchone()[0]
            self.assertEqual(state, "running")  # the acknowledged job survived the kill
            self.assertGreaterEqual(finished_before, 3)
            self.assertLess(finished_before, n_total)

            srv.start()
            try:
                j = srv.wait(jid, lambda j: j["state"] in TERMINAL, timeout=600, poll=0.5)
                self.assertEqual(j["state"], "succeeded", j)
                self.assertEqual(j["attempts"], 2)
                result = srv.get(f"/api/v1/jobs/{jid}/result")[1]
                evals = srv.get(f"/api/v1/jobs/{jid}/evaluations")[1]["evaluations"]
            finally:
                srv.stop()
            with sqlite3.connect(srv.db) as db:
                finished_after = db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
            # Every simulation the first life finished came from the cache; only the rest ran.
            self.assertEqual(sum(1 for e in evals if not e["cached"]), n_total - finished_before)
            self.assertEqual(result["simulations"], n_total - finished_before)
            self.assertEqual(finished_after, n_total)
            def physics(coefficients):  # without the bookkeeping of how many runs this attempt made
                return [{k: v for k, v in c.items() if k != "simulations"} for c in coefficients]
            self.assertEqual(physics(result["coefficients"]), physics(reference["coefficients"]))
            self.assertEqual(result["table"], reference["table"])
            self.assertEqual(result["validation"], reference["validation"])
            # What the status page reads instead of computing: the z of the interval bands (the
            # two-sided normal quantile of the confidence level) and what each evaluation varies
            # (the unified method: "all", one value for every pair; the final table: "").
            conf = result["settings"]["confidence"]
            self.assertAlmostEqual(result["settings"]["z_interval"], statistics.NormalDist().inv_cdf(0.5 * (1 + conf)), places=9)
            self.assertIn("all", {e["varied"] for e in evals})
            self.assertLessEqual({e["varied"] for e in evals}, {"all", ""})
            for e in evals:
                if e["varied"] == "all":
                    self.assertEqual(len(set(e["params"].values())), 1, e)
            self.assertEqual(any(e["varied"] == "" for e in evals), bool(result["validation"]))


if __name__ == "__main__":
    unittest.main()
