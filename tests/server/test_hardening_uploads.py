"""Issue 26, findings 7, 8 and 10, over HTTP: what a zip upload may cost, JSON nesting and the
echo of submitted values in errors, and device tokens kept to their own sessions."""
import io
import json
import os
import struct
import time
import unittest
import zipfile
import zlib

from harness import ServerTest, run

ROW = b"1700000000000000000,0.0,0.0,9.81\n"


def deflate(data):
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    return c.compress(data) + c.flush()


def shared_stream_zip(entries, inflated):
    """One local header and deflate stream of `inflated` bytes of CSV, named by `entries`
    central directory entries (the first a sensor file, so the folder is the recording's)."""
    data = b"time,x,y,z\n" + ROW * (inflated // len(ROW))
    comp, crc = deflate(data), zlib.crc32(data)
    first = b"rec/TotalAcceleration.csv"
    body = struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, 8, 0, 0, crc, len(comp), len(data),
                       len(first), 0) + first + comp
    cd = b""
    for i in range(entries):
        name = first if i == 0 else b"rec/Extra%04d.csv" % i
        cd += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, 8, 0, 0, crc, len(comp),
                          len(data), len(name), 0, 0, 0, 0, 0, 0) + name
    return body + cd + struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, entries, entries, len(cd),
                                   len(body), 0)


def simulated(tmp, scenario, form):
    ext = {"sensorlogger-zip": "zip", "sensorlogger-push": "ndjson", "native": "json"}[form]
    out = os.path.join(tmp, f"{scenario}-{form}.{ext}")
    run("simulate", scenario, "-o", out, *(() if form == "native" else ("--as", form)))
    with open(out, "rb") as f:
        return f.read()


def nested(depth):
    return "[" * depth + "]" * depth


class ZipCost(ServerTest):
    def test_entries_sharing_one_stream_are_refused_at_once(self):
        body = shared_stream_zip(1000, 8 << 20)  # 1,000 entries × 8 MB: one stream of 8 kB
        self.assertLess(len(body), 100_000)
        t = time.time()
        r = self.upload(body, content_type="application/zip")
        self.assertLess(time.time() - t, 5)
        self.assertEqual(r.status, 400, r)
        detail = r.json()["detail"]
        # The second entry is where the headers and data outgrow the bytes before the directory.
        self.assertIn('zip entry "rec/Extra0001.csv": zip archive: the local headers and data of '
                      'the 2 entries up to this one', detail)
        self.assertIn("entries share bytes", detail)
        self.assertIn("expected every entry to have a header and data of its own", detail)
        self.assertEqual(self.raw_files(), [])
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)

    def test_files_the_reconstruction_does_not_read_are_not_inflated(self):
        # A good export plus a file the reconstruction does not read, whose deflate stream is
        # damaged: it is named in the notes with its size, never inflated.
        buf = io.BytesIO(simulated(self.tmp, "straight", "sensorlogger-zip"))
        folder = zipfile.ZipFile(buf).namelist()[0].split("/")[0]
        extra = b"time,qx,qy,qz,qw\n" + b"1700000000000000000,0,0,0,1\n" * 20000
        with zipfile.ZipFile(buf, "a", zipfile.ZIP_DEFLATED) as z:
            z.writestr(folder + "/Orientation.csv", extra)
        data = bytearray(buf.getvalue())
        info = zipfile.ZipFile(io.BytesIO(bytes(data))).getinfo(folder + "/Orientation.csv")
        name_len, extra_len = struct.unpack_from("<HH", data, info.header_offset + 26)
        start = info.header_offset + 30 + name_len + extra_len
        data[start + 2:start + 40] = b"\xff" * 38
        r = self.upload(bytes(data), content_type="application/zip")
        self.assertEqual(r.status, 201, r)
        self.assertIn(f"{folder}/Orientation.csv ({len(extra)} bytes)", " ".join(r.json()["notes"]))


