"""Every REST endpoint of a real `traverse serve`, over HTTP."""
import gzip
import hashlib
import json
import os
import subprocess
import unittest

from harness import ServerTest, basic, run, shared_data, simulate


class UploadAndRead(ServerTest):
    def test_native_upload_reconstructed_like_the_cli(self):
        body = simulate("loop", self.tmp)
        r = self.upload(body)
        self.assertEqual(r.status, 201, r)
        s = r.json()
        self.assertEqual(r.headers["location"], f"http://127.0.0.1:{self.server.port}/api/v1/sessions/{s['id']}")
        self.assertIn(s["status"], ("queued", "processing", "done"))
        done = self.server.wait_done(s["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        self.assertGreater(done["steps"], 400)
        self.assertIn("calibration", done)
        self.assertIn("gyro_bias", done["calibration"])
        self.assertIn("quality", done)

        t = self.server.request("GET", f"/api/v1/sessions/{s['id']}/trajectory", token=self.tokens["reader"])
        self.assertEqual(t.status, 200)
        self.assertEqual(t.headers["content-type"], "application/geo+json")
        served = t.json()
        path = os.path.join(self.tmp, "loop.session.json")
        cli = json.loads(run("reconstruct", path, "-q").stdout)
        points = [f for f in served["features"] if f["geometry"]["type"] == "Point"]
        cli_points = [f for f in cli["features"] if f["geometry"]["type"] == "Point"]
        self.assertEqual(len(points), done["steps"])
        self.assertEqual(len(points), len(cli_points))
        for a, b in zip(points, cli_points):
            self.assertAlmostEqual(a["geometry"]["coordinates"][0], b["geometry"]["coordinates"][0], places=9)
            self.assertAlmostEqual(a["geometry"]["coordinates"][1], b["geometry"]["coordinates"][1], places=9)

        # The store (a GeoPackage, or PostGIS) is one GDAL reads as it is, one feature per step.
        info = subprocess.run(["ogrinfo", "-ro", "-so", self.gdal_store(), "steps"],
                              capture_output=True, text=True)
        self.assertEqual(info.returncode, 0, info.stderr)
        self.assertIn("Geometry: 3D Point", info.stdout)
        self.assertIn(f"Feature Count: {done['steps']}", info.stdout)

        # The raw bytes come back exactly.
        raw = self.server.request("GET", f"/api/v1/sessions/{s['id']}/raw", token=self.tokens["reader"])
        self.assertEqual(raw.status, 200)
        self.assertEqual(raw.body, body)
        self.assertEqual(done["raw"]["sha256"], hashlib.sha256(body).hexdigest())

        # In a projected CRS, as `traverse reconstruct --crs` writes it.
        p = self.server.request("GET", f"/api/v1/sessions/{s['id']}/trajectory?crs=EPSG:2056",
                                token=self.tokens["reader"])
        self.assertEqual(p.status, 200, p)
        cli_lv95 = json.loads(run("reconstruct", path, "-q", "--crs", "EPSG:2056").stdout)
        pp = [f for f in p.json()["features"] if f["geometry"]["type"] == "Point"]
        cp = [f for f in cli_lv95["features"] if f["geometry"]["type"] == "Point"]
        self.assertIn("2056", p.json()["crs"]["properties"]["name"])
        for a, b in list(zip(pp, cp))[::50]:
            self.assertAlmostEqual(a["geometry"]["coordinates"][0], b["geometry"]["coordinates"][0], places=3)
            self.assertAlmostEqual(a["geometry"]["coordinates"][1], b["geometry"]["coordinates"][1], places=3)
            self.assertAlmostEqual(a["properties"]["azimuth_deg"], b["properties"]["azimuth_deg"], places=6)
            self.assertAlmostEqual(a["properties"]["sigma_e_m"], b["properties"]["sigma_e_m"], places=6)
        bad = self.server.request("GET", f"/api/v1/sessions/{s['id']}/trajectory?crs=EPSG:99999",
                                  token=self.tokens["reader"])
        self.assertEqual(bad.status, 400)
        self.assertIn("99999", bad.json()["detail"])

    def test_retry_is_idempotent_and_client_id_conflicts(self):
        body = simulate("straight", self.tmp)
        first = self.upload(body)
        self.assertEqual(first.status, 201)
        again = self.upload(body)
        self.assertEqual(again.status, 200)
        self.assertEqual(again.json()["id"], first.json()["id"])
        doc = json.loads(body)
        doc["streams"]["accelerometer"]["x"][10] += 0.5  # other bytes, same client id
        other = self.upload(json.dumps(doc))
        self.assertEqual(other.status, 409, other)
        self.assertEqual(other.headers["content-type"], "application/problem+json")
        self.assertIn(doc["id"], other.json()["detail"])
        lst = self.server.request("GET", "/api/v1/sessions", token=self.tokens["reader"]).json()
        self.assertEqual(len(lst["sessions"]), 1)
        self.assertEqual(len(self.raw_files()), 1)  # the refused bytes were not kept

    def test_walker_too_tall_for_the_step_model_is_refused_at_upload(self):
        doc = json.loads(simulate("straight", self.tmp))
        doc["subject"]["leg_length_m"] = 1.45  # was accepted, then failed the job
        r = self.upload(json.dumps(doc))
        self.assertEqual(r.status, 400, r)
        self.assertIn("subject.leg_length_m: expected a leg length in metres between 0.25 and 1.4",
                      r.json()["detail"])
        self.assertEqual(self.raw_files(), [])
        doc["subject"]["leg_length_m"] = 1.4
        ok = self.upload(json.dumps(doc))
        self.assertEqual(ok.status, 201, ok)
        done = self.server.wait_done(ok.json()["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        bad = self.server.request("POST", f"/api/v1/sessions/{ok.json()['id']}/reprocess",
                                  json.dumps({"subject": {"leg_length_m": 1.45}}), token=self.tokens["admin"])
        self.assertEqual(bad.status, 400, bad)
        self.assertIn("leg_length_m", bad.json()["detail"])

    def test_gzip_body(self):
        body = simulate("straight", self.tmp)
        r = self.upload(gzip.compress(body), headers={"Content-Encoding": "gzip"})
        self.assertEqual(r.status, 201, r)
        raw = self.server.request("GET", f"/api/v1/sessions/{r.json()['id']}/raw", token=self.tokens["admin"])
        self.assertEqual(raw.body, body)

    def test_list_paging_and_filters(self):
        ids = []
        for seed in range(1, 8):
            body = simulate("straight", self.tmp, "--seed", str(seed))
            doc = json.loads(body)
            doc["id"] = f"client-{seed}"
            doc["device"]["id"] = "dev-a" if seed % 2 else "dev-b"
            r = self.upload(json.dumps(doc))
            self.assertEqual(r.status, 201, r)
            ids.append(r.json()["id"])
        seen, url, pages = [], "/api/v1/sessions?limit=3", 0
        while url:
            page = self.server.request("GET", url.replace(f"http://127.0.0.1:{self.server.port}", ""),
                                       token=self.tokens["reader"])
            self.assertEqual(page.status, 200, page)
            j = page.json()
            self.assertLessEqual(len(j["sessions"]), 3)
            seen += [s["id"] for s in j["sessions"]]
            url = j["next"]
            pages += 1
        self.assertEqual(sorted(seen), sorted(ids))  # every session exactly once
        self.assertEqual(pages, 3)
        self.assertEqual(seen, list(reversed(ids)))  # newest first
        a = self.server.request("GET", "/api/v1/sessions?device=dev-a", token=self.tokens["reader"]).json()
        self.assertEqual(len(a["sessions"]), 4)
        self.assertTrue(all(s["device_id"] == "dev-a" for s in a["sessions"]))
        bad = self.server.request("GET", "/api/v1/sessions?status=sleeping", token=self.tokens["reader"])
        self.assertEqual(bad.status, 400)
        self.assertIn("status", bad.json()["detail"])
        bad = self.server.request("GET", "/api/v1/sessions?bbox=1,2,3", token=self.tokens["reader"])
        self.assertEqual(bad.status, 400)
        self.assertIn("bbox", bad.json()["detail"])
        for box in ("nan,46,7,47", "6,46,inf,47"):
            bad = self.server.request("GET", "/api/v1/sessions?bbox=" + box, token=self.tokens["reader"])
            self.assertEqual(bad.status, 400, box)
            self.assertIn("bbox: expected four numbers", bad.json()["detail"])
        for s in ids:
            self.server.wait_done(s, self.tokens["reader"])
        # The walks are near Lausanne: a bbox elsewhere finds none, one around them all.
        far = self.server.request("GET", "/api/v1/sessions?bbox=10,10,11,11", token=self.tokens["reader"]).json()
        self.assertEqual(far["sessions"], [])
        near = self.server.request("GET", "/api/v1/sessions?bbox=6.5,46.4,6.8,46.6", token=self.tokens["reader"]).json()
        self.assertEqual(len(near["sessions"]), 7)
        done = self.server.request("GET", "/api/v1/sessions?status=done&from=2026-06-01T00:00:00Z&to=2026-06-02T00:00:00Z",
                                   token=self.tokens["reader"]).json()
        self.assertEqual(len(done["sessions"]), 7)
        later = self.server.request("GET", "/api/v1/sessions?from=2027-01-01T00:00:00Z", token=self.tokens["reader"]).json()
        self.assertEqual(later["sessions"], [])
        # A UTC day is its first instant as from, its last as to: from=D&to=D is day D.
        def count(query):
            r = self.server.request("GET", "/api/v1/sessions?" + query, token=self.tokens["reader"])
            self.assertEqual(r.status, 200, r)
            return len(r.json()["sessions"])
        self.assertEqual(count("from=2026-06-01&to=2026-06-01"), 7)
        self.assertEqual(count("to=2026-05-31"), 0)
        self.assertEqual(count("from=2026-06-02"), 0)
        for query, word in (("from=nan", "from"), ("to=2026-6-1", "to"), ("to=2026-06-31", "to"),
                            ("from=2026-06-02&to=2026-06-01", "at or before to (2026-06-01)")):
            bad = self.server.request("GET", "/api/v1/sessions?" + query, token=self.tokens["reader"])
            self.assertEqual(bad.status, 400, query)
            self.assertIn(word, bad.json()["detail"])

    def test_reprocess_delete_subjects(self):
        body = simulate("straight", self.tmp)
        sid = self.upload(body).json()["id"]
        first = self.server.wait_done(sid, self.tokens["reader"])
        r = self.server.request("POST", f"/api/v1/sessions/{sid}/reprocess",
                                json.dumps({"step_model": {"a_m": 0.1, "b_m_per_hz": 0.3}}),
                                token=self.tokens["admin"])
        self.assertEqual(r.status, 202, r)
        self.assertIn(r.json()["status"], ("queued", "processing", "done"))  # a worker may be quick
        # A reprocessed session shows its new parameters once done.
        import time
        deadline = time.time() + 60
        while time.time() < deadline:
            s = self.server.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).json()
            if s["status"] == "done" and s["params"].get("step_model"):
                break
            time.sleep(0.05)
        self.assertEqual(s["status"], "done")
        self.assertNotAlmostEqual(s["distance_m"], first["distance_m"], places=1)
        self.assertEqual(s["raw"]["sha256"], first["raw"]["sha256"])  # raw bytes untouched
        bad = self.server.request("POST", f"/api/v1/sessions/{sid}/reprocess", json.dumps({"height_m": "tall"}),
                                  token=self.tokens["admin"])
        self.assertEqual(bad.status, 400)
        self.assertIn("height_m", bad.json()["detail"])

        subj = self.server.request("PUT", "/api/v1/subjects/walker-x",
                                   json.dumps({"height_m": 1.7, "step_model": {"a_m": 0.2, "b_m_per_hz": 0.28}}),
                                   token=self.tokens["admin"])
        self.assertEqual(subj.status, 201, subj)  # created
        got = self.server.request("GET", "/api/v1/subjects/walker-x", token=self.tokens["reader"]).json()
        self.assertEqual(got["height_m"], 1.7)
        self.assertEqual(got["step_model"], {"a_m": 0.2, "b_m_per_hz": 0.28})
        bad = self.server.request("PUT", "/api/v1/subjects/walker-x", json.dumps({"height_m": 7}),
                                  token=self.tokens["admin"])
        self.assertEqual(bad.status, 400)
        self.assertIn("height_m", bad.json()["detail"])
        # A leg the step model cannot take is refused here, not by every later job of the walker.
        bad = self.server.request("PUT", "/api/v1/subjects/walker-x", json.dumps({"leg_length_m": 1.45}),
                                  token=self.tokens["admin"])
        self.assertEqual(bad.status, 400)
        self.assertIn("leg_length_m: expected a number between 0.25 and 1.4", bad.json()["detail"])
        self.assertEqual(self.server.request("GET", "/api/v1/subjects/nobody", token=self.tokens["reader"]).status, 404)

        d = self.server.request("DELETE", f"/api/v1/sessions/{sid}", token=self.tokens["admin"])
        self.assertEqual(d.status, 204)
        self.assertEqual(self.server.request("GET", f"/api/v1/sessions/{sid}", token=self.tokens["reader"]).status, 404)
        self.assertEqual(self.raw_files(), [])

    def test_subject_put_refusals_are_named_and_change_nothing(self):
        url, admin = "/api/v1/subjects/walker-y", self.tokens["admin"]
        good = {"height_m": 1.8, "leg_length_m": 0.9, "step_model": {"a_m": 0.25, "b_m_per_hz": 0.27}}
        self.assertEqual(self.server.request("PUT", url, json.dumps(good), token=admin).status, 201)
        before = self.server.request("GET", url, token=admin).json()
        for body, status, says in [
            ("not json", 400, "expected a JSON object"),
            ("[1, 2]", 400, "expected a JSON object"),
            ({"colour": "red"}, 400, "unknown member 'colour'"),
            ({"id": "someone-else"}, 400, "is not the subject of the URL ('walker-y')"),
            ({"height_m": "tall"}, 400, "height_m: expected a number between"),
            ({"step_model": {"a_m": 0.2}}, 400, "step_model: expected"),
            # Half a model (one member null) was read as a number: the server aborted.
            ({"step_model": {"a_m": None, "b_m_per_hz": 0.3}}, 400, "two numbers) or null"),
            ({"step_model": {"a_m": 0.3, "b_m_per_hz": None}}, 400, "two numbers) or null"),
            ({"step_model": {"a_m": "x", "b_m_per_hz": 0.3}}, 400, "step_model.a_m: expected a number"),
            ({"step_model": {"a_m": 1.5, "b_m_per_hz": 0.5}}, 400, "(the step at 1.8 Hz) must be between"),
        ]:
            text = body if isinstance(body, str) else json.dumps(body)
            r = self.server.request("PUT", url, text, token=admin)
            self.assertEqual(r.status, status, (body, r))
            self.assertIn(says, r.json()["detail"], body)
        self.assertEqual(self.server.request("GET", url, token=admin).json(), before)
        self.assertEqual(self.server.request("PUT", url, "{}", token=self.tokens["reader"]).status, 403)
        self.assertEqual(self.server.request("DELETE", url, token=admin).status, 405)
        self.assertEqual(self.server.request("GET", "/api/v1/subjects/a/b", token=admin).status, 404)
        # Clearing: null members and a null model.
        r = self.server.request("PUT", url, json.dumps({"height_m": None, "step_model": None}), token=admin)
        self.assertEqual(r.status, 200, r)
        got = self.server.request("GET", url, token=admin).json()
        self.assertIsNone(got.get("height_m"))
        self.assertIsNone(got.get("step_model"))
        self.assertEqual(got["leg_length_m"], 0.9)

    def test_subject_step_model_learnt_and_used(self):
        # A walk with GNSS teaches the subject's step model; the store keeps it for the next one.
        body = simulate("loop", self.tmp)
        sid = self.upload(body).json()["id"]
        done = self.server.wait_done(sid, self.tokens["reader"])
        subject = done["subject_id"]
        s = self.server.request("GET", f"/api/v1/subjects/{subject}", token=self.tokens["reader"])
        self.assertEqual(s.status, 200, s)
        self.assertIsNotNone(s.json()["step_model"])
        self.assertEqual(s.json()["sessions_learnt"], 1)

    def test_health_metrics_openapi(self):
        h = self.server.request("GET", "/healthz")
        self.assertEqual(h.status, 200)
        self.assertEqual(h.json()["status"], "ok")
        self.server.request("GET", "/api/v1/sessions", token=self.tokens["reader"])
        m = self.server.request("GET", "/metrics")
        self.assertEqual(m.status, 200)
        text = m.body.decode()
        self.assertIn('traverse_http_requests_total{method="GET",route="sessions",status="200"} 1', text)
        self.assertIn("traverse_queue_depth 0", text)
        self.assertIn("traverse_http_request_duration_seconds_bucket", text)
        o = self.server.request("GET", "/api/v1/openapi.json")
        self.assertEqual(o.status, 200)
        doc = o.json()
        self.assertTrue(doc["openapi"].startswith("3.0"))
        for p in ("/sessions", "/sessions/{id}", "/sessions/{id}/trajectory", "/sessions/{id}/raw",
                  "/sessions/{id}/reprocess", "/subjects/{id}", "/push/sensorlogger"):
            self.assertIn(p, doc["paths"], p)

    def test_basic_auth_and_query_token(self):
        r = self.server.request("GET", "/api/v1/sessions", headers={"Authorization": basic(self.tokens["reader"])})
        self.assertEqual(r.status, 200)
        r = self.server.request("GET", "/api/v1/sessions?token=" + self.tokens["reader"])
        self.assertEqual(r.status, 200)
        r = self.server.request("GET", "/api/v1/sessions", headers={"Authorization": basic("trv_wrong")})
        self.assertEqual(r.status, 401)
        self.assertIn("basic", r.headers["www-authenticate"].lower())


class GetSensorDataUpload(ServerTest):
    def test_ipin_logfile(self):
        data = shared_data()
        if not data:
            self.skipTest("../shared/data is absent: no IPIN logfile to upload")
        path = os.path.join(data, "ipin2023-t3", "IPIN2023_T3_TrainingTrial01_repetition01.txt")
        with open(path, "rb") as f:
            body = f.read()
        r = self.upload(body, content_type="text/plain")
        self.assertEqual(r.status, 201, r)
        self.assertEqual(r.json()["format"], "getsensordata")
        done = self.server.wait_done(r.json()["id"], self.tokens["reader"])
        self.assertEqual(done["status"], "done", done.get("error"))
        cli = json.loads(run("reconstruct", path, "-q").stdout)
        n = sum(1 for f in cli["features"] if f["geometry"]["type"] == "Point")
        self.assertEqual(done["steps"], n)


class PublicRead(ServerTest):
    server_args = ("--public-read",)

    def test_reads_need_no_token_but_writes_do(self):
        self.assertEqual(self.server.request("GET", "/api/v1/sessions").status, 200)
        r = self.server.request("POST", "/api/v1/sessions", b"{}", {"Content-Type": "application/json"})
        self.assertEqual(r.status, 401)


if __name__ == "__main__":
    unittest.main()
