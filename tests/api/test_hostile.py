"""The service against a hostile client: a table of bad requests, each with the status it must
get, and after every one the server must still answer /health within 1 s. Then the resource
cases (slow headers, many event streams, a full queue), the data-root sandbox, the token and
browser rules, and the store's start-up rules (a broken queued row, a second server on the same
database, a job that keeps crashing the server).

Every case states a contract (a status code, a named field, the server alive); none depends on
numbers taken from a run.
"""
import copy
import http.client
import json
import os
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from service_harness import BIN, ROOT, Server, load, long_simulation, small_calibration, small_simulation

TERMINAL = ("succeeded", "failed", "cancelled")


def raw_http(port, data, timeout=30.0):
    """Sends raw bytes, returns (status, body bytes); status 0 when the server closed without an answer."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        try:
            s.sendall(data)
        except OSError:
            pass
        chunks = []
        try:
            while True:
                c = s.recv(65536)
                if not c:
                    break
                chunks.append(c)
        except OSError:
            pass
    reply = b"".join(chunks)
    if not reply.startswith(b"HTTP/1."):
        return 0, reply
    head, _, body = reply.partition(b"\r\n\r\n")
    return int(head.split(b" ")[1]), body


def post_raw(body, content_type="application/json", extra=b""):
    return (b"POST /api/v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + content_type.encode() +
            b"\r\nContent-Length: " + str(len(body)).encode() + b"\r\nConnection: close\r\n" + extra + b"\r\n" + body)


def get_raw(path):
    return b"GET " + path + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"


def nested(depth):
    return b'{"kind": "calibrate", "data": ' + b"[" * depth + b"]" * depth + b"}"


def data_with(path, value):
    """The inline data set of the small calibration with one value replaced (path: list of keys)."""
    job = small_calibration()
    node = job["data"]
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return job


def bad_physics(kind):
    job = small_calibration()
    d = job["data"]
    if kind == "poisson":
        d["materials"]["maize"]["poisson"] = 0.7
    elif kind == "restitution":
        d["interactions"]["maize-maize"]["restitution"] = 1.5
    elif kind == "diameter":
        d["shapes"]["spherical"]["dimensions_mm"] = {k: -abs(v) for k, v in d["shapes"]["spherical"]["dimensions_mm"].items()}
    elif kind == "friction":
        d["interactions"]["maize-maize"]["static_friction"] = -0.5
    return job


def without_height():
    """Found by the fuzzer: the DEM job builder read a cylinder's height_mm without looking."""
    job = small_calibration()
    for c in job["data"]["containers"].values():
        if isinstance(c, dict) and "inner_diameter_mm" in c:
            c.pop("height_mm", None)
    return job


class HostileClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="demcal-hostile-")
        cls.server = Server(cls.tmp.name, extra=["--max-streams", "6", "--max-streams-per-client", "4",
                                                 "--header-timeout-s", "3", "--max-queued", "2"]).start()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()
        cls.tmp.cleanup()

    def assert_alive(self, case):
        t0 = time.time()
        conn = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=1.0)
        try:
            conn.request("GET", "/api/v1/health")
            r = conn.getresponse()
            r.read()
            self.assertEqual(r.status, 200, case)
        finally:
            conn.close()
        self.assertLess(time.time() - t0, 1.0, f"/health took over 1 s after {case}")
        self.assertIsNone(self.server.proc.poll(), f"the server died after {case}")

    def test_table_of_bad_requests(self):
        sim = small_simulation()
        cases = [
            # (name, raw request, expected status, field named in the answer or None)
            ("invalid UTF-8 in the path", get_raw(b"/api/v1/%ff"), 404, None),
            ("invalid UTF-8 bytes in the path", get_raw(b"/api/v1/\xff\xfe"), 404, None),
            ("job id beyond int64", get_raw(b"/api/v1/jobs/99999999999999999999999"), 404, "id"),
            ("events of a job id beyond int64", get_raw(b"/api/v1/jobs/99999999999999999999999/events"), 404, "id"),
            ("offset beyond int", get_raw(b"/api/v1/jobs?offset=99999999999999999999"), 400, None),
            ("limit not a number", get_raw(b"/api/v1/jobs?limit=%ff"), 400, None),
            ("artifact traversal", get_raw(b"/api/v1/jobs/1/artifacts/..%2f..%2fetc%2fpasswd"), (400, 404), None),
            ("nesting 60000 deep", post_raw(nested(60000)), 400, "(body)"),
            ("nesting 20000 deep", post_raw(nested(20000)), 400, "(body)"),
            ("nesting 65 deep", post_raw(nested(65)), 400, "(body)"),
            ("number 1e999", post_raw(b'{"kind": "simulate", "seed": 1e999}'), 400, "(body)"),
            ("invalid UTF-8 in a string", post_raw(b'{"kind": "\xff\xfe"}'), 400, "(body)"),
            ("invalid UTF-8 in a key", post_raw(b'{"\xc3\x28": 1}'), 400, "(body)"),
            ("truncated JSON", post_raw(b'{"kind": "calib'), 400, "(body)"),
            ("not an object", post_raw(b'[1, 2, 3]'), 400, None),
            ("empty body", post_raw(b''), 400, None),
            ("data: absolute path", post_raw(json.dumps(dict(small_calibration(), data="/etc/passwd")).encode()), 400, "data"),
            ("data: traversal", post_raw(json.dumps(dict(small_calibration(), data="../../../../etc/passwd")).encode()), 400, "data"),
            ("data: /dev/zero", post_raw(json.dumps(dict(small_calibration(), data="/dev/zero")).encode()), 400, "data"),
            ("data: /dev/urandom", post_raw(json.dumps(dict(small_calibration(), data="/dev/urandom")).encode()), 400, "data"),
            ("data: relative file of the server", post_raw(json.dumps(dict(small_calibration(), data="examples/paper/paper-maize-2020.json")).encode()), 400, "data"),
            ("diagnose data: /dev/zero", post_raw(json.dumps({"kind": "diagnose", "data": "/dev/zero"}).encode()), 400, "data"),
            ("lammps_data: /dev/zero", post_raw(json.dumps(dict(sim, initial_state={"lammps_data": "/dev/zero", "species": "S"})).encode()), 400, "initial_state.lammps_data"),
            ("lammps_data: /etc/passwd", post_raw(json.dumps(dict(sim, initial_state={"lammps_data": "/etc/passwd", "species": "S"})).encode()), 400, "initial_state.lammps_data"),
            ("chunked body", b"POST /api/v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                             b"Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n2\r\n{}\r\n0\r\n\r\n", 411, "Transfer-Encoding"),
            ("gzip body", post_raw(b"\x1f\x8b\x08\x00" + b"\x00" * 64, extra=b"Content-Encoding: gzip\r\n"), 415, "Content-Encoding"),
            ("Content-Length over the limit", b"POST /api/v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                                              b"Content-Length: 99999999999\r\nConnection: close\r\n\r\n{}", 413, None),
            ("POST without Content-Length", b"POST /api/v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
                                            b"Connection: close\r\n\r\n", 411, "Content-Length"),
            ("form POST (cross-site form)", post_raw(b"kind=simulate", content_type="application/x-www-form-urlencoded"), 415, "Content-Type"),
            ("text/plain POST (no preflight)", post_raw(json.dumps(sim).encode(), content_type="text/plain"), 415, "Content-Type"),
            ("cancel as a form POST", b"POST /api/v1/jobs/1/cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n"
                                      b"Content-Type: application/x-www-form-urlencoded\r\nConnection: close\r\n\r\n", 415, "Content-Type"),
            ("DNS rebinding Host", b"GET /api/v1/jobs HTTP/1.1\r\nHost: attacker.example:8080\r\nConnection: close\r\n\r\n", 403, "Host"),
            ("cross-site Origin", post_raw(json.dumps(sim).encode(), extra=b"Origin: http://attacker.example\r\n"), 403, "Origin"),
            ("Origin null", post_raw(json.dumps(sim).encode(), extra=b"Origin: null\r\n"), 403, "Origin"),
            ("200 header lines", b"GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
                                 b"".join(b"X-H%d: v\r\n" % k for k in range(200)) + b"Connection: close\r\n\r\n", 431, None),
            ("header line over 8 KiB", b"GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + b"a" * 20000 +
                                       b"\r\nConnection: close\r\n\r\n", None, None),
            ("headers over 64 KiB in all", b"GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\n" +
                                           b"".join(b"X-%d: %s\r\n" % (k, b"a" * 4000) for k in range(40)) + b"\r\n", None, None),
            ("garbage request line", b"\x00\x01\x02 / HTTP/9.9\r\n\r\n", None, None),
            ("seed count above 2^32", post_raw(json.dumps(dict(sim, composition={"S": 2 ** 32 + 5})).encode()), 400, "composition.S"),
            ("seed count above 2^64", post_raw(json.dumps(dict(sim, composition={"S": 2 ** 64 + 5})).encode()), 400, None),
            ("too many seeds", post_raw(json.dumps(dict(sim, composition={"S": 10 ** 6})).encode()), 400, "composition.S"),
            ("random seed above int64", post_raw(json.dumps(dict(sim, seed=2 ** 64 - 1)).encode()), 400, "seed"),
            ("max_s too long", post_raw(json.dumps(dict(sim, time=dict(sim["time"], max_s=1e9))).encode()), 400, "time.max_s"),
            ("dt far below the critical step", post_raw(json.dumps(dict(sim, time=dict(sim["time"], dt_s=1e-12))).encode()), 400, "time.dt_s"),
            ("sample_interval_s tiny", post_raw(json.dumps(dict(sim, time=dict(sim["time"], sample_interval_s=1e-9))).encode()), 400, "time.sample_interval_s"),
            ("calibration max_s too long", post_raw(json.dumps(dict(small_calibration(), dem=dict(small_calibration()["dem"], max_s=1e9))).encode()), 400, "dem.max_s"),
            ("sweep of 1000 points", post_raw(json.dumps(dict(small_calibration(), solver={"name": "surrogate", "sweep": [0.001 * k for k in range(1000)]})).encode()), 400, "solver.sweep"),
            ("sweep × replicates", post_raw(json.dumps(dict(small_calibration(), replicates=64, solver={"name": "surrogate", "sweep": [0.01 * k for k in range(60)]})).encode()), 400, "solver.sweep"),
            ("dem.workers beyond the cores", post_raw(json.dumps(dict(small_calibration(), dem=dict(small_calibration()["dem"], workers=256))).encode()), 400, "dem.workers"),
            ("dem.threads beyond the cores", post_raw(json.dumps(dict(small_calibration(), dem=dict(small_calibration()["dem"], threads=256))).encode()), 400, "dem.threads"),
            ("replicates 1e6", post_raw(json.dumps(dict(small_calibration(), replicates=10 ** 6)).encode()), 400, "replicates"),
            ("inline data: Poisson 0.7", post_raw(json.dumps(bad_physics("poisson")).encode()), 400, "data.materials.maize.poisson"),
            ("inline data: restitution 1.5", post_raw(json.dumps(bad_physics("restitution")).encode()), 400, "data"),
            ("inline data: negative diameter", post_raw(json.dumps(bad_physics("diameter")).encode()), 400, "data"),
            ("inline data: negative friction", post_raw(json.dumps(bad_physics("friction")).encode()), 400, "data"),
            ("inline data: seed count above 2^32", post_raw(json.dumps(data_with(["measured", 6, "composition", "spherical"], 2 ** 32 + 5)).encode()), 400, None),
            ("inline data: a cylinder without height_mm", post_raw(json.dumps(without_height()).encode()), 400, "data.containers.aluminum_cylinder.height_mm"),
            ("inline data: not an object", post_raw(json.dumps(dict(small_calibration(), data=[1, 2])).encode()), 400, "data"),
            ("unknown method", b"DELETE /api/v1/jobs/1 HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\nContent-Type: application/json\r\nConnection: close\r\n\r\n{}", 404, None),
            ("PUT with a chunked body", b"PUT /api/v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n5\r\nhello\r\n0\r\n\r\n", 411, None),
        ]
        n5xx = 0
        stored_before = self.server.get("/api/v1/jobs")[1]["total"]
        for name, raw, expected, field in cases:
            with self.subTest(case=name):
                status, body = raw_http(self.server.port, raw)
                if status >= 500:
                    n5xx += 1
                if expected is None:
                    self.assertIn(status, (0, 400, 431), (name, body[:200]))
                elif isinstance(expected, tuple):
                    self.assertIn(status, expected, (name, body[:300]))
                else:
                    self.assertEqual(status, expected, (name, body[:300]))
                if expected is not None and body:
                    answer = json.loads(body.decode("utf-8"))  # valid UTF-8 JSON whatever was sent
                    self.assertIn("error", answer, name)
                    if field is not None:
                        self.assertEqual(answer["error"].get("field"), field, (name, answer))
                    self.assertNotIn("root:", answer["error"]["rule"], name)  # no file content echoed
                self.assert_alive(name)
        self.assertEqual(n5xx, 0)
        self.assertEqual(self.server.get("/api/v1/jobs")[1]["total"], stored_before, "a refused job must not be stored")
        print(f"\n{len(cases)} bad requests, {n5xx} answered 5xx, server alive after each", file=sys.stderr)

    def test_paths_outside_the_roots_all_get_the_same_answer(self):
        """Whether a path outside the data roots exists is not told."""
        rules = set()
        for p in ["/etc/passwd", "/etc/no-such-file", "/dev/zero", "examples/paper/paper-maize-2020.json", "no/such/file"]:
            status, body = self.server.post("/api/v1/jobs", dict(small_calibration(), data=p))
            self.assertEqual(status, 400)
            rules.add(body["error"]["rule"])
        self.assertEqual(len(rules), 1, rules)

    def test_slow_header_connections_do_not_starve_the_api(self):
        socks = []
        try:
            for _ in range(40):
                s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
                s.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
                socks.append(s)
            for k in range(5):
                for s in socks:
                    try:
                        s.sendall(b"a")
                    except OSError:
                        pass
                self.assert_alive(f"40 slow-header connections, round {k}")
                time.sleep(0.3)
            # The header deadline (3 s here) closes them.
            time.sleep(3.5)
            closed = 0
            for s in socks:  # cut: the server answers 400 (or nothing) and closes
                try:
                    s.settimeout(2)
                    while s.recv(4096):
                        pass
                    closed += 1
                except OSError as e:
                    if not isinstance(e, socket.timeout):
                        closed += 1
            self.assertEqual(closed, len(socks), "slow connections must be cut at the header deadline")
        finally:
            for s in socks:
                s.close()
        self.assert_alive("after the slow connections")

    def test_event_streams_are_capped_and_do_not_starve_the_api(self):
        status, body = self.server.post("/api/v1/jobs", long_simulation())
        self.assertEqual(status, 201, body)
        job_id = body["id"]
        conns, statuses = [], []
        try:
            for _ in range(12):
                c = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=5)
                c.request("GET", f"/api/v1/jobs/{job_id}/events")
                r = c.getresponse()
                statuses.append(r.status)
                if r.status != 200:
                    r.read()
                conns.append(c)
            self.assertEqual(statuses.count(200), 4, statuses)  # --max-streams-per-client 4
            self.assertEqual(statuses.count(503), 8, statuses)
            self.assert_alive("12 event streams")
        finally:
            for c in conns:
                c.close()
        # Closed streams give their slots back.
        deadline = time.time() + 20
        while time.time() < deadline:
            c = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=5)
            c.request("GET", f"/api/v1/jobs/{job_id}/events")
            r = c.getresponse()
            c.close()
            if r.status == 200:
                break
            time.sleep(0.5)
        self.assertEqual(r.status, 200)
        self.server.post(f"/api/v1/jobs/{job_id}/cancel")
        self.server.wait(job_id, lambda j: j["state"] in TERMINAL, timeout=30)

    def test_the_queue_is_capped(self):
        ids = []
        try:
            statuses = []
            for seed in range(4):
                status, body = self.server.post("/api/v1/jobs", long_simulation(seed=seed + 10))
                statuses.append(status)
                if status == 201:
                    ids.append(body["id"])
                else:
                    self.assertEqual(body["error"]["field"], "(queue)", body)
                self.assert_alive(f"queue submission {seed}")
            self.assertIn(429, statuses)
        finally:
            for i in ids:
                self.server.post(f"/api/v1/jobs/{i}/cancel")
            for i in ids:
                self.server.wait(i, lambda j: j["state"] in TERMINAL, timeout=30)


