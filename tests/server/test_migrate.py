"""traverse migrate: a GeoPackage store made by the real server (sessions done and failed, a live
push session with its messages, tokens, raw uploads) copied into a fresh PostgreSQL database;
the copy checked by migrate itself, then served by `traverse serve --store` and compared answer
for answer with the GeoPackage's server. The refusals: a target that holds a store, a source
that is not a GeoPackage."""
import json
import os
import subprocess
import unittest
import uuid

from harness import BIN, Server, ServerTest, run, simulate
from test_push import simulate_as

PG_DIR = os.environ.get("TRAVERSE_TEST_PG_DIR", "")


def admin_uri():
    try:
        with open(os.path.join(PG_DIR, "uri")) as f:
            return f.readline().strip() or None
    except OSError:
        return None


def fresh_database():
    """A new database with PostGIS on the test cluster; its URI, with a password in it that must
    never be printed (the cluster trusts local connections, so libpq sends it unused)."""
    admin = admin_uri()
    name = "m_" + uuid.uuid4().hex[:16]
    subprocess.run(["psql", "-X", "-q", "-v", "ON_ERROR_STOP=1", admin, "-c",
                    f"CREATE DATABASE {name} TEMPLATE traverse_template"], check=True,
                   stdout=subprocess.DEVNULL)
    base = admin.rsplit("/", 1)[0].replace("postgres@", "postgres:s3cret-pw@", 1)
    return base + "/" + name


def serves_store_option():
    p = subprocess.run([BIN, "serve", "--help"], capture_output=True, text=True)
    return "--store" in p.stdout


