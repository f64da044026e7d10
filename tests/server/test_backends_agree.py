"""The same uploads, in the same order, to a server on a GeoPackage and to one on PostgreSQL:
their WFS and OGC API – Features answers are the same, feature for feature, id for id, page for
page (each store draws its own session ids; those are mapped before comparing).

PostgreSQL registration only (ctest: server.test_backends_agree.postgres); skipped without a
cluster."""
import json
import os
import re
import shutil
import tempfile
import unittest

from harness import POSTGRES, Server, drop_database, fresh_database, run, simulate

TABLES = ("steps", "trajectories", "gnss_fixes", "control_points")


@unittest.skipUnless(POSTGRES, "compares the GeoPackage with PostgreSQL (TRAVERSE_TEST_STORE=postgres)")
class BackendsAgree(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="traverse-agree-")
        cls.uri = fresh_database()
        walks = [simulate(s, cls.tmp, "--seed", "3") for s in ("loop", "straight")]
        cls.servers, cls.tokens, cls.ids = [], [], []
        for name, store in (("gpkg", None), ("postgres", cls.uri)):
            data = os.path.join(cls.tmp, name)
            where = ["--store", store] if store else ["--data", data]
            token = run("token", "create", *where, "--name", "reader", "--role", "admin").stdout
            token = token.strip().splitlines()[-1]
            # One worker, each walk done before the next is sent: both stores write the same
            # rows in the same order, so their feature ids agree.
            server = Server(data, "--workers", "1", "--public-url", "http://traverse.test",
                            store=store).start()
            ids = []
            for body in walks:
                r = server.request("POST", "/api/v1/sessions", body,
                                   {"Content-Type": "application/json"}, token=token)
                assert r.status == 201, r
                ids.append(r.json()["id"])
                assert server.wait_done(ids[-1], token)["status"] == "done"
            cls.servers.append(server)
            cls.tokens.append(token)
            cls.ids.append(ids)

    @classmethod
    def tearDownClass(cls):
        for s in cls.servers:
            s.stop()
        drop_database(cls.uri)
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def answers(self, path):
        """The two servers' answers to `path`, the PostgreSQL one with the GeoPackage's session
        ids, and the moment of answering (WFS timeStamp) blanked."""
        out = []
        for i, server in enumerate(self.servers):
            r = server.request("GET", path, token=self.tokens[i])
            self.assertEqual(r.status, 200, (path, r))
            body = r.body.decode()
            for theirs, ours in zip(self.ids[i], self.ids[0]):
                body = body.replace(theirs, ours)
            body = re.sub(r'timeStamp="[^"]*"', 'timeStamp=""', body)
            out.append(re.sub(r'"timeStamp":"[^"]*"', '"timeStamp":""', body))
        return out

    def test_wfs_pages_are_the_same(self):
        for table in TABLES:
            for version, paging in (("2.0.0", "count=150&startIndex={}"),
                                    ("1.1.0", "maxFeatures=150&startIndex={}")):
                for start in (0, 150, 300):
                    for fmt in ("application/json", "text/xml; subtype=gml/3.2" if version == "2.0.0"
                                else "text/xml; subtype=gml/3.1.1"):
                        path = (f"/wfs?service=WFS&version={version}&request=GetFeature&typeNames="
                                f"traverse:{table}&typeName=traverse:{table}&" +
                                paging.format(start) + "&outputFormat=" + fmt.replace(" ", "%20"))
                        gpkg, pg = self.answers(path)
                        self.assertEqual(gpkg, pg, path)
            # Hits: the same number matched.
            gpkg, pg = self.answers(f"/wfs?service=WFS&version=2.0.0&request=GetFeature&"
                                    f"typeNames=traverse:{table}&resultType=hits")
            self.assertEqual(gpkg, pg, table)

    def test_ogc_api_pages_are_the_same(self):
        for table in TABLES:
            path = f"/ogc/collections/{table}/items?limit=200&f=json"
            pages = 0
            while path and pages < 10:
                gpkg, pg = self.answers(path)
                self.assertEqual(gpkg, pg, path)
                doc = json.loads(gpkg)
                nxt = [l["href"] for l in doc.get("links", []) if l.get("rel") == "next"]
                path = nxt[0].replace("http://traverse.test", "") if nxt else None
                pages += 1
            self.assertGreater(pages, 0)
            # One feature by its id, and the collection's extent.
            first = json.loads(self.answers(f"/ogc/collections/{table}/items?limit=1&f=json")[0])
            if first["features"]:
                fid = first["features"][0]["id"]
                gpkg, pg = self.answers(f"/ogc/collections/{table}/items/{fid}?f=json")
                self.assertEqual(gpkg, pg, table)
            gpkg, pg = self.answers(f"/ogc/collections/{table}?f=json")
            self.assertEqual(gpkg, pg, table)

    def test_filters_agree(self):
        # The middle of the steps' extent: some steps in, some out.
        doc = json.loads(self.answers("/ogc/collections/steps?f=json")[0])
        x0, y0, x1, y1 = doc["extent"]["spatial"]["bbox"][0][:4]
        box = ",".join(f"{v:.6f}" for v in (x0 + (x1 - x0) / 4, y0 + (y1 - y0) / 4,
                                            x1 - (x1 - x0) / 4, y1 - (y1 - y0) / 4))
        for path in (f"/ogc/collections/steps/items?bbox={box}&limit=500&f=json",
                     "/ogc/collections/steps/items?motion=forward&limit=100&f=json",
                     "/wfs?service=WFS&version=2.0.0&request=GetFeature&typeNames=traverse:steps"
                     "&sortBy=time%20DESC&count=100&outputFormat=application/json",
                     f"/wfs?service=WFS&version=2.0.0&request=GetFeature&typeNames=traverse:steps"
                     f"&bbox={box},urn:ogc:def:crs:OGC:1.3:CRS84&outputFormat=application/json"):
            gpkg, pg = self.answers(path)
            self.assertEqual(gpkg, pg, path)
            self.assertGreater(len(json.loads(gpkg)["features"]), 0, path)


if __name__ == "__main__":
    unittest.main()