class SandboxTest(unittest.TestCase):
    """A server with a data root: files inside it are read, nothing else is."""

    def test_data_root(self):
        with tempfile.TemporaryDirectory(prefix="demcal-root-") as tmp:
            root = os.path.join(tmp, "root")
            os.makedirs(os.path.join(root, "sets"))
            with open(os.path.join(root, "sets", "paper.json"), "w") as f:
                json.dump(load("examples/paper/paper-maize-2020.json"), f)
            with open(os.path.join(tmp, "outside.json"), "w") as f:
                json.dump(load("examples/paper/paper-maize-2020.json"), f)
            os.symlink(os.path.join(tmp, "outside.json"), os.path.join(root, "link-out.json"))
            os.symlink("/dev/zero", os.path.join(root, "zero"))
            os.mkfifo(os.path.join(root, "fifo"))
            with open(os.path.join(root, "big.json"), "wb") as f:
                f.write(b" " * (2 << 20))
            with open(os.path.join(root, "atoms.data"), "w") as f:
                f.write("LAMMPS data\n\n2 atoms\n\nAtoms\n\n1 1 0.008 1200 0 0 0.01\n2 secret text here\n")
            srv = Server(tmp, extra=["--data-root", root, "--max-file-mib", "1"]).start()
            try:
                job = small_calibration()
                status, body = srv.post("/api/v1/jobs", dict(job, data="sets/paper.json"))
                self.assertEqual(status, 201, body)
                srv.post(f"/api/v1/jobs/{body['id']}/cancel")
                for path, why in [("link-out.json", "link"), ("zero", "link"), ("fifo", "regular"), ("sets", "regular"),
                                  ("big.json", "larger"), ("../outside.json", ".."), (os.path.join(root, "sets/paper.json"), "absolute"),
                                  ("sets/../sets/paper.json", ".."), ("nothing.json", "no file")]:
                    status, body = srv.post("/api/v1/jobs", dict(job, data=path))
                    self.assertEqual(status, 400, (path, why, body))
                    self.assertEqual(body["error"]["field"], "data", body)
                    self.assertIn(why, body["error"]["rule"], (path, body))
                sim = small_simulation()
                sim["initial_state"] = {"lammps_data": "atoms.data", "species": "S"}
                status, body = srv.post("/api/v1/jobs", sim)
                self.assertEqual(status, 400, body)
                self.assertEqual(body["error"]["field"], "initial_state.lammps_data")
                self.assertNotIn("secret", body["error"]["rule"])  # names the line, never echoes it
                # Two seeds on the same spot: the run fails with a numerical fault, the server goes on.
                with open(os.path.join(root, "overlap.data"), "w") as f:
                    f.write("Atoms\n\n1 1 0.008 1200 0 0 0.02\n2 1 0.008 1200 0 0 0.02\n")
                sim["initial_state"] = {"lammps_data": "overlap.data", "species": "S"}
                status, body = srv.post("/api/v1/jobs", sim)
                self.assertEqual(status, 201, body)
                j = srv.wait(body["id"], lambda j: j["state"] in ("succeeded", "failed", "cancelled"), timeout=60)
                self.assertEqual(j["state"], "failed", j)
                self.assertIn("numerical fault", j["error"])
                self.assertEqual(srv.get("/api/v1/health")[0], 200)
            finally:
                srv.stop()


