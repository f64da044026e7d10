"""Bad input and faults: every refusal is precise, the server stays up, nothing is half-stored,
and kill -9 at any moment loses no acknowledged upload."""
import json
import os
import signal
import socket
import sqlite3
import time
import unittest

from harness import (POSTGRES, Server, ServerTest, fresh_database, drop_database, gpkg_only, run,
                     simulate)


class Refusals(ServerTest):
    server_args = ("--max-upload-mb", "20", "--request-timeout-s", "1")

    def assert_nothing_stored(self):
        lst = self.server.request("GET", "/api/v1/sessions", token=self.tokens["reader"]).json()
        self.assertEqual(lst["sessions"], [])
        self.assertEqual(self.raw_files(), [])

    def assert_problem(self, r, status, *words):
        self.assertEqual(r.status, status, r)
        self.assertEqual(r.headers["content-type"], "application/problem+json")
        p = r.json()
        self.assertEqual(p["status"], status)
        for w in words:
            self.assertIn(w, p["detail"])

    def test_tokens_and_roles(self):
        body = simulate("straight", self.tmp)
        self.assert_problem(self.upload(body, token="trv_nonsense"), 401, "not known")
        r = self.server.request("POST", "/api/v1/sessions", body, {"Content-Type": "application/json"})
        self.assert_problem(r, 401, "token")
        self.assertIn("www-authenticate", r.headers)
        self.assert_problem(self.upload(body, token=self.tokens["reader"]), 403, "reader")
        r = self.server.request("GET", "/api/v1/sessions", token=self.tokens["device"])
        self.assert_problem(r, 403, "device")
        self.assert_problem(self.server.request("GET", "/api/v1/sessions"), 401, "token")
        self.assert_nothing_stored()
        # Revoked at once, with the server running.
        run("token", "revoke", *self.store_args(), "reader-1")
        self.assert_problem(self.server.request("GET", "/api/v1/sessions", token=self.tokens["reader"]), 401)

    @gpkg_only("a data directory without a GeoPackage")
    def test_a_mistyped_data_directory_is_named(self):
        # A mistyped data directory is said, not created empty and listed as having no tokens.
        typo = os.path.join(self.tmp, "traverse-dta")
        for action in (("list",), ("revoke", "reader-1")):
            p = run("token", *action, "--data", typo, check=False)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("no Traverse data directory", p.stderr)
        self.assertFalse(os.path.exists(typo))

    def test_malformed_and_truncated(self):
        body = simulate("straight", self.tmp)
        self.assert_problem(self.upload(body[: len(body) // 2]), 400, "line")
        self.assert_problem(self.upload(b'{"format": "traverse-session/1", "streams": 5}'), 400, "streams")
        self.assert_problem(self.upload(b"\x00\x01garbage"), 400)
        self.assert_problem(self.upload(b""), 400, "empty")
        self.assert_problem(self.upload(body, query="?format=xml"), 400, "format")
        self.assert_nothing_stored()

    def test_cannot_be_reconstructed(self):
        doc = json.loads(simulate("straight", self.tmp))
        no_acc = dict(doc)
        no_acc["streams"] = {k: v for k, v in doc["streams"].items() if k != "accelerometer"}
        r = self.upload(json.dumps(no_acc))
        self.assertIn(r.status, (400, 422), r)
        self.assertIn("accelerometer", r.json()["detail"])
        backwards = json.loads(json.dumps(doc))
        t = backwards["streams"]["accelerometer"]["t"]
        backwards["streams"]["accelerometer"]["t"] = [t[-1] - x for x in t]
        self.assert_problem(self.upload(json.dumps(backwards)), 422, "accelerometer")
        self.assert_nothing_stored()

    def test_too_large_refused_without_reading_the_body(self):
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
        s.sendall(b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  b"Authorization: Bearer " + self.tokens["device"].encode() +
                  b"\r\nContent-Length: 500000000\r\n\r\n")
        t0 = time.time()
        answer = b""
        while part := s.recv(65536):  # the server shuts its side once it has answered
            answer += part
        s.close()
        answer = answer.decode()
        self.assertTrue(answer.startswith("HTTP/1.1 413"), answer[:100])
        self.assertIn("the body is 500000000 bytes", answer)
        self.assertLess(time.time() - t0, 5)
        # Chunked (no length announced): read up to the limit, then refused.
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
        s.sendall(b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n"
                  b"Authorization: Bearer " + self.tokens["device"].encode() + b"\r\n\r\n")
        chunk = b"%x\r\n" % (1 << 20) + b"x" * (1 << 20) + b"\r\n"
        try:
            for _ in range(30):
                s.sendall(chunk)
        except (BrokenPipeError, ConnectionResetError):
            pass
        answer = s.recv(65536).decode(errors="replace")
        s.close()
        self.assertTrue(answer.startswith("HTTP/1.1 413"), answer[:100])
        self.assert_nothing_stored()
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)

    def test_stalled_clients_time_out(self):
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
        # (With a token: one without is refused before its body is waited for.)
        s.sendall(b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nContent-Length: 1000\r\n"
                  b"Authorization: Bearer " + self.tokens["device"].encode() + b"\r\n\r\n{\"a\":")
        t0 = time.time()
        answer = s.recv(65536).decode()
        waited = time.time() - t0
        s.close()
        self.assertTrue(answer.startswith("HTTP/1.1 408"), answer[:100])
        self.assertIn("paused for more than 1 s", answer)
        self.assertLess(waited, 5)
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
        s.sendall(b"GET /healthz HTTP/1.1\r\nHo")  # headers never finished
        t0 = time.time()
        answer = s.recv(65536).decode()
        self.assertLess(time.time() - t0, 5)
        s.close()
        self.assertTrue(answer.startswith("HTTP/1.1 408"), answer[:100])
        self.assertIn("headers did not arrive within 1 s", answer)
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)
        self.assert_nothing_stored()

    @gpkg_only("a traverse.gpkg that is not an SQLite database")
    def test_a_store_that_is_not_a_database_is_named(self):
        other = os.path.join(self.tmp, "other")
        run("token", "create", "--data", other, "--name", "a", "--role", "admin")
        for f in os.listdir(other):
            if f.startswith("traverse.gpkg-"):
                os.remove(os.path.join(other, f))
        with open(os.path.join(other, "traverse.gpkg"), "wb") as f:
            f.write(b"not a GeoPackage at all\n" * 100)
        p = run("token", "list", "--data", other, check=False)
        self.assertEqual(p.returncode, 1, p.stderr)
        self.assertIn(os.path.join(other, "traverse.gpkg") + ": sqlite: file is not a database",
                      p.stderr)

    def test_unknown_paths_and_methods(self):
        self.assert_problem(self.server.request("GET", "/api/v1/nothing", token=self.tokens["reader"]), 404)
        self.assert_problem(self.server.request("PUT", "/api/v1/sessions", token=self.tokens["admin"]), 405)
        self.assert_problem(self.server.request("GET", "/api/v1/sessions/ffff", token=self.tokens["reader"]), 404, "ffff")


class SlowClients(ServerTest):
    server_args = ("--request-timeout-s", "1")

    def test_slow_but_steady_body_is_read(self):
        """The body timeout (1 s here) is on each pause: a body that takes 2 s in all arrives."""
        body = simulate("straight", self.tmp)
        pieces = [body[i * len(body) // 5:(i + 1) * len(body) // 5] for i in range(5)]
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=30)
        s.sendall(b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  b"Authorization: Bearer " + self.tokens["device"].encode() +
                  b"\r\nConnection: close\r\nContent-Length: %d\r\n\r\n" % len(body))
        t0 = time.time()
        for piece in pieces:
            time.sleep(0.45)
            s.sendall(piece)
        answer = b""
        while chunk := s.recv(65536):
            answer += chunk
        s.close()
        self.assertGreater(time.time() - t0, 2)
        self.assertTrue(answer.startswith(b"HTTP/1.1 20"), answer[:300])


class OutOfDescriptors(ServerTest):
    server_args = ("--request-timeout-s", "1")

    def test_a_full_descriptor_table_does_not_spin(self):
        """More idle clients than the server may open files: it stops accepting without burning
        a core, says so once, and serves again as the header timeout frees descriptors."""
        import resource
        import subprocess
        libs = subprocess.run(["ldd", self.server.proc.args[0]], capture_output=True, text=True)
        if "libubsan" in libs.stdout:
            # UBSan checks a vptr by probing memory through a pipe, which it cannot open with no
            # descriptor left: it reports the error_category Boost consults as invalid and halts.
            self.skipTest("a sanitizer build cannot run out of descriptors (UBSan needs a pipe)")
        pid = self.server.proc.pid
        resource.prlimit(pid, resource.RLIMIT_NOFILE, (64, 64))

        def cpu_s():
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

        idle = [socket.create_connection(("127.0.0.1", self.server.port), timeout=5)
                for _ in range(150)]
        try:
            time.sleep(0.5)
            before = cpu_s()
            time.sleep(2)
            self.assertLess(cpu_s() - before, 0.5)  # it was a whole core per second
            self.assertIn("cannot accept connections: Too many open files", self.server.read_log())
        finally:
            for s in idle:
                s.close()
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                if self.server.request("GET", "/healthz", timeout=2).status == 200:
                    break
            except OSError:
                pass
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)
        self.assertIn("accepting connections again", self.server.read_log())

    def test_the_open_files_limit_is_raised_to_the_hard_one(self):
        import resource
        soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
        if hard <= 256:
            self.skipTest(f"the hard open-files limit is {hard}: nothing to raise")
        self.server.stop()
        resource.setrlimit(resource.RLIMIT_NOFILE, (256, hard))
        try:
            self.server = Server(self.data).start()  # inherits the low soft limit
        finally:
            resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
        got = resource.prlimit(self.server.proc.pid, resource.RLIMIT_NOFILE)
        self.assertEqual(got, (min(hard, 1 << 20), hard))
        self.assertIn("open files: the limit is raised from 256 to", self.server.read_log())


class Crash(ServerTest):
    def assert_store_intact(self):
        """The GeoPackage's own check after a kill -9 (PostgreSQL's recovery is the cluster's)."""
        if not self.store_uri:
            con = sqlite3.connect(os.path.join(self.data, "traverse.gpkg"))
            self.assertEqual(con.execute("PRAGMA integrity_check").fetchone()[0], "ok")
            con.close()

    def test_kill_9_loses_no_acknowledged_upload(self):
        bodies = []
        for seed in range(1, 6):
            doc = json.loads(simulate("loop", self.tmp, "--seed", str(seed)))
            doc["id"] = f"crash-{seed}"
            bodies.append(json.dumps(doc).encode())
        acknowledged = []
        for b in bodies:
            r = self.upload(b)
            self.assertEqual(r.status, 201, r)
            acknowledged.append(r.json()["id"])
        # Killed while the workers are in the middle of the queue.
        self.server.stop(signal.SIGKILL)
        self.assert_store_intact()
        self.server = Server(self.data).start()
        for sid in acknowledged:
            s = self.server.wait_done(sid, self.tokens["reader"])
            self.assertEqual(s["status"], "done", s.get("error"))
            raw = self.server.request("GET", f"/api/v1/sessions/{sid}/raw", token=self.tokens["reader"])
            self.assertIn(raw.body, bodies)
        # Exactly one result per session, none doubled by the restart.
        for sid in acknowledged:
            n = self.query(f"SELECT count(*) FROM trajectories WHERE session_id = '{sid}'")[0][0]
            self.assertEqual(int(n), 1)

    def test_kill_9_during_uploads(self):
        """Killed while uploads are arriving: every acknowledged one survives, nothing else."""
        import threading
        docs = []
        for seed in range(1, 9):
            doc = json.loads(simulate("straight", self.tmp, "--seed", str(seed)))
            doc["id"] = f"busy-{seed}"
            docs.append(json.dumps(doc).encode())
        acknowledged = {}

        def uploader():
            for b in docs:
                try:
                    r = self.upload(b)
                except OSError:
                    return  # the server is gone
                if r.status == 201:
                    acknowledged[r.json()["id"]] = b

        t = threading.Thread(target=uploader)
        t.start()
        time.sleep(1.5)  # a few are through, one is probably being received or stored
        self.server.stop(signal.SIGKILL)
        t.join()
        self.assertGreater(len(acknowledged), 0)
        self.server = Server(self.data).start()
        for sid, body in acknowledged.items():
            s = self.server.wait_done(sid, self.tokens["reader"])
            self.assertEqual(s["status"], "done", s.get("error"))
            self.assertEqual(self.server.request("GET", f"/api/v1/sessions/{sid}/raw",
                                                 token=self.tokens["reader"]).body, body)
        # Whatever was not acknowledged left nothing behind: sessions and raw files match.
        lst = self.server.request("GET", "/api/v1/sessions?limit=100", token=self.tokens["reader"]).json()
        stored = {s["id"] for s in lst["sessions"]}
        self.assertTrue(set(acknowledged) <= stored)
        shas = {s["raw"]["sha256"] for s in lst["sessions"]}
        if self.store_uri:
            # PostgreSQL keeps raw bytes without a session for an hour (another instance may be
            # between storing them and making the session): aged past it, a start drops them.
            self.query("UPDATE raw_uploads SET created_at = created_at - interval '2 hours'")
            self.server.stop()
            self.server = Server(self.data).start()
        self.assertEqual({os.path.basename(f) for f in self.raw_files()}, shas)
        self.assert_store_intact()

    def test_sigterm_exits_cleanly(self):
        r = self.upload(simulate("straight", self.tmp))
        self.assertEqual(r.status, 201)
        self.assertEqual(self.server.stop(signal.SIGTERM), 0)
        self.assertIn("stopped", self.server.read_log())


@gpkg_only("fills the disk of the data directory, where the GeoPackage is (PostgreSQL's is the "
           "cluster's)")
class StorageFaults(unittest.TestCase):
    """A data directory on a small tmpfs. Filled up: an upload that does not fit is refused with
    507 and leaves nothing behind; a job whose result does not fit goes back to the queue, says
    why, and runs once space is freed. Read-only: the commands say so. Needs the right to mount
    (root, as in CI)."""

    def setUp(self):
        import shutil
        import subprocess
        import tempfile
        self.tmp = tempfile.mkdtemp(prefix="traverse-full-")
        self.mount = os.path.join(self.tmp, "small")
        os.makedirs(self.mount)
        p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=24m", "tmpfs", self.mount],
                           capture_output=True, text=True)
        if p.returncode != 0:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.skipTest("cannot mount a small tmpfs to fill (needs root): " + p.stderr.strip())
        self.data = os.path.join(self.mount, "data")
        self.start_server(self.tmp)
        self.filler = os.path.join(self.mount, "filler")

    def start_server(self, log_dir):
        """Tokens in the data directory, and a server with one worker on it."""
        self.tokens = {role: run("token", "create", "--data", self.data, "--name", role,
                                 "--role", role).stdout.strip().splitlines()[-1]
                       for role in ("device", "reader")}
        self.server = Server(self.data, "--workers", "1", log_dir=log_dir).start()

    def tearDown(self):
        import shutil
        import subprocess
        if getattr(self, "server", None):
            self.server.stop()
        subprocess.run(["umount", "-l", self.mount], capture_output=True)
        shutil.rmtree(self.tmp, ignore_errors=True)

    def fill(self, leave):
        """Writes the filler until only `leave` bytes are free (0: until the disk refuses)."""
        with open(self.filler, "ab") as f:
            for chunk in (1 << 20, 1 << 16, 1 << 12):
                while True:
                    st = os.statvfs(self.mount)
                    if st.f_bavail * st.f_frsize - chunk < leave:
                        break
                    try:
                        f.write(b"\0" * chunk)
                        f.flush()
                    except OSError:
                        break

    def upload(self, body):
        return self.server.request("POST", "/api/v1/sessions", body,
                                   {"Content-Type": "application/json"}, token=self.tokens["device"])

    def session(self, sid):
        return self.server.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()

    def test_uploads_are_refused_and_jobs_wait_for_space(self):
        body = simulate("straight", self.tmp)
        # Room for the raw bytes and the session's row, not for the reconstructed steps.
        self.fill(len(body) + 160 * 1024)
        r = self.upload(body)
        self.assertEqual(r.status, 201, r)
        sid = r.json()["id"]
        deadline = time.time() + 60
        while time.time() < deadline:
            s = self.session(sid)
            if "waiting for storage" in (s.get("error") or ""):
                break
            self.assertNotEqual(s["status"], "failed", s)
            time.sleep(0.1)
        self.assertIn(s["status"], ("queued", "processing"))
        self.assertIn("disk is full", s["error"])
        self.assertIn("back in the queue", self.server.read_log())

        # Now nothing fits: a new upload is refused, nothing of it stays.
        self.fill(0)
        other = json.loads(body)
        other["id"] = "another-walk"
        r = self.upload(json.dumps(other))
        self.assertEqual(r.status, 507, r)
        self.assertEqual(r.headers["content-type"], "application/problem+json")
        self.assertEqual(r.headers.get("retry-after"), "60")
        self.assertIn("storage is full; nothing was stored", r.json()["detail"])
        self.assertNotIn(self.data, r.json()["detail"])  # the server's paths stay in its log
        self.assertIn("507", self.server.read_log())
        self.assertIn("No space left on device", self.server.read_log())
        listed = self.server.request("GET", "/api/v1/sessions", token=self.tokens["reader"]).json()
        self.assertEqual([x["id"] for x in listed["sessions"]], [sid])
        leftovers = [f for _, _, files in os.walk(os.path.join(self.data, "raw"))
                     for f in files if f.startswith(".upload")]
        self.assertEqual(leftovers, [])

        # Space freed: the waiting job runs (the workers pause 10 s after a full disk).
        self.assertGreater(self.runs_once_space_is_freed(sid)["steps"], 200)
        self.assertEqual(self.upload(json.dumps(other)).status, 201)

    def walk_left_by_a_full_disk(self, wanted):
        """Uploads a walk onto a disk filled to leave its bytes and a margin, from a fresh data
        directory each time, until the disk fills at the step `wanted` names: "claim" (the job
        cannot even be taken) or "stranded" (its result does not fit, nor does putting it back in
        the queue). Returns the session id; the margins are swept because where each write falls
        depends on SQLite's pages."""
        import shutil
        body = simulate("straight", self.tmp)
        seen = []
        for margin in range(64000, 116001, 4000):
            self.server.stop()
            shutil.rmtree(self.data, ignore_errors=True)
            if os.path.exists(self.filler):
                os.remove(self.filler)
            logs = os.path.join(self.tmp, f"log-{margin}")
            os.makedirs(logs)
            self.start_server(logs)
            self.fill(len(body) + margin)
            r = self.upload(body)
            outcome = "refused" if r.status == 507 else None
            deadline = time.time() + 15
            while outcome is None and time.time() < deadline:
                log = self.server.read_log()
                for mark, name in (("waiting for storage in", "stranded"),
                                   ("back in the queue in", "requeued"),
                                   ("cannot claim a job", "claim"), ("steps in", "done")):
                    if mark in log:
                        outcome = name
                        break
                time.sleep(0.1)
            seen.append((margin, outcome))
            if outcome == wanted:
                return r.json()["id"]
        self.fail(f"no margin left the job at '{wanted}': {seen}")

    def runs_once_space_is_freed(self, sid):
        os.remove(self.filler)
        deadline = time.time() + 90
        while time.time() < deadline and self.session(sid)["status"] != "done":
            time.sleep(0.2)
        s = self.session(sid)
        self.assertEqual(s["status"], "done", s)
        self.assertFalse(s.get("error"))
        return s

    def test_a_job_with_no_room_to_go_back_in_the_queue_runs_once_space_is_freed(self):
        sid = self.walk_left_by_a_full_disk("stranded")
        s = self.session(sid)
        self.assertEqual(s["status"], "processing", s)
        log = self.server.read_log()
        self.assertIn("it goes back in the queue once space is freed", log)
        self.assertNotIn("runs again at the next start", log)
        self.runs_once_space_is_freed(sid)
        self.assertRegex(self.server.read_log(), f"job [0-9]+ session {sid} back in the queue")

    def test_workers_that_cannot_claim_a_job_say_so_once_and_wait(self):
        sid = self.walk_left_by_a_full_disk("claim")
        self.assertEqual(self.session(sid)["status"], "queued")
        time.sleep(4)  # claims were tried every second before the workers waited for space
        log = self.server.read_log()
        self.assertEqual(log.count("cannot claim a job"), 1, log)
        self.assertIn("disk is full", log)
        self.assertIn("try again every 10 s until space is freed", log)
        self.runs_once_space_is_freed(sid)

    def test_a_full_disk_at_start_is_named(self):
        # A store in use (its WAL and shared-memory files exist), then a disk with no room left:
        # SQLite says only "disk I/O error"; the system's reason is what the user needs.
        self.assertEqual(self.upload(simulate("straight", self.tmp)).status, 201)
        self.server.stop()
        self.server = None
        self.fill(0)
        for args in (["serve", "--data", self.data, "--listen", "127.0.0.1:0"],
                     ["token", "list", "--data", self.data]):
            p = run(*args, check=False)
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn("No space left on device", p.stderr)
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)

    def test_a_read_only_data_directory_is_named(self):
        import subprocess
        self.server.stop()
        self.server = None
        subprocess.run(["mount", "-o", "remount,ro", self.mount], check=True)
        for args in (["serve", "--data", self.data, "--listen", "127.0.0.1:0"],
                     ["token", "list", "--data", self.data]):
            p = run(*args, check=False)
            self.assertEqual(p.returncode, 1, p.stderr)
            self.assertIn(f"the data directory {self.data} is not writable (Read-only file system)",
                          p.stderr)



