"""A real demcal server on a loopback port for the API and browser tests.

The server runs from the repository root (so the jobs' relative data paths resolve as in the
examples) with its own SQLite file and job folder in a temporary directory.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.abspath(os.environ.get("DEMCAL_BIN", os.path.join(ROOT, "build", "demcal")))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    def __init__(self, workdir, port=None, extra=()):
        self.workdir = workdir
        self.port = port or free_port()
        self.port_chosen = port is None  # another free port may be taken if this one is gone
        self.db = os.path.join(workdir, "demcal.db")
        self.extra = list(extra)
        self.proc = None
        self.log = os.path.join(workdir, "server.log")
        self.start_headers = {}  # sent with the start-up health check (a server that wants the token on reads)

    @property
    def url(self):
        return f"http://127.0.0.1:{self.port}"

    start_timeout = 20  # seconds

    def command(self):
        return [BIN, "serve", "--port", str(self.port), "--db", self.db, "--jobs-dir", os.path.join(self.workdir, "jobs"),
                *self.extra]

    def start(self):
        # The answer on the port counts only once this server's own log says it holds the port:
        # the free port was chosen before the server bound it, and a test beside this one may
        # have bound it in between (its server would answer the health check). Then another
        # free port is taken.
        for _ in range(5):
            offset = os.path.getsize(self.log) if os.path.exists(self.log) else 0
            with open(self.log, "a") as logf:
                self.proc = subprocess.Popen(self.command(), cwd=ROOT, stdout=logf, stderr=subprocess.STDOUT)
            deadline = time.time() + self.start_timeout
            while time.time() < deadline:
                with open(self.log) as f:
                    f.seek(offset)
                    own = f.read()
                if self.proc.poll() is not None:
                    if "cannot listen on" in own and self.port_chosen:
                        self.port = free_port()
                        break
                    raise RuntimeError("server exited: " + open(self.log).read())
                try:
                    if "demcal serving http://" in own and \
                            self.request("GET", "/api/v1/health", headers=dict(self.start_headers))[0] == 200:
                        return self
                except OSError:
                    pass
                time.sleep(0.05)
            else:
                raise RuntimeError(f"the server did not answer within {self.start_timeout} s: " + open(self.log).read())
        raise RuntimeError("no free port held after five tries")

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(10)

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                return self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode if self.proc else None

    def request(self, method, path, body=None, headers=None, raw=None):
        data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
        if method == "POST" and data is None:
            data = b""
        req = urllib.request.Request(self.url + path, data=data, method=method, headers=headers or {})
        if data is not None:
            req.add_header("Content-Type", "application/json")
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                text = r.read().decode()
                return r.status, (json.loads(text) if r.headers.get_content_type() == "application/json" else text), r.headers
        except urllib.error.HTTPError as e:
            text = e.read().decode()
            try:
                return e.code, json.loads(text), e.headers
            except ValueError:
                return e.code, text, e.headers

    def get(self, path):
        s, b, _ = self.request("GET", path)
        return s, b

    def post(self, path, body=None, raw=None, headers=None):
        s, b, _ = self.request("POST", path, body=body, raw=raw, headers=headers)
        return s, b

    def job(self, job_id):
        return self.get(f"/api/v1/jobs/{job_id}")[1]

    def wait(self, job_id, predicate, timeout=300, poll=0.1):
        deadline = time.time() + timeout
        while time.time() < deadline:
            j = self.job(job_id)
            if predicate(j):
                return j
            time.sleep(poll)
        raise AssertionError(f"job {job_id} did not reach the condition in {timeout} s: {self.job(job_id)}")

    def events(self, job_id, timeout=300):
        """Reads the job's server-sent events until 'end'; returns [(event, data)]."""
        out = []
        req = urllib.request.Request(self.url + f"/api/v1/jobs/{job_id}/events")
        with urllib.request.urlopen(req, timeout=timeout) as r:
            event, data = None, []
            for raw in r:
                line = raw.decode().rstrip("\n")
                if line.startswith("event: "):
                    event = line[7:]
                elif line.startswith("data: "):
                    data.append(line[6:])
                elif line == "" and event:
                    out.append((event, json.loads("\n".join(data))))
                    if event == "end":
                        return out
                    event, data = None, []
        return out


def load(path):
    with open(os.path.join(ROOT, path)) as f:
        return json.load(f)


def small_simulation(count=60, max_s=3.0, seed=1, stiffness_scale=0.01):
    """The paper's S-Al job at 1/100 of the stiffness with a handful of spheres."""
    job = load("examples/paper/S-Al.json")
    job["name"] = f"S-Al, {count} spheres, G x {stiffness_scale:g}"
    job["composition"] = {"S": count}
    job["seed"] = seed
    job["time"] = {"rayleigh_fraction": 0.2, "stiffness_scale": stiffness_scale, "max_s": max_s}
    return job


def long_simulation(seed=1):
    """A job still running seconds after it starts, however fast the machine: the whole S-Al pile
    (845 spheres) at the paper's stiffness, about 24 s of one core on the reference machine (the
    small piles settle in under a second there, before a test can catch them running)."""
    return small_simulation(count=845, max_s=60, seed=seed, stiffness_scale=1.0)


def small_calibration():
    """A DEM calibration of a few dozen small piles, its data set sent inline (as submit.sh does)."""
    job = load("tests/api/tiny_calibration.json")
    job["data"] = load(os.path.normpath(os.path.join("tests/api", job["data"])))
    return job


def reference_result(workdir, job, poll=0.5):
    """Runs `job` to the end on a fresh server in `workdir` and returns its result document."""
    ref = Server(workdir).start()
    try:
        rid = ref.post("/api/v1/jobs", job)[1]["id"]
        rj = ref.wait(rid, lambda j: j["state"] in ("succeeded", "failed", "cancelled"), timeout=600, poll=poll)
        if rj["state"] != "succeeded":
            raise AssertionError(f"the reference job did not succeed: {rj}")
        return ref.get(f"/api/v1/jobs/{rid}/result")[1]
    finally:
        ref.stop()
