"""SQL injection and XML external entities in every parameter and body: refused with 400 (or,
for a text value that is simply a string, matching nothing) and nothing changes."""
import os
import sqlite3
import urllib.parse
from xml.sax.saxutils import escape

from gis import WalksTest

SQL = ["'; DROP TABLE steps; --", "1 OR 1=1", "steps) OR (1=1", "\" OR \"\"=\"", "1; DELETE FROM sessions",
       "length_m; DROP TABLE steps"]

XXE = """<?xml version="1.0"?>
<!DOCTYPE foo [ <!ENTITY xxe SYSTEM "file:///etc/passwd"> ]>
<wfs:GetFeature service="WFS" version="2.0.0" xmlns:wfs="http://www.opengis.net/wfs/2.0"
  xmlns:fes="http://www.opengis.net/fes/2.0">
  <wfs:Query typeNames="traverse:steps">
    <fes:Filter><fes:PropertyIsEqualTo><fes:ValueReference>motion</fes:ValueReference>
      <fes:Literal>&xxe;</fes:Literal></fes:PropertyIsEqualTo></fes:Filter>
  </wfs:Query>
</wfs:GetFeature>"""

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
<!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">]>
<wfs:GetCapabilities service="WFS" xmlns:wfs="http://www.opengis.net/wfs/2.0">&lol3;</wfs:GetCapabilities>"""


class Injection(WalksTest):
    def snapshot(self):
        counts = {t: int(self.query(f"SELECT count(*) FROM {t}")[0][0])
                  for t in ("steps", "trajectories", "gnss_fixes", "control_points", "sessions", "tokens")}
        if not self.store_uri:  # the GeoPackage's own check (PostgreSQL keeps its pages itself)
            con = sqlite3.connect(os.path.join(self.data, "traverse.gpkg"))
            self.assertEqual(con.execute("PRAGMA integrity_check").fetchone()[0], "ok")
            con.close()
        return counts

    def get(self, path, query):
        return self.server.request("GET", path + "?" + query, token=self.tokens["reader"])

    def test_wfs_parameters(self):
        before = self.snapshot()
        base = "SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
        for s in SQL:
            v = urllib.parse.quote(s)
            for q in (f"SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES={v}",
                      f"{base}&SORTBY={v}", f"{base}&RESOURCEID={v}", f"{base}&BBOX={v}",
                      f"{base}&COUNT={v}", f"{base}&STARTINDEX={v}", f"{base}&SRSNAME={v}",
                      f"{base}&PROPERTYNAME={v}",
                      f"SERVICE=WFS&VERSION=2.0.0&REQUEST=DescribeFeatureType&TYPENAMES={v}"):
                r = self.get("/wfs", q)
                self.assertEqual(r.status, 400, (q, r.body[:300]))
            # A filter on a property whose name is SQL: refused; a text literal that is SQL: no match.
            bad_name = ('<fes:Filter xmlns:fes="http://www.opengis.net/fes/2.0"><fes:PropertyIsEqualTo>'
                        f'<fes:ValueReference>{escape(s)}</fes:ValueReference><fes:Literal>1</fes:Literal>'
                        '</fes:PropertyIsEqualTo></fes:Filter>')
            r = self.get("/wfs", base + "&FILTER=" + urllib.parse.quote(bad_name))
            self.assertEqual(r.status, 400, (s, r.body[:300]))
            literal = ('<fes:Filter xmlns:fes="http://www.opengis.net/fes/2.0"><fes:PropertyIsEqualTo>'
                       '<fes:ValueReference>session_id</fes:ValueReference>'
                       f'<fes:Literal>{escape(s)}</fes:Literal>'
                       '</fes:PropertyIsEqualTo></fes:Filter>')
            r = self.get("/wfs", base + "&RESULTTYPE=hits&FILTER=" + urllib.parse.quote(literal))
            self.assertEqual(r.status, 200, r.body[:300])
            self.assertIn(b'numberMatched="0"', r.body)
            numeric = literal.replace("session_id", "length_m")
            self.assertEqual(self.get("/wfs", base + "&FILTER=" + urllib.parse.quote(numeric)).status, 400)
        self.assertEqual(self.snapshot(), before)

    def test_ogc_parameters(self):
        before = self.snapshot()
        for s in SQL:
            v = urllib.parse.quote(s)
            for q in (f"limit={v}", f"bbox={v}", f"datetime={v}", f"crs={v}", f"bbox-crs={v}&bbox=1,2,3,4",
                      f"offset={v}", f"{v}=1"):
                r = self.get("/ogc/collections/steps/items", q)
                self.assertEqual(r.status, 400, (q, r.body[:300]))
            r = self.get("/ogc/collections/steps/items", f"session_id={v}")
            self.assertEqual(r.status, 200)
            self.assertEqual(r.json()["numberMatched"], 0)
            r = self.server.request("GET", "/ogc/collections/" + v + "/items", token=self.tokens["reader"])
            self.assertEqual(r.status, 404)
            r = self.server.request("GET", "/ogc/collections/steps/items/" + v, token=self.tokens["reader"])
            self.assertIn(r.status, (400, 404))
        self.assertEqual(self.snapshot(), before)

    def test_rest_parameters(self):
        before = self.snapshot()
        for s in SQL:
            v = urllib.parse.quote(s)
            for q in (f"device={v}", f"subject={v}"):
                r = self.get("/api/v1/sessions", q)
                self.assertEqual(r.status, 200)
                self.assertEqual(r.json()["sessions"], [])
            for q in (f"status={v}", f"from={v}", f"to={v}", f"bbox={v}", f"limit={v}", f"after={v}"):
                r = self.get("/api/v1/sessions", q)
                self.assertEqual(r.status, 400, (q, r.body[:300]))
            r = self.server.request("GET", "/api/v1/sessions/" + v, token=self.tokens["reader"])
            self.assertEqual(r.status, 404)
            r = self.server.request("GET", f"/api/v1/sessions/{self.sessions[0]}/trajectory?crs={v}",
                                    token=self.tokens["reader"])
            self.assertEqual(r.status, 400)
        self.assertEqual(self.snapshot(), before)

    def test_xml_external_entities(self):
        before = self.snapshot()
        for body in (XXE, BILLION_LAUGHS):
            r = self.server.request("POST", "/wfs", body, {"Content-Type": "text/xml"}, token=self.tokens["reader"])
            self.assertEqual(r.status, 400, r.body[:300])
            self.assertNotIn(b"root:", r.body)
        q = "SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&FILTER=" + urllib.parse.quote(
            XXE.split("<fes:Filter>")[0].split("<wfs:GetFeature")[0] +
            '<fes:Filter xmlns:fes="http://www.opengis.net/fes/2.0"><fes:PropertyIsEqualTo>'
            '<fes:ValueReference>motion</fes:ValueReference><fes:Literal>&xxe;</fes:Literal>'
            '</fes:PropertyIsEqualTo></fes:Filter>')
        r = self.get("/wfs", q)
        self.assertEqual(r.status, 400)
        self.assertNotIn(b"root:", r.body)
        self.assertEqual(self.snapshot(), before)


if __name__ == "__main__":
    import unittest
    unittest.main()