@unittest.skipUnless(admin_uri(), "no PostgreSQL test cluster (TRAVERSE_TEST_PG_DIR)")
class Migrate(ServerTest):
    # Both servers make their links from the same public URL, so that answers compare whole.
    public = ("--public-url", "http://traverse.example:8080")
    server_args = ("--push-idle-s", "600", *public)

    def push(self, message):
        r = self.server.request("POST", "/api/v1/push/sensorlogger", message,
                                {"Content-Type": "application/json"}, token=self.tokens["device"])
        self.assertEqual(r.status, 200, r)
        return r.json()["session_id"]

    def fill(self):
        """Sessions done, failed and live, as the server makes them."""
        done = self.upload(simulate("loop", self.tmp))
        self.assertEqual(done.status, 201, done)
        self.done = done.json()["id"]
        self.assertEqual(self.server.wait_done(self.done, self.tokens["reader"])["status"], "done")
        # A push session its messages cannot make (a gyroscope at 40 rad/s) fails at finish.
        for line in simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()[:20]:
            m = json.loads(line)
            m["sessionId"] = "spinning"
            for p in m["payload"]:
                if p["name"] == "gyroscope":
                    p["values"] = {"x": 40.0, "y": 0.0, "z": 0.0}
            self.failed = self.push(json.dumps(m))
        f = self.server.request("POST", "/api/v1/push/sensorlogger/spinning/finish", b"",
                                token=self.tokens["device"])
        self.assertIn(f.status, (200, 202), f)
        self.assertEqual(self.server.wait_done(self.failed, self.tokens["reader"])["status"], "failed")
        # A live push session: half its messages, not finished.
        lines = simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()
        for line in lines[: len(lines) // 2]:
            self.live = self.push(line)
        self.assertEqual(self.get(f"/api/v1/sessions/{self.live}")["status"], "live")

    def get(self, path, server=None, token=None):
        r = (server or self.server).request("GET", path, token=token or self.tokens["reader"])
        self.assertEqual(r.status, 200, r)
        return r.json()

    def migrate(self, *args):
        return subprocess.run([BIN, "migrate", *args], capture_output=True, text=True)

    def test_the_copy_serves_the_same_answers(self):
        self.fill()
        # The answers of the GeoPackage's server, then it stops (migrate copies a quiet store).
        paths = ["/api/v1/sessions", f"/api/v1/sessions/{self.done}",
                 f"/api/v1/sessions/{self.failed}", f"/api/v1/sessions/{self.live}",
                 f"/api/v1/sessions/{self.done}/trajectory",
                 f"/api/v1/sessions/{self.live}/trajectory",
                 "/ogc/collections/steps/items?limit=50&offset=20",
                 "/ogc/collections/trajectories/items"]
        before = {p: self.server.request("GET", p, token=self.tokens["reader"]) for p in paths}
        for p, r in before.items():
            self.assertEqual(r.status, 200, (p, r))
        self.server.stop()

        uri = fresh_database()
        out = self.migrate("--from", os.path.join(self.data, "traverse.gpkg"), "--to", uri)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assertNotIn("s3cret-pw", out.stdout + out.stderr)
        self.assertIn("postgres:***@", out.stdout)
        counts = {}
        for line in out.stdout.splitlines():
            parts = line.split()
            if len(parts) == 3 and parts[1].isdigit() and parts[2].isdigit():
                counts[parts[0]] = (int(parts[1]), int(parts[2]))
        self.assertEqual(counts["sessions"], (3, 3), out.stdout)
        self.assertEqual(counts["tokens"], (3, 3), out.stdout)
        self.assertGreater(counts["steps"][0], 100, out.stdout)
        self.assertEqual(counts["steps"][0], counts["steps"][1])
        self.assertGreater(counts["push_messages"][0], 10, out.stdout)
        self.assertEqual(counts["raw_uploads"][0], len(self.raw_files()))
        self.assertIn("is the same as", out.stdout)

        # Checked again later, on its own.
        again = self.migrate("--check", "--from", self.data, "--to", uri)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)

        # A second copy into the same database is refused, and changes nothing.
        twice = self.migrate("--from", self.data, "--to", uri)
        self.assertEqual(twice.returncode, 2, twice.stdout + twice.stderr)
        self.assertIn("already holds a Traverse store", twice.stderr)
        self.assertNotIn("s3cret-pw", twice.stdout + twice.stderr)

        if not serves_store_option():
            self.skipTest("traverse serve --store has not landed: the copy is checked by migrate "
                          "only, not yet served")
        copy = Server(os.path.join(self.tmp, "copy-data"), "--store", uri, *self.public).start()
        try:
            for p, r in before.items():
                after = copy.request("GET", p, token=self.tokens["reader"])
                self.assertEqual(after.status, 200, (p, after))
                a, b = r.json(), after.json()
                a.pop("timeStamp", None), b.pop("timeStamp", None)  # when it was answered
                self.assertEqual(b, a, p)
            # Every token still authenticates on the copy: the device token may push on.
            lines = simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()
            r = copy.request("POST", "/api/v1/push/sensorlogger", lines[len(lines) // 2],
                             {"Content-Type": "application/json"}, token=self.tokens["device"])
            self.assertEqual(r.status, 200, r)
            self.assertEqual(r.json()["session_id"], self.live)
            self.assertEqual(copy.request("GET", "/api/v1/sessions", token="not-a-token").status, 401)
        finally:
            copy.stop()

    def test_refuses_what_is_not_a_geopackage(self):
        self.server.stop()
        notes = os.path.join(self.tmp, "notes.gpkg")
        with open(notes, "w") as f:
            f.write("my notes, not a database\n")
        out = self.migrate("--from", notes, "--to", fresh_database())
        self.assertEqual(out.returncode, 2, out.stdout + out.stderr)
        self.assertIn("is not a Traverse store: not an SQLite database", out.stderr)
        out = self.migrate("--from", self.data, "--to", os.path.join(self.tmp, "elsewhere"))
        self.assertEqual(out.returncode, 2)
        self.assertIn("--to: expected a postgresql://", out.stderr)

    def test_help_says_what_it_copies_refuses_and_how_to_check(self):
        out = run("migrate", "--help").stdout
        for words in ("What it copies", "What it refuses", "How to check the result",
                      "SHA-256", "one transaction", "--check"):
            self.assertIn(words, out)


if __name__ == "__main__":
    unittest.main()
