"""Two `traverse serve --store postgresql://…` instances on one database behind a real nginx
(run by the test, configured by docker/nginx.conf, the file docker/compose.yaml uses): any
instance takes any request. Uploads spread round robin, a retry racing to both makes one
session, a push stream split between them makes one live session, a killed instance's job is
finished by the other after its lease, and a write through one is in the other's WFS at once.

PostgreSQL only (ctest: server.test_instances.postgres); skipped without a cluster or nginx."""
import concurrent.futures
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import unittest

from harness import (POSTGRES, SOURCE, Endpoint, Server, drop_database, fresh_database, psql, run,
                     simulate)
from test_push import simulate_as

NGINX = "/usr/sbin/nginx"
CONFIG = os.path.join(SOURCE, "docker", "nginx.conf")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Nginx(Endpoint):
    """nginx in the foreground with its own prefix directory, docker/nginx.conf with the ports
    filled in, round robin over `upstreams` (ports)."""

    def __init__(self, prefix, upstreams):
        os.makedirs(prefix, exist_ok=True)
        os.chmod(prefix, 0o755)  # its worker process may run as another user (root starts it)
        self.prefix = prefix
        with open(CONFIG) as f:
            self.template = f.read()
        self.upstreams = upstreams
        self.log_path = os.path.join(prefix, "stderr.log")

    def start(self):
        for _ in range(5):  # the free port may be taken before nginx binds it
            self.port = free_port()
            conf = self.template.replace("${TRAVERSE_LISTEN}", f"127.0.0.1:{self.port}")
            for i, port in enumerate(self.upstreams, 1):
                conf = conf.replace("${TRAVERSE_%d}" % i, f"127.0.0.1:{port}")
            assert "${" not in conf, "a placeholder of docker/nginx.conf is not filled in"
            path = os.path.join(self.prefix, "nginx.conf")
            with open(path, "w") as f:
                f.write(conf)
            self.log = open(self.log_path, "ab")
            self.proc = subprocess.Popen([NGINX, "-p", self.prefix + "/", "-c", path, "-e", "stderr"],
                                         stdout=self.log, stderr=self.log)
            deadline = time.time() + 10
            while time.time() < deadline and self.proc.poll() is None:
                try:
                    socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                    return self
                except OSError:
                    time.sleep(0.05)
            self.stop()
        raise AssertionError("nginx did not start: " + open(self.log_path, errors="replace").read())

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(10)
        self.log.close()


def answered(server, method, path):
    """How many requests `server` logged as `METHOD path…` with status 2xx."""
    line = re.compile(r" %s %s\S* 2\d\d " % (method, re.escape(path)))
    return sum(1 for l in server.read_log().splitlines() if line.search(l))


