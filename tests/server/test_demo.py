"""`make run`'s first start (`traverse serve --demo`): an admin token shown once, a line to try
it, one simulated walk reconstructed and served; a second start adds neither."""
import os
import re
import shutil
import sqlite3
import tempfile
import unittest
import urllib.parse

from harness import Server


class Demo(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="traverse-test-")
        self.data = os.path.join(self.tmp, "data")
        self.server = None

    def tearDown(self):
        if self.server and self.server.proc and self.server.proc.poll() is None:
            self.server.stop()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def start(self):
        self.server = Server(self.data, "--demo").start()
        return getattr(self.server, "stdout_lines", [])

    def test_first_start_gives_a_token_and_a_walk_and_the_second_neither(self):
        lines = self.start()
        shown = [m.group(1) for l in lines
                 if (m := re.match(r"admin token \(shown once, keep it\): (\S+)$", l.strip()))]
        self.assertEqual(len(shown), 1, lines)
        token = shown[0]
        # The line to try names the token and the server's own address, and works as printed.
        tries = [l.strip() for l in lines if l.startswith("try: curl ")]
        self.assertEqual(len(tries), 1, lines)
        m = re.fullmatch(r"try: curl -H 'Authorization: Bearer (\S+)' (\S+)", tries[0])
        self.assertIsNotNone(m, tries[0])
        self.assertEqual(m.group(1), token)
        url = urllib.parse.urlsplit(m.group(2))
        self.assertEqual(url.port, self.server.port)
        listing = self.server.request("GET", url.path, token=token)
        self.assertEqual(listing.status, 200, listing)
        sessions = listing.json()["sessions"]
        self.assertEqual(len(sessions), 1, sessions)
        self.assertEqual(sessions[0]["client_id"], "demo-loop")

        done = self.server.wait_done(sessions[0]["id"], token)
        self.assertEqual(done["status"], "done", done.get("error"))
        self.assertGreater(done["steps"], 100)
        # The token is an admin's: reprocessing is for admins only.
        r = self.server.request("POST", f"/api/v1/sessions/{sessions[0]['id']}/reprocess",
                                token=token)
        self.assertEqual(r.status, 202, r)
        done = self.server.wait_done(sessions[0]["id"], token)
        self.assertEqual(done["status"], "done", done.get("error"))
        items = self.server.request("GET", "/ogc/collections/steps/items?limit=5", token=token)
        self.assertEqual(items.status, 200, items)
        self.assertEqual(len(items.json()["features"]), 5)
        self.assertIn("loaded a simulated walk as session " + sessions[0]["id"],
                      self.server.read_log())
        self.server.stop()

        # The GeoPackage holds the walk's steps (it opens in QGIS as it is: test_qgis).
        db = sqlite3.connect(os.path.join(self.data, "traverse.gpkg"))
        try:
            (n,) = db.execute("SELECT count(*) FROM steps").fetchone()
        finally:
            db.close()
        self.assertEqual(n, done["steps"])

        lines = self.start()
        self.assertFalse([l for l in lines if "token" in l], lines)
        again = self.server.request("GET", "/api/v1/sessions", token=token)
        self.assertEqual(again.status, 200, again)
        self.assertEqual([s["id"] for s in again.json()["sessions"]], [sessions[0]["id"]])


if __name__ == "__main__":
    unittest.main()