@unittest.skipUnless(POSTGRES, "PostgreSQL only: a --store URI (TRAVERSE_TEST_STORE=postgres)")
class StoreUri(unittest.TestCase):
    """A PostgreSQL store's URI: its password appears in no log line, message or answer; a wrong
    one is a clear error at start, not a crash. (The test cluster trusts every local client, so
    a password in the URI is accepted and ignored: the server still has it to hide.)"""
    SECRET = "s3cret-Pa55"

    def setUp(self):
        import shutil
        import tempfile
        self.tmp = tempfile.mkdtemp(prefix="traverse-uri-")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        self.uri = fresh_database()
        self.addCleanup(drop_database, self.uri)
        user, rest = self.uri.split("://", 1)[1].split("@", 1)
        self.with_password = f"postgresql://{user}:{self.SECRET}@{rest}"

    def assert_secret_kept(self, *texts):
        for t in texts:
            self.assertNotIn(self.SECRET, t if isinstance(t, str) else t.decode(errors="replace"))

    def test_the_password_is_in_no_log_line_message_or_answer(self):
        p = run("token", "create", "--store", self.with_password, "--name", "r", "--role", "reader")
        token = p.stdout.strip().splitlines()[-1]
        self.assert_secret_kept(p.stdout, p.stderr)
        listed = run("token", "list", "--store", self.with_password)
        self.assertIn(" r ", listed.stdout)
        server = Server(os.path.join(self.tmp, "data"), store=self.with_password).start()
        try:
            answers = [server.request("GET", path, token=token).body
                       for path in ("/healthz", "/metrics", "/api/v1/sessions", "/api/v1/nothing",
                                    "/wfs?SERVICE=WFS&REQUEST=GetCapabilities", "/ogc")]
            self.assert_secret_kept(*answers)
        finally:
            server.stop()
        log = server.read_log()
        self.assertIn("(store postgresql://postgres:***@", log)
        self.assert_secret_kept(log)

    def test_a_wrong_uri_is_a_clear_error_at_start(self):
        host_port = self.uri.split("@", 1)[1].split("/", 1)[0]
        closed = socket.socket()
        closed.bind(("127.0.0.1", 0))
        port = closed.getsockname()[1]  # bound, not listening: refused
        cases = [
            (f"postgresql://postgres:{self.SECRET}@127.0.0.1:{port}/traverse", "Connection refused"),
            (f"postgresql://postgres:{self.SECRET}@{host_port}/no_such_database",
             'database "no_such_database" does not exist'),
            (f"postgresql://postgres:{self.SECRET}@{host_port}/db?bogus=1",
             'invalid URI query parameter: "bogus"'),
        ]
        try:
            for uri, why in cases:
                for args in (["serve", "--data", os.path.join(self.tmp, "d"), "--listen", "127.0.0.1:0",
                              "--store", uri], ["token", "list", "--store", uri]):
                    p = run(*args, check=False)
                    self.assertEqual(p.returncode, 1, (args[0], uri, p.stderr))
                    self.assertIn(why, p.stderr)
                    self.assertIn("postgresql://postgres:***@", p.stderr)
                    self.assert_secret_kept(p.stderr)
            p = run("serve", "--store", f"mysql://u:{self.SECRET}@h/db", check=False)
            self.assertEqual(p.returncode, 2, p.stderr)
            self.assertIn("--store: expected a PostgreSQL URI", p.stderr)
            self.assert_secret_kept(p.stderr)
        finally:
            closed.close()


if __name__ == "__main__":
    unittest.main()