class ZipBudget(ServerTest):
    server_args = ("--max-upload-mb", "1")

    def test_sensor_files_inflating_past_the_budget_are_refused_naming_it(self):
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("rec/TotalAcceleration.csv", b"time,x,y,z\n" + ROW * ((5 << 20) // len(ROW)))
        self.assertLess(len(buf.getvalue()), 1 << 20)
        r = self.upload(buf.getvalue(), content_type="application/zip")
        self.assertEqual(r.status, 400, r)
        detail = r.json()["detail"]
        self.assertIn('zip entry "rec/TotalAcceleration.csv"', detail)
        self.assertIn("passes the archive's budget of 4194304 inflated bytes "
                      "(4 times --max-upload-mb)", detail)
        self.assertEqual(self.raw_files(), [])


class DeepJson(ServerTest):
    LIMIT = "arrays and objects nest deeper than 64 levels"

    def alive(self):
        self.assertIsNone(self.server.proc.poll(), "the server died")
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)

    def admin(self, method, path, body):
        return self.server.request(method, path, body, {"Content-Type": "application/json"},
                                   token=self.tokens["admin"])

    def test_nested_reprocess_and_subject_bodies_are_refused_naming_the_limit(self):
        up = self.upload(simulated(self.tmp, "straight", "native"))
        self.assertEqual(up.status, 201, up)
        sid = up.json()["id"]
        # Within the 64 kB of a small body: 30,000 levels.
        for path, method, body in [
                (f"/api/v1/sessions/{sid}/reprocess", "POST", '{"mode":' + nested(30000) + "}"),
                ("/api/v1/subjects/deep", "PUT", '{"height_m":' + nested(30000) + "}"),
                ("/api/v1/subjects/deep", "PUT", '{"step_model":' + nested(30000) + "}")]:
            r = self.admin(method, path, body)
            self.assertEqual(r.status, 400, (path, r))
            self.assertIn(self.LIMIT, r.json()["detail"][:300], path)
            self.assertLess(len(r.body), 400, path)
            self.alive()
        self.assertEqual(self.admin("GET", "/api/v1/subjects/deep", None).status, 404)

    def test_submitted_values_are_echoed_cut_short(self):
        up = self.upload(simulated(self.tmp, "straight", "native"))
        sid = up.json()["id"]
        long = "x" * 50000
        for path, method, body, field in [
                (f"/api/v1/sessions/{sid}/reprocess", "POST", {"mode": long}, "mode: "),
                (f"/api/v1/sessions/{sid}/reprocess", "POST", {"mode": [[1] * 20000]}, "mode: "),
                (f"/api/v1/sessions/{sid}/reprocess", "POST", {long: 1}, "unknown member"),
                ("/api/v1/subjects/s", "PUT", {"height_m": long}, "height_m: "),
                ("/api/v1/subjects/s", "PUT", {"id": long}, "id: "),
                ("/api/v1/subjects/s", "PUT", {"step_model": [long]}, "step_model: ")]:
            r = self.admin(method, path, json.dumps(body))
            self.assertEqual(r.status, 400, (path, field, r))
            detail = r.json()["detail"]
            self.assertIn(field, detail)
            self.assertLess(len(detail), 400, (path, field))
            self.assertIn("\u2026", detail, (path, field))

    def test_nested_uploads_and_pushes_are_refused_naming_the_limit(self):
        native = '{"format": "traverse-session/1", "extra": ' + nested(100000) + "}"
        push = '{"messageId": 0, "sessionId": "deep", "payload": ' + nested(100000) + "}"
        export = '[{"sensor": "Accelerometer", "time": "1", "x": ' + nested(100000) + "}]"
        for what, r in [
                ("native", self.upload(native)),
                ("sensorlogger-json", self.upload(export)),
                ("push", self.server.request("POST", "/api/v1/push/sensorlogger", push,
                                             {"Content-Type": "application/json"},
                                             token=self.tokens["device"]))]:
            self.assertEqual(r.status, 400, (what, r))
            self.assertIn(self.LIMIT, r.json()["detail"], what)
            self.alive()
        self.assertEqual(self.raw_files(), [])


class DeviceScope(ServerTest):
    """Two device tokens, A (device-1) and B: B naming A's device and sessions reaches only its
    own sessions; readers and admins still see every one."""

    def setUp(self):
        super().setUp()
        out = run("token", "create", "--data", self.data, "--name", "device-b", "--role", "device")
        self.b = out.stdout.strip().splitlines()[-1]
        self.a = self.tokens["device"]

    def push(self, line, token):
        r = self.server.request("POST", "/api/v1/push/sensorlogger", line,
                                {"Content-Type": "application/json"}, token=token)
        self.assertEqual(r.status, 200, r)
        return r.json()["session_id"]

    def get(self, path):
        return self.server.request("GET", path, token=self.tokens["reader"])

    def test_pushes_naming_another_devices_session_make_its_own(self):
        lines = simulated(self.tmp, "straight", "sensorlogger-push").splitlines()
        session_id = json.loads(lines[0])["sessionId"]
        mine = {self.push(m, self.a) for m in lines[:10]}
        self.assertEqual(len(mine), 1)
        a_id = mine.pop()
        theirs = {self.push(m, self.b) for m in lines[10:20]}
        self.assertEqual(len(theirs), 1)
        b_id = theirs.pop()
        self.assertNotEqual(b_id, a_id)
        # A's session holds A's messages only.
        self.assertEqual(len(self.get(f"/api/v1/sessions/{a_id}/raw").body.splitlines()), 10)
        self.assertEqual(len(self.get(f"/api/v1/sessions/{b_id}/raw").body.splitlines()), 10)
        # B cannot finish A's session, by its server id or by the app's sessionId.
        f = self.server.request("POST", f"/api/v1/push/sensorlogger/{a_id}/finish", b"", token=self.b)
        self.assertEqual(f.status, 404, f)  # as if it did not exist: nothing of its status
        f = self.server.request("POST", f"/api/v1/push/sensorlogger/{session_id}/finish", b"",
                                token=self.b)
        self.assertEqual(f.status, 202, f)
        self.assertEqual(f.json()["session_id"], b_id)
        self.assertEqual(self.get(f"/api/v1/sessions/{a_id}").json()["status"], "live")
        # A goes on with its own, and finishes it.
        self.assertEqual(self.push(lines[20], self.a), a_id)
        f = self.server.request("POST", f"/api/v1/push/sensorlogger/{session_id}/finish", b"",
                                token=self.a)
        self.assertEqual(f.status, 202, f)
        self.assertEqual(f.json()["session_id"], a_id)

    def test_another_devices_bytes_or_client_id_give_nothing_of_its_session(self):
        body = simulated(self.tmp, "straight", "native")
        a = self.upload(body, token=self.a)
        self.assertEqual(a.status, 201, a)
        a_id, a_sha = a.json()["id"], a.json()["raw"]["sha256"]
        # B's upload of the same bytes is B's own session.
        b = self.upload(body, token=self.b)
        self.assertEqual(b.status, 201, b)
        self.assertNotEqual(b.json()["id"], a_id)
        self.assertNotIn(a_id, b.body.decode())
        again = self.upload(body, token=self.b)
        self.assertEqual((again.status, again.json()["id"]), (200, b.json()["id"]))
        # The same client id with other bytes: B's conflict is with B's own session; a third
        # device's upload is a session of its own. Neither shows A's id or SHA-256.
        other = body + b"\n"
        clash = self.upload(other, token=self.b)
        self.assertEqual(clash.status, 409, clash)
        self.assertIn(b.json()["id"], clash.json()["detail"])
        out = run("token", "create", "--data", self.data, "--name", "device-c", "--role", "device")
        c = self.upload(other, token=out.stdout.strip().splitlines()[-1])
        self.assertEqual(c.status, 201, c)
        self.assertNotIn(a_id, clash.body.decode())  # (its SHA-256 is B's bytes' too)
        self.assertNotIn(a_id, c.body.decode())
        self.assertNotIn(a_sha, c.body.decode())
        # A still gets its own conflict, naming its own session.
        mine = self.upload(other, token=self.a)
        self.assertEqual(mine.status, 409, mine)
        self.assertIn(a_id, mine.json()["detail"])
        # An admin's upload is compared with every session, as before.
        adm = self.upload(body, token=self.tokens["admin"])
        self.assertEqual((adm.status, adm.json()["id"]), (200, a_id))
        # Readers see every session.
        listed = {s["id"] for s in self.get("/api/v1/sessions").json()["sessions"]}
        self.assertEqual(listed, {a_id, b.json()["id"], c.json()["id"]})


if __name__ == "__main__":
    unittest.main()
