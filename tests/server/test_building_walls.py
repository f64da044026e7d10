"""The building's walls learnt from the sessions stored there, over HTTP: each finished session
keeps its walls' evidence; a session starting where three or more went gets their grid."""
import json
import math
import os
import time
import unittest

from harness import ServerTest, run, simulate


def pooled_azimuth(walls):
    c = sum(w["concentration"] * w["straight_m"] * math.cos(math.radians(4 * w["azimuth_deg"])) for w in walls)
    s = sum(w["concentration"] * w["straight_m"] * math.sin(math.radians(4 * w["azimuth_deg"])) for w in walls)
    return math.degrees(math.atan2(s, c)) / 4 % 90


def apart_deg(a, b):
    """Between two wall azimuths (the four walls: modulo 90°)."""
    d = (a - b) % 90
    return min(d, 90 - d)


class BuildingWalls(ServerTest):
    def upload_loop(self, seed):
        # No subject: what a session teaches a walker's step model would change its reprocessing.
        session = json.loads(simulate("loop", self.tmp, "--seed", str(seed)))
        del session["subject"]["id"]
        r = self.upload(json.dumps(session))
        self.assertEqual(r.status, 201, r)
        done = self.server.wait_done(r.json()["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        return done

    def step_azimuths(self, sid):
        served = self.server.request("GET", f"/api/v1/sessions/{sid}/trajectory", token=self.tokens["reader"])
        self.assertEqual(served.status, 200)
        return [f["properties"]["azimuth_deg"] for f in served.json()["features"] if f["geometry"]["type"] == "Point"]

    def test_the_fourth_session_gets_the_walls_of_the_first_three(self):
        # The simulated loop goes round a block along its four sides, at the same place each time.
        first = [self.upload_loop(seed) for seed in (1, 2, 3)]
        for done in first:
            self.assertNotIn("building_grid", done["calibration"])  # fewer than three before it
            walls = done["calibration"]["walls"]
            self.assertGreater(walls["concentration"], 0.9)
            self.assertGreater(walls["straight_m"], 200)
        expected = pooled_azimuth([d["calibration"]["walls"] for d in first])
        self.assertLess(apart_deg(expected, 20.0), 1.5)  # the simulator's block is 20° from north
        # The walls a session finds are the block's, whatever seed the sensors' noise got.
        for done in first:
            self.assertLess(apart_deg(done["calibration"]["walls"]["azimuth_deg"], expected), 3)

        fourth = self.upload_loop(4)
        grid = fourth["calibration"]["building_grid"]
        self.assertEqual(grid["source"], "learnt")
        self.assertEqual(grid["learnt_from_sessions"], 3)
        self.assertAlmostEqual(grid["azimuth_deg"], expected, places=6)
        self.assertGreater(grid["aligned_steps"], 100)
        # learn_walls false keeps the session to its own sensors.
        sid = fourth["id"]
        learnt = self.step_azimuths(sid)
        r = self.server.request("POST", f"/api/v1/sessions/{sid}/reprocess", json.dumps({"learn_walls": False}),
                                token=self.tokens["admin"])
        self.assertEqual(r.status, 202, r)
        deadline = time.time() + 60
        while time.time() < deadline:
            s = self.server.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()
            if s["status"] == "done" and s["params"].get("learn_walls") is False:
                break
            time.sleep(0.05)
        self.assertEqual(s["params"].get("learn_walls"), False)
        self.assertNotIn("building_grid", s["calibration"])
        # The walls the session adds to the building's are its own, seen without the grid, in
        # both runs (a second pass when the grid was learnt).
        for k in ("azimuth_deg", "concentration", "straight_m"):
            self.assertAlmostEqual(s["calibration"]["walls"][k], fourth["calibration"]["walls"][k], places=9)
        # The learnt grid had moved the walk.
        own = self.step_azimuths(sid)
        self.assertEqual(len(own), len(learnt))
        self.assertGreater(max(abs((a - b + 180) % 360 - 180) for a, b in zip(own, learnt)), 0.1)

        bad = self.server.request("POST", f"/api/v1/sessions/{sid}/reprocess", json.dumps({"learn_walls": "yes"}),
                                  token=self.tokens["admin"])
        self.assertEqual(bad.status, 400)
        self.assertIn("learn_walls", bad.json()["detail"])

    def push_live(self, lines):
        """Pushes the messages as Sensor Logger would; returns the live session as served."""
        sid = None
        for m in lines:
            r = self.server.request("POST", "/api/v1/push/sensorlogger", m, {"Content-Type": "application/json"},
                                    token=self.tokens["device"])
            self.assertEqual(r.status, 200, r)
            sid = r.json()["session_id"]
        time.sleep(0.6)  # the live rows are stored at most twice a second: a repeat stores them
        self.server.request("POST", "/api/v1/push/sensorlogger", lines[-1], {"Content-Type": "application/json"},
                            token=self.tokens["device"])
        live = self.server.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()
        self.assertEqual(live["status"], "live")
        return live

    def loop_messages(self, seed):
        out = os.path.join(self.tmp, f"loop{seed}.ndjson")
        run("simulate", "loop", "--seed", str(seed), "-o", out, "--as", "sensorlogger-push")
        with open(out, "rb") as f:
            return f.read().splitlines()

    def test_a_live_push_learns_the_place_from_its_first_fix(self):
        # Three loops stored first; then the same walk pushed live from Sensor Logger, which
        # sends no position before its first fix.
        first = [self.upload_loop(seed) for seed in (1, 2, 3)]
        expected = pooled_azimuth([d["calibration"]["walls"] for d in first])
        cal = self.push_live(self.loop_messages(4))["calibration"]
        self.assertEqual(cal["declination"]["source"], "wmm")  # from the first fix on
        self.assertGreater(abs(cal["declination"]["deg"]), 0.5)
        self.assertEqual(cal["building_grid"]["source"], "learnt")
        self.assertEqual(cal["building_grid"]["learnt_from_sessions"], 3)
        self.assertAlmostEqual(cal["building_grid"]["azimuth_deg"], expected, places=6)
        self.assertGreater(cal["building_grid"]["aligned_steps"], 100)

    def test_fixes_without_an_accuracy_give_the_field_but_not_the_building(self):
        # The declination varies over hundreds of kilometres: any fix places it. Which building
        # the walk is in needs a fix known to within 30 m.
        for seed in (1, 2, 3):
            self.upload_loop(seed)
        lines = []
        for m in self.loop_messages(4):
            msg = json.loads(m)
            for p in msg["payload"]:
                if p["name"] == "location":
                    del p["values"]["horizontalAccuracy"]
            lines.append(json.dumps(msg).encode())
        cal = self.push_live(lines)["calibration"]
        self.assertEqual(cal["declination"]["source"], "wmm")
        self.assertGreater(abs(cal["declination"]["deg"]), 0.5)
        self.assertNotIn("building_grid", cal)


if __name__ == "__main__":
    unittest.main()
