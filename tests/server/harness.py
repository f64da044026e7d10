"""A real `traverse serve` on an ephemeral port, and plain HTTP to it (no mocks).

Every test gets its own data directory; the server is the executable the build produced
(TRAVERSE_BIN), started as a child process and stopped with SIGTERM (or killed with -9).
"""
import base64
import gzip
import http.client
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest
import urllib.parse

BIN = os.environ.get("TRAVERSE_BIN", "traverse")
SOURCE = os.environ.get("TRAVERSE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def shared_data():
    """../shared/data beside the checkout, or TRAVERSE_DATA; None when absent."""
    env = os.environ.get("TRAVERSE_DATA")
    if env:
        return env if os.path.isdir(env) else None
    p = os.path.join(SOURCE, "..", "shared", "data")
    return os.path.realpath(p) if os.path.isdir(p) else None


def run(*args, check=True):
    p = subprocess.run([BIN, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"traverse {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def simulate(scenario, directory, *extra):
    out = os.path.join(directory, f"{scenario}.session.json")
    run("simulate", scenario, "-o", out, *extra)
    with open(out, "rb") as f:
        return f.read()


class Server:
    def __init__(self, data_dir, *args, env=None, log_dir=None):
        self.data_dir = data_dir
        self.args = list(args)
        self.env = dict(os.environ, **(env or {}))
        self.proc = None
        self.port = None
        # Beside the data directory unless that is a disk the test fills.
        self.log_path = os.path.join(log_dir or os.path.join(data_dir, ".."),
                                     os.path.basename(data_dir) + ".log")

    def start(self):
        os.makedirs(self.data_dir, exist_ok=True)
        self.log = open(self.log_path, "ab")
        self.proc = subprocess.Popen(
            [BIN, "serve", "--data", self.data_dir, "--listen", "127.0.0.1:0", *self.args],
            stdout=subprocess.PIPE, stderr=self.log, env=self.env)
        deadline = time.time() + 30
        while time.time() < deadline:
            line = self.proc.stdout.readline().decode()
            if not line:
                break
            if line.startswith("Traverse is listening on "):
                url = line.split()[4]
                self.port = int(url.rsplit(":", 1)[1])
                return self
            self.stdout_lines = getattr(self, "stdout_lines", []) + [line]
        raise AssertionError("the server did not start: " + self.read_log())

    def read_log(self):
        with open(self.log_path, "rb") as f:
            return f.read().decode(errors="replace")

    def stop(self, sig=signal.SIGTERM, timeout=30):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                raise AssertionError("the server did not stop within %d s" % timeout)
        code = self.proc.returncode if self.proc else None
        if self.proc and self.proc.stdout:
            self.proc.stdout.close()
        if hasattr(self, "log"):
            self.log.close()
        return code

    def request(self, method, path, body=None, headers=None, token=None, timeout=60):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        h = dict(headers or {})
        if token:
            h["Authorization"] = "Bearer " + token
        if isinstance(body, str):
            body = body.encode()
        conn.request(method, path, body=body, headers=h)
        r = conn.getresponse()
        data = r.read()
        conn.close()
        return Response(r.status, dict((k.lower(), v) for k, v in r.getheaders()), data)

    def wait_done(self, session_id, token, timeout=120):
        deadline = time.time() + timeout
        while time.time() < deadline:
            r = self.request("GET", f"/api/v1/sessions/{session_id}", token=token)
            if r.status == 200 and r.json()["status"] in ("done", "failed"):
                return r.json()
            time.sleep(0.05)
        raise AssertionError(f"session {session_id} not finished in {timeout} s: {r.body[:300]}")


class Response:
    def __init__(self, status, headers, body):
        self.status, self.headers, self.body = status, headers, body

    def json(self):
        return json.loads(self.body)

    def __repr__(self):
        return f"<{self.status} {self.body[:200]!r}>"


def basic(token, user="qgis"):
    return "Basic " + base64.b64encode(f"{user}:{token}".encode()).decode()


class ServerTest(unittest.TestCase):
    """A fresh data directory with one token of each role, and a server on it."""
    server_args = ()

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="traverse-test-")
        self.data = os.path.join(self.tmp, "data")
        self.tokens = {}
        for role in ("device", "reader", "admin"):
            out = run("token", "create", "--data", self.data, "--name", role + "-1", "--role", role)
            self.tokens[role] = out.stdout.strip().splitlines()[-1]
        self.server = Server(self.data, *self.server_args).start()

    def tearDown(self):
        if self.server.proc and self.server.proc.poll() is None:
            self.server.stop()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def upload(self, body, token=None, content_type="application/json", query="", headers=None):
        h = {"Content-Type": content_type, **(headers or {})}
        return self.server.request("POST", "/api/v1/sessions" + query, body, h,
                                   token=token or self.tokens["device"])

    def raw_files(self):
        root = os.path.join(self.data, "raw")
        found = []
        for d, _, files in os.walk(root):
            found += [os.path.join(d, f) for f in files if not f.startswith(".")]
        return found