@unittest.skipUnless(POSTGRES, "PostgreSQL only: instances share a database (TRAVERSE_TEST_STORE=postgres)")
class Instances(unittest.TestCase):
    lease_s = 3  # --job-lease-s: a killed instance's job is the other's this soon
    idle_s = 4   # --push-idle-s

    def setUp(self):
        if not os.access(NGINX, os.X_OK):
            self.skipTest(f"{NGINX} is absent (Debian: nginx-light; scripts/install-deps.sh)")
        self.tmp = tempfile.mkdtemp(prefix="traverse-instances-")
        self.addCleanup(shutil.rmtree, self.tmp, True)
        self.uri = fresh_database()
        self.addCleanup(drop_database, self.uri)
        self.tokens = {}
        for role in ("device", "reader", "admin"):
            out = run("token", "create", "--store", self.uri, "--name", role + "-1", "--role", role)
            self.tokens[role] = out.stdout.strip().splitlines()[-1]
        self.a = self.instance("a")
        self.b = self.instance("b")
        self.lb = Nginx(os.path.join(self.tmp, "nginx"), [self.a.port, self.b.port]).start()
        self.addCleanup(self.lb.stop)

    def instance(self, name, port=0):
        s = Server(os.path.join(self.tmp, name), "--listen", f"127.0.0.1:{port}", "--workers", "1",
                   "--job-lease-s", str(self.lease_s), "--push-idle-s", str(self.idle_s),
                   store=self.uri).start()
        self.addCleanup(s.stop)
        return s

    def upload(self, endpoint, body):
        return endpoint.request("POST", "/api/v1/sessions", body, {"Content-Type": "application/json"},
                                token=self.tokens["device"])

    def wait_for(self, condition, what, timeout=30):
        deadline = time.time() + timeout
        while not condition():
            self.assertLess(time.time(), deadline, "waited in vain for " + what)
            time.sleep(0.02)

    def jobs(self, sid):
        return psql(self.uri, f"SELECT status, attempts FROM jobs WHERE session_id = '{sid}' ORDER BY id")

    def test_uploads_spread_round_robin_and_every_one_is_done(self):
        bodies = [simulate(s, self.tmp, "--seed", str(seed)) for s in ("straight", "loop") for seed in (1, 2, 3)]
        ids = []
        for body in bodies:
            r = self.upload(self.lb, body)
            self.assertEqual(r.status, 201, r)
            ids.append(r.json()["id"])
        self.assertEqual(len(set(ids)), len(bodies))
        # Round robin: each instance took half of the uploads.
        self.assertEqual(answered(self.a, "POST", "/api/v1/sessions"), 3)
        self.assertEqual(answered(self.b, "POST", "/api/v1/sessions"), 3)
        for sid in ids:
            self.assertEqual(self.lb.wait_done(sid, self.tokens["reader"])["status"], "done")
            self.assertEqual(self.jobs(sid), [["done", "1"]])
        page = self.lb.request("GET", "/api/v1/sessions?limit=100", token=self.tokens["reader"]).json()
        self.assertEqual(sorted(s["id"] for s in page["sessions"]), sorted(ids))

    def test_identical_uploads_racing_to_both_make_one_session(self):
        body = simulate("straight", self.tmp)
        with concurrent.futures.ThreadPoolExecutor(20) as pool:
            answers = list(pool.map(lambda _: self.upload(self.lb, body), range(20)))
        self.assertEqual(sorted(r.status for r in answers), [200] * 19 + [201], answers)
        self.assertEqual({r.json()["id"] for r in answers}, {answers[0].json()["id"]})
        self.assertGreater(answered(self.a, "POST", "/api/v1/sessions"), 0)
        self.assertGreater(answered(self.b, "POST", "/api/v1/sessions"), 0)
        sid = answers[0].json()["id"]
        self.assertEqual(self.lb.wait_done(sid, self.tokens["reader"])["status"], "done")
        self.assertEqual(psql(self.uri, "SELECT count(*) FROM sessions"), [["1"]])
        self.assertEqual(psql(self.uri, "SELECT count(*) FROM raw_uploads"), [["1"]])
        self.assertEqual(self.jobs(sid), [["done", "1"]])

    def push(self, endpoint, message):
        return endpoint.request("POST", "/api/v1/push/sensorlogger", message,
                                {"Content-Type": "application/json"}, token=self.tokens["device"])

    def test_a_push_stream_alternating_between_instances_makes_one_live_session(self):
        lines = simulate_as(self.tmp, "loop", "sensorlogger-push").splitlines()
        # Repeats and swapped neighbours, as over a flaky link; round robin alternates the rest.
        stream = list(lines)
        for i in range(10, len(stream), 23):
            stream.insert(i, stream[i])
        for i in range(3, len(stream) - 2, 17):
            stream[i], stream[i + 1] = stream[i + 1], stream[i]
        last = stream.pop()
        sids = set()
        for m in stream:
            r = self.push(self.lb, m)
            self.assertEqual(r.status, 200, r)
            sids.add(r.json()["session_id"])
        self.assertEqual(len(sids), 1)
        sid = sids.pop()
        pushes = (answered(self.a, "POST", "/api/v1/push/sensorlogger"),
                  answered(self.b, "POST", "/api/v1/push/sensorlogger"))
        self.assertLessEqual(abs(pushes[0] - pushes[1]), 1, pushes)
        # The live trajectory, stored by whichever instance took the last message, is made from
        # every message so far (each instance reads the ones the other stored).
        time.sleep(0.6)
        self.assertEqual(self.push(self.lb, last).status, 200)
        live = self.lb.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()
        self.assertEqual(live["status"], "live")
        session_id = json.loads(lines[0])["sessionId"]
        f = self.lb.request("POST", f"/api/v1/push/sensorlogger/{session_id}/finish", b"",
                            token=self.tokens["device"])
        self.assertEqual(f.status, 202, f)
        done = self.lb.wait_done(sid, self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        # Live, the engine had every message in order: its steps are the post-processed walk's
        # (within 3 %; an instance that saw only its own half would have far fewer).
        self.assertLess(abs(live["steps"] - done["steps"]), 0.03 * done["steps"], (live["steps"], done["steps"]))
        raw = self.lb.request("GET", f"/api/v1/sessions/{sid}/raw", token=self.tokens["reader"])
        self.assertEqual(len(raw.body.splitlines()), len(lines))  # each message once
        self.assertEqual(psql(self.uri, f"SELECT count(*) FROM push_messages WHERE session_id = '{sid}'"),
                         [[str(len(lines))]])
        for instance in (self.a, self.b):  # finished for both
            self.assertEqual(self.push(instance, lines[1]).status, 409)

    def test_idle_timeout_and_finish_work_from_either_instance(self):
        lines = simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()
        for m in lines[:40]:
            r = self.push(self.lb, m)
            self.assertEqual(r.status, 200, r)
        sid = r.json()["session_id"]
        done = self.lb.wait_done(sid, self.tokens["reader"], timeout=60)
        self.assertEqual(done["status"], "done", done.get("error"))
        # Both sweep; the one whose close ended it says so, once.
        finished = [s for s in (self.a, self.b) if f"push session {sid} idle" in s.read_log()]
        self.assertEqual(len(finished), 1)
        self.assertEqual(self.jobs(sid), [["done", "1"]])

        # Sessions opened on b and finished on a: b drops their engines (its idle sweep sees
        # them finished), so they do not count against the device's live sessions there.
        for k in range(4):
            m = json.loads(lines[0])
            m["sessionId"] = f"walk-{k}"
            self.assertEqual(self.push(self.b, json.dumps(m)).status, 200)
            f = self.a.request("POST", f"/api/v1/push/sensorlogger/walk-{k}/finish", b"",
                               token=self.tokens["device"])
            self.assertEqual(f.status, 202, f)
        time.sleep(self.idle_s / 4 + 0.5)  # one sweep of b's
        m["sessionId"] = "walk-5"
        r = self.push(self.b, json.dumps(m))
        self.assertEqual(r.status, 200, r)

    def test_a_killed_instance_s_job_is_finished_by_the_other(self):
        # b stopped: a alone claims the jobs. A job is in progress on a, held at writing its
        # steps (the test holds a lock on the table, as a slow database would), and two more
        # wait behind it in the queue, when a is killed.
        self.b.stop()
        lock = subprocess.Popen(["psql", "-X", "-q", self.uri], stdin=subprocess.PIPE, text=True)
        self.addCleanup(lock.kill)
        lock.stdin.write("BEGIN; LOCK TABLE steps IN ACCESS EXCLUSIVE MODE;\n")
        lock.stdin.flush()
        waiting = "SELECT count(*) FROM pg_locks WHERE relation = 'steps'::regclass AND %s"
        self.wait_for(lambda: psql(self.uri, waiting % "granted") == [["1"]], "the lock")
        ids = []
        for body in (simulate("loop", self.tmp), simulate("straight", self.tmp),
                     simulate("straight", self.tmp, "--seed", "2")):
            r = self.upload(self.a, body)
            self.assertEqual(r.status, 201, r)
            ids.append(r.json()["id"])
            if len(ids) == 1:  # reconstructed, its result waiting for the table
                self.wait_for(lambda: psql(self.uri, waiting % "NOT granted") == [["1"]], "a's write")
        self.assertEqual([self.jobs(sid) for sid in ids],
                         [[["processing", "1"]], [["queued", "0"]], [["queued", "0"]]])
        self.a.stop(signal.SIGKILL)
        killed = time.time()
        lock.communicate("COMMIT;\n", timeout=30)
        self.assertEqual(self.jobs(ids[0]), [["processing", "1"]])
        # b starts again within the lease: its start must not take the job (as far as anyone
        # can tell, a is only slow), the queued ones it takes at once.
        self.b = self.instance("b", self.b.port)
        for sid in ids:
            self.assertEqual(self.lb.wait_done(sid, self.tokens["reader"])["status"], "done")
        # The killed job ran again once its lease was out (a renewed it every third of it).
        done_lines = [l for l in self.b.read_log().splitlines() if f"session {ids[0]} reconstruct: done" in l]
        self.assertEqual(len(done_lines), 1, self.b.read_log()[-2000:])
        self.assertNotIn(f"session {ids[0]} reconstruct: done", self.a.read_log())
        self.assertGreater(time.time() - killed, self.lease_s * 2 / 3 - 0.5)
        self.assertEqual(self.jobs(ids[0]), [["done", "2"]])  # claimed twice, finished once
        for sid in ids[1:]:
            self.assertEqual(self.jobs(sid), [["done", "1"]])
        # Nothing lost, nothing doubled: the stored steps are the session's count, once each.
        for sid in ids:
            s = self.lb.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()
            n = psql(self.uri, f"SELECT count(*), count(DISTINCT \"index\") FROM steps WHERE session_id = '{sid}'")
            self.assertEqual(n, [[str(s["steps"])] * 2])

    def hits(self, server):
        r = server.request("GET", "/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
                                  "&RESULTTYPE=hits", token=self.tokens["reader"])
        self.assertEqual(r.status, 200, r)
        return int(re.search(rb'numberMatched="(\d+)"', r.body).group(1))

    def test_a_write_through_one_is_in_the_other_s_wfs_at_once(self):
        self.assertEqual(self.hits(self.b), 0)  # b keeps this answer in its cache
        r = self.upload(self.a, simulate("straight", self.tmp))
        self.assertEqual(r.status, 201, r)
        sid = r.json()["id"]
        steps = self.a.wait_done(sid, self.tokens["reader"])["steps"]
        self.assertGreater(steps, 0)
        self.assertEqual(self.hits(self.b), steps)
        items = self.b.request("GET", "/ogc/collections/steps/items?limit=1", token=self.tokens["reader"])
        self.assertEqual(items.json()["numberMatched"], steps)
        d = self.a.request("DELETE", f"/api/v1/sessions/{sid}", token=self.tokens["admin"])
        self.assertIn(d.status, (200, 204), d)
        self.assertEqual(self.hits(self.b), 0)


if __name__ == "__main__":
    unittest.main()
