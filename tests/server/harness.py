"""A real `traverse serve` on an ephemeral port, and plain HTTP to it (no mocks).

Every test gets its own data directory; the server is the executable the build produced
(TRAVERSE_BIN), started as a child process and stopped with SIGTERM (or killed with -9).

The store is the GeoPackage in the data directory, or with TRAVERSE_TEST_STORE=postgres a fresh
PostgreSQL database per test on the cluster ctest started (TRAVERSE_TEST_PG_DIR, the fixture
`postgres`): `traverse serve --store URI`, and TRAVERSE_STORE for the token command and for a
server a test starts again. Without a cluster those runs skip, saying why. A test about the
GeoPackage file itself is marked @gpkg_only.
"""
import base64
import gzip
import itertools
import http.client
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.parse

BIN = os.environ.get("TRAVERSE_BIN", "traverse")
SOURCE = os.environ.get("TRAVERSE_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import pg_cluster  # noqa: E402  (tests/pg_cluster.py)

# "gpkg" (the default) or "postgres": the backend every ServerTest runs on.
BACKEND = os.environ.get("TRAVERSE_TEST_STORE", "gpkg")
if BACKEND not in ("gpkg", "postgres"):
    raise SystemExit(f"TRAVERSE_TEST_STORE: expected gpkg or postgres, found {BACKEND!r}")
POSTGRES = BACKEND == "postgres"
# ctest's SKIP_REGULAR_EXPRESSION for the PostgreSQL registrations (tests/CMakeLists.txt).
PG_UNAVAILABLE = "PostgreSQL unavailable"


def pg_admin_uri():
    """The admin URI of the cluster ctest started; unittest.SkipTest saying why when none."""
    why = pg_cluster.unavailable()
    directory = os.environ.get("TRAVERSE_TEST_PG_DIR")
    if not why and not directory:
        why = "TRAVERSE_TEST_PG_DIR is not set (ctest sets it; or run tests/pg_cluster.py start DIR)"
    uri_file = os.path.join(directory or "", "uri")
    if not why and not os.path.exists(uri_file):
        why = f"no cluster at {directory} (the ctest fixture postgres.start did not run)"
    if why:
        print(f"{PG_UNAVAILABLE}: {why}", flush=True)
        raise unittest.SkipTest(f"{PG_UNAVAILABLE}: {why}")
    with open(uri_file) as f:
        return f.read().strip()


_databases = itertools.count()


def fresh_database():
    """A new, empty PostgreSQL database (PostGIS installed) for one server; returns its URI."""
    name = f"traverse_{os.getpid()}_{next(_databases)}"
    return pg_cluster.create_database(pg_admin_uri(), name)


def drop_database(uri):
    admin = pg_admin_uri()
    name = uri.rsplit("/", 1)[1]
    subprocess.run(["psql", "-X", "-q", admin, "-c", f"DROP DATABASE IF EXISTS {name} WITH (FORCE)"],
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def psql(uri, sql):
    """Rows of a query as lists of text (psql's unaligned output)."""
    p = subprocess.run(["psql", "-X", "-At", "-F", "\t", "-v", "ON_ERROR_STOP=1", uri, "-c", sql],
                       capture_output=True, text=True, env=dict(os.environ, PGTZ="UTC"))
    if p.returncode != 0:
        raise AssertionError(f"psql {sql!r}: {p.stderr}")
    return [line.split("\t") for line in p.stdout.splitlines()]


def gpkg_only(why):
    """For a test about the GeoPackage file (or the data directory it lives in) itself."""
    return unittest.skipIf(POSTGRES, "GeoPackage only: " + why)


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


class Endpoint:
    """Plain HTTP to 127.0.0.1:port (a server, or a load balancer in front of several)."""
    port = None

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


class Server(Endpoint):
    """`store`: a PostgreSQL URI (--store); None: the data directory's GeoPackage, or the store
    TRAVERSE_STORE names (a ServerTest on PostgreSQL sets it)."""

    def __init__(self, data_dir, *args, env=None, log_dir=None, store=None):
        self.data_dir = data_dir
        self.args = list(args) + (["--store", store] if store else [])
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
    """A fresh data directory (and on PostgreSQL a fresh database) with one token of each role,
    and a server on it."""
    server_args = ()

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="traverse-test-")
        self.data = os.path.join(self.tmp, "data")
        self.store_uri = None
        if POSTGRES:
            self.store_uri = fresh_database()
            self.addCleanup(drop_database, self.store_uri)
            # The token command and any server the test starts again find it here.
            os.environ["TRAVERSE_STORE"] = self.store_uri
            self.addCleanup(os.environ.pop, "TRAVERSE_STORE", None)
        self.tokens = {}
        for role in ("device", "reader", "admin"):
            out = run("token", "create", *self.store_args(), "--name", role + "-1", "--role", role)
            self.tokens[role] = out.stdout.strip().splitlines()[-1]
        self.server = Server(self.data, *self.server_args, store=self.store_uri).start()

    def tearDown(self):
        if self.server.proc and self.server.proc.poll() is None:
            self.server.stop()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def upload(self, body, token=None, content_type="application/json", query="", headers=None):
        h = {"Content-Type": content_type, **(headers or {})}
        return self.server.request("POST", "/api/v1/sessions" + query, body, h,
                                   token=token or self.tokens["device"])

    def store_args(self):
        """What names this test's store to the token command."""
        return ["--store", self.store_uri] if self.store_uri else ["--data", self.data]

    def gdal_store(self):
        """The store as GDAL opens it (ogrinfo): the GeoPackage file, or PG:URI."""
        return "PG:" + self.store_uri if self.store_uri else os.path.join(self.data, "traverse.gpkg")

    def query(self, sql):
        """Rows of an SQL query on the store (every value as text), the same on both backends."""
        if self.store_uri:
            return [tuple(row) for row in psql(self.store_uri, sql)]
        import sqlite3
        con = sqlite3.connect(os.path.join(self.data, "traverse.gpkg"))
        try:
            return [tuple("" if v is None else str(v) for v in row) for row in con.execute(sql)]
        finally:
            con.close()

    def raw_files(self):
        """The raw uploads kept: files under DATA/raw, or on PostgreSQL the rows of raw_uploads
        (their SHA-256, which is also a file's name)."""
        if self.store_uri:
            return [row[0] for row in psql(self.store_uri, "SELECT sha256 FROM raw_uploads")]
        root = os.path.join(self.data, "raw")
        found = []
        for d, _, files in os.walk(root):
            found += [os.path.join(d, f) for f in files if not f.startswith(".")]
        return found
