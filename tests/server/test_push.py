"""Sensor Logger: zip and JSON exports uploaded, and a replayed HTTP Push stream with duplicated,
reordered and lost messages, reconstructed live and post-processed when finished."""
import io
import json
import os
import random
import time
import unittest
import zipfile

from harness import ServerTest, run, shared_data


def simulate_as(tmp, scenario, form, *extra):
    ext = {"sensorlogger-zip": "zip", "sensorlogger-json": "json", "sensorlogger-push": "ndjson"}[form]
    out = os.path.join(tmp, f"{scenario}.{ext}")
    run("simulate", scenario, "-o", out, "--as", form, *extra)
    with open(out, "rb") as f:
        return f.read()


def steps_of(server, sid, token):
    t = server.request("GET", f"/api/v1/sessions/{sid}/trajectory", token=token)
    assert t.status == 200, t
    return [f for f in t.json()["features"] if f["geometry"]["type"] == "Point"]


class Exports(ServerTest):
    def test_simulated_zip_export(self):
        body = simulate_as(self.tmp, "loop", "sensorlogger-zip")
        r = self.upload(body, content_type="application/zip")
        self.assertEqual(r.status, 201, r)
        self.assertEqual(r.json()["format"], "sensorlogger-zip")
        done = self.server.wait_done(r.json()["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        # The same walk uploaded natively gives the same number of steps (±2).
        native = os.path.join(self.tmp, "loop.native.json")
        run("simulate", "loop", "-o", native)
        cli = json.loads(run("reconstruct", native, "-q").stdout)
        n = sum(1 for f in cli["features"] if f["geometry"]["type"] == "Point")
        self.assertLessEqual(abs(done["steps"] - n), 2, (done["steps"], n))

    def test_simulated_json_export(self):
        body = simulate_as(self.tmp, "straight", "sensorlogger-json")
        r = self.upload(body)
        self.assertEqual(r.status, 201, r)
        self.assertEqual(r.json()["format"], "sensorlogger-json")
        done = self.server.wait_done(r.json()["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        self.assertGreater(done["steps"], 200)

    def test_real_sample_zip(self):
        data = shared_data()
        if not data:
            self.skipTest("../shared/data is absent: no Sensor Logger sample")
        folder = os.path.join(data, "sensorlogger-sample", "inhand-28-steps-Ido")
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for name in sorted(os.listdir(folder)):
                z.write(os.path.join(folder, name), "inhand-28-steps-Ido/" + name)
        r = self.upload(buf.getvalue(), content_type="application/zip")
        self.assertEqual(r.status, 201, r)
        done = self.server.wait_done(r.json()["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        self.assertLessEqual(abs(done["steps"] - 28), 2, done["steps"])

    def test_broken_zip_is_refused(self):
        body = simulate_as(self.tmp, "straight", "sensorlogger-zip")
        r = self.upload(body[: len(body) // 2], content_type="application/zip")
        self.assertEqual(r.status, 400, r)
        self.assertEqual(self.raw_files(), [])


class Push(ServerTest):
    server_args = ("--push-idle-s", "3")

    def push(self, message, token=None):
        return self.server.request("POST", "/api/v1/push/sensorlogger", message,
                                   {"Content-Type": "application/json"}, token=token or self.tokens["device"])

    def test_replayed_stream_with_duplicates_reordering_and_losses(self):
        lines = simulate_as(self.tmp, "loop", "sensorlogger-push").splitlines()
        self.assertGreater(len(lines), 50)
        rng = random.Random(7)
        lost = {5, 40}
        stream = [m for i, m in enumerate(lines) if i not in lost]
        # Repeat a few and swap neighbours, as at-most-once delivery over a flaky link does.
        for i in rng.sample(range(len(stream)), 8):
            stream.insert(i, stream[i])
        for i in range(3, len(stream) - 1, 17):
            stream[i], stream[i + 1] = stream[i + 1], stream[i]
        sid = None
        live_checked = False
        for k, m in enumerate(stream):
            r = self.push(m)
            self.assertEqual(r.status, 200, r)
            sid = sid or r.json()["session_id"]
            self.assertEqual(r.json()["session_id"], sid)
            if k == len(stream) // 2:
                time.sleep(0.6)
                s = self.server.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()
                self.assertEqual(s["status"], "live")
        # While live, the trajectory so far is there.
        time.sleep(0.6)
        self.push(stream[-1])  # a repeat: stores the live rows again
        live = steps_of(self.server, sid, self.tokens["reader"])
        self.assertGreater(len(live), 100)
        sessionId = json.loads(lines[0])["sessionId"]
        f = self.server.request("POST", f"/api/v1/push/sensorlogger/{sessionId}/finish", b"", token=self.tokens["device"])
        self.assertEqual(f.status, 202, f)
        done = self.server.wait_done(sid, self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        # Post-processed from every stored message: close to the native walk's step count.
        native = os.path.join(self.tmp, "loop.native.json")
        run("simulate", "loop", "-o", native)
        cli = json.loads(run("reconstruct", native, "-q").stdout)
        n = sum(1 for f in cli["features"] if f["geometry"]["type"] == "Point")
        self.assertLess(abs(done["steps"] - n), 0.03 * n, (done["steps"], n))
        raw = self.server.request("GET", f"/api/v1/sessions/{sid}/raw", token=self.tokens["reader"])
        self.assertEqual(len(raw.body.splitlines()), len(lines) - len(lost))  # each message once
        again = self.push(lines[0])
        self.assertEqual(again.status, 409, again)

    def test_idle_timeout_finishes(self):
        lines = simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()
        sid = None
        for m in lines:
            r = self.push(m)
            self.assertEqual(r.status, 200, r)
            sid = r.json()["session_id"]
        done = self.server.wait_done(sid, self.tokens["reader"], timeout=60)
        self.assertEqual(done["status"], "done", done.get("error"))
        self.assertIn("finished", self.server.read_log())

    def test_push_errors(self):
        self.assertEqual(self.push(b'{"messageId": 1}', token=self.tokens["reader"]).status, 403)
        r = self.push(b'{"sessionId": "x", "payload": []}')
        self.assertEqual(r.status, 400)
        self.assertIn("messageId", r.json()["detail"])
        r = self.push(b'{"messageId": 0, "sessionId": "x", "payload": [{"name": "accelerometer", "time": "soon"}]}')
        self.assertEqual(r.status, 400)
        self.assertIn("payload[0]", r.json()["detail"])
        r = self.server.request("POST", "/api/v1/push/sensorlogger/nope/finish", b"", token=self.tokens["device"])
        self.assertEqual(r.status, 404)

    def test_a_session_its_messages_cannot_make_fails_saying_why(self):
        # Every message is well formed, but the gyroscope turns faster than any sensor can
        # (40 rad/s): the walk is checked at finish, as an upload is before its 201, and fails
        # saying so rather than being reconstructed without a word about its gyroscope.
        lines = simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()[:20]
        sid = None
        for line in lines:
            m = json.loads(line)
            m["sessionId"] = "spinning"
            for p in m["payload"]:
                if p["name"] == "gyroscope":
                    p["values"] = {"x": 40.0, "y": 0.0, "z": 0.0}
            r = self.push(json.dumps(m))
            self.assertEqual(r.status, 200, r)
            sid = r.json()["session_id"]
        f = self.server.request("POST", "/api/v1/push/sensorlogger/spinning/finish", b"", token=self.tokens["device"])
        self.assertEqual(f.status, 202, f)
        done = self.server.wait_done(sid, self.tokens["reader"])
        self.assertEqual(done["status"], "failed")
        self.assertIn("samples are unusable (more than 10 %); the stream cannot be used", done["error"])
        self.assertIn("gyroscope", done["error"])
        # A fix whose altitude no walk has is refused with its message.
        m = json.loads(lines[0])
        m["sessionId"] = "high"
        m["payload"] = [{"name": "location", "time": m["payload"][0]["time"],
                         "values": {"latitude": 46.5, "longitude": 6.6, "altitude": 1e9, "horizontalAccuracy": 4}}]
        r = self.push(json.dumps(m))
        self.assertEqual(r.status, 400, r)
        self.assertIn("payload[0].values.altitude: expected an altitude in metres between -12000 and 10000",
                      r.json()["detail"])

    def test_token_in_query_as_the_app_sends_it(self):
        lines = simulate_as(self.tmp, "straight", "sensorlogger-push").splitlines()
        r = self.server.request("POST", "/push/sensorlogger?token=" + self.tokens["device"], lines[0],
                                {"Content-Type": "application/json"})
        self.assertEqual(r.status, 200, r)


if __name__ == "__main__":
    unittest.main()