class TokenAndBrowserTest(unittest.TestCase):
    def test_token_rules(self):
        with tempfile.TemporaryDirectory(prefix="demcal-token-") as tmp:
            srv = Server(tmp, extra=["--token", "s3cret", "--token-for-reads"])
            srv.start_headers = {"Authorization": "Bearer s3cret"}
            srv.start()
            try:
                good = {"Authorization": "Bearer s3cret"}
                self.assertEqual(srv.request("GET", "/api/v1/jobs")[0], 401)
                self.assertEqual(srv.request("GET", "/api/v1/jobs", headers={"Authorization": "Bearer s3cre"})[0], 401)
                self.assertEqual(srv.request("GET", "/api/v1/jobs", headers={"Authorization": "Bearer s3cretX"})[0], 401)
                self.assertEqual(srv.request("GET", "/api/v1/jobs", headers=good)[0], 200)
                self.assertEqual(srv.request("POST", "/api/v1/jobs", body=small_simulation())[0], 401)
                status, body, _ = srv.request("POST", "/api/v1/jobs", body=small_simulation(count=60, max_s=0.5), headers=good)
                self.assertEqual(status, 201, body)
            finally:
                srv.stop()

    def test_same_origin_and_configured_cors(self):
        with tempfile.TemporaryDirectory(prefix="demcal-cors-") as tmp:
            srv = Server(tmp, extra=["--cors-origin", "http://tools.example"]).start()
            try:
                own = f"http://127.0.0.1:{srv.port}"
                status, body, _ = srv.request("POST", "/api/v1/jobs", body=small_simulation(count=60, max_s=0.5),
                                              headers={"Origin": own, "Host": f"127.0.0.1:{srv.port}"})
                self.assertEqual(status, 201, body)
                status, _, headers = srv.request("GET", "/api/v1/jobs", headers={"Origin": "http://tools.example"})
                self.assertEqual(status, 200)
                self.assertEqual(headers.get("Access-Control-Allow-Origin"), "http://tools.example")
                status, _, headers = srv.request("GET", "/api/v1/jobs", headers={"Origin": "http://other.example"})
                self.assertEqual(status, 403)
                self.assertIsNone(headers.get("Access-Control-Allow-Origin"))
            finally:
                srv.stop()


class StoreStartTest(unittest.TestCase):
    def test_second_server_on_the_same_database_is_refused_at_start(self):
        with tempfile.TemporaryDirectory(prefix="demcal-two-") as tmp:
            first = Server(tmp).start()
            try:
                second = subprocess.run([BIN, "serve", "--port", str(first.port + 1), "--db", first.db],
                                        cwd=ROOT, capture_output=True, text=True, timeout=20)
                self.assertNotEqual(second.returncode, 0)
                self.assertIn("another demcal serve", second.stderr)
                self.assertEqual(first.get("/api/v1/health")[0], 200)
            finally:
                first.stop()

    def test_a_broken_queued_row_fails_that_job_only(self):
        with tempfile.TemporaryDirectory(prefix="demcal-broken-") as tmp:
            srv = Server(tmp).start()
            status, body = srv.post("/api/v1/jobs", small_simulation(count=60, max_s=0.5))
            self.assertEqual(status, 201)
            srv.wait(body["id"], lambda j: j["state"] in TERMINAL, timeout=60)
            srv.stop()
            with sqlite3.connect(srv.db) as db:
                db.execute("INSERT INTO jobs (kind, name, state, document, created_at, out_dir) "
                           "VALUES ('simulate', 'broken', 'queued', '{not json', '2026-01-01T00:00:00Z', ?)",
                           (os.path.join(tmp, "jobs", "x"),))
                broken = db.execute("SELECT MAX(id) FROM jobs").fetchone()[0]
            srv.start()
            try:
                j = srv.wait(broken, lambda j: j["state"] in TERMINAL, timeout=30)
                self.assertEqual(j["state"], "failed")
                self.assertIn("not valid JSON", j["error"])
                status, body = srv.post("/api/v1/jobs", small_simulation(count=60, max_s=0.5))
                self.assertEqual(status, 201)
                self.assertEqual(srv.wait(body["id"], lambda j: j["state"] in TERMINAL, timeout=60)["state"], "succeeded")
            finally:
                srv.stop()

    def test_a_job_that_keeps_crashing_the_server_is_failed_after_max_attempts(self):
        with tempfile.TemporaryDirectory(prefix="demcal-crash-") as tmp:
            srv = Server(tmp, extra=["--max-attempts", "2"]).start()
            status, body = srv.post("/api/v1/jobs", long_simulation())
            self.assertEqual(status, 201)
            jid = body["id"]
            for attempt in range(2):
                srv.wait(jid, lambda j: j["state"] == "running", timeout=30)
                srv.kill9()
                srv.start()
            try:
                j = srv.wait(jid, lambda j: j["state"] in TERMINAL, timeout=30)
                self.assertEqual(j["state"], "failed")
                self.assertIn("--max-attempts", j["error"])
                self.assertEqual(srv.get("/api/v1/health")[1]["status"], "ok")
            finally:
                srv.stop()


if __name__ == "__main__":
    unittest.main()
