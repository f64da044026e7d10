"""Issue 26, findings 4, 5 and 11 as the parser and the database see them: a WFS filter's cost is
bounded before it runs (its terms and spatial operators are counted), every feature query has a
deadline, a WFS XML request holds a bounded number of WFS/FES/GML/OWS elements, no SQLite text
reaches a client, and a CRS a request names is one of PROJ's database, never a file PROJ opens.
"""
import math
import re
import urllib.parse
import xml.etree.ElementTree as ET

from gis import WalksTest
from harness import run

NS = ('xmlns:wfs="http://www.opengis.net/wfs/2.0" xmlns:fes="http://www.opengis.net/fes/2.0" '
      'xmlns:gml="http://www.opengis.net/gml/3.2"')
OWS = "{http://www.opengis.net/ows/1.1}"


def get_feature(inner, typename="traverse:steps", extra=""):
    return (f'<wfs:GetFeature service="WFS" version="2.0.0" {NS}{extra}>'
            f'<wfs:Query typeNames="{typename}">{inner}</wfs:Query></wfs:GetFeature>')


def lv95_box(i):
    x, y = 2500000 + 200 * (i % 30), 1150000 + 200 * (i // 30)
    return ('<fes:BBOX><fes:ValueReference>geom</fes:ValueReference>'
            f'<gml:Envelope srsName="EPSG:2056"><gml:lowerCorner>{x} {y}</gml:lowerCorner>'
            f'<gml:upperCorner>{x + 150} {y + 150}</gml:upperCorner></gml:Envelope></fes:BBOX>')


def equal_to(i):
    return ('<fes:PropertyIsEqualTo><fes:ValueReference>index</fes:ValueReference>'
            f'<fes:Literal>{i}</fes:Literal></fes:PropertyIsEqualTo>')


def any_of(terms):
    return "<fes:Filter><fes:Or>" + "".join(terms) + "</fes:Or></fes:Filter>"


class Hardening(WalksTest):
    def post(self, body, content_type="text/xml"):
        return self.server.request("POST", "/wfs", body, {"Content-Type": content_type},
                                   token=self.tokens["reader"])

    def exception(self, r, status=400):
        """The OWS exception report's (code, locator, text), after the common checks."""
        self.assertEqual(r.status, status, r.body[:600])
        self.assert_no_internals(r.body)
        e = ET.fromstring(r.body).find(OWS + "Exception")
        self.assertIsNotNone(e, r.body[:600])
        return e.get("exceptionCode"), e.get("locator"), e.find(OWS + "ExceptionText").text

    def assert_no_internals(self, body):
        text = body.decode(errors="replace")
        for word in ("SELECT", "sqlite", "SQLITE", "rtree_", "root:", "PROJ says"):
            self.assertNotIn(word, text)

    def assert_alive(self):
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)
        r = self.post(get_feature("", extra=' count="1"'))
        self.assertEqual(r.status, 200, r.body[:300])

    # --- Finding 4: the filter's size is bounded -------------------------------------------------

    def test_a_filter_of_900_boxes_is_refused_naming_the_limit(self):
        code, locator, text = self.exception(self.post(get_feature(any_of(map(lv95_box, range(900))))))
        self.assertEqual(code, "OperationProcessingFailed")
        self.assertIn("900 spatial operators", text)
        self.assertIn("at most 16", text)
        # As a KVP FILTER (a form body: no URL holds it) the same, with the parameter as locator.
        form = urllib.parse.urlencode({"SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature",
                                       "TYPENAMES": "traverse:steps",
                                       "FILTER": any_of(map(lv95_box, range(900))).replace(
                                           "<fes:Filter>", f"<fes:Filter {NS}>", 1)})
        code, locator, text = self.exception(self.post(form, "application/x-www-form-urlencoded"))
        self.assertEqual((code, locator), ("OperationProcessingFailed", "filter"))
        self.assertIn("at most 16", text)
        # Sixteen boxes are a filter still.
        r = self.post(get_feature(any_of(map(lv95_box, range(16)))))
        self.assertEqual(r.status, 200, r.body[:600])
        self.assert_alive()

    def test_a_filter_of_1001_terms_is_400_without_sql(self):
        # Today's main answered 500 with SQLite's "Expression tree is too large" and the SELECT.
        code, _, text = self.exception(self.post(get_feature(any_of(map(equal_to, range(1001))))))
        self.assertEqual(code, "OperationProcessingFailed")
        self.assertIn("1002 terms", text)  # the Or and its operands
        self.assertIn("at most 500", text)
        # At the limit, a long Or runs.
        r = self.post(get_feature(any_of(map(equal_to, range(499)))))
        self.assertEqual(r.status, 200, r.body[:600])
        # Nested: 32 Ors overflowed SQLite's parser stack (500 with the SQL); 16 levels run.
        def nested(levels):
            f = lv95_box(0)
            for i in range(levels):
                f = f"<fes:Or>{equal_to(i)}{f}</fes:Or>" if i % 2 else f"<fes:Not>{f}</fes:Not>"
            return get_feature(f"<fes:Filter>{f}</fes:Filter>")
        self.assertEqual(self.post(nested(16)).status, 200)
        for levels in (17, 40):
            code, _, text = self.exception(self.post(nested(levels)))
            self.assertEqual(code, "OperationProcessingFailed")
            self.assertIn(f"nest {levels} deep; at most 16 levels", text)
        self.assert_alive()

    def test_no_filter_or_parameter_reaches_the_client_as_sqlite_text(self):
        q = {"SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature", "TYPENAMES": "traverse:steps"}
        like = ('<fes:Filter xmlns:fes="http://www.opengis.net/fes/2.0"><fes:PropertyIsLike wildCard="*" '
                'singleChar="?" escapeChar="\\"><fes:ValueReference>motion</fes:ValueReference>'
                f'<fes:Literal>{"*a" * 30000}</fes:Literal></fes:PropertyIsLike></fes:Filter>')
        cases = [
            dict(q, FILTER=like),                                  # SQLite: pattern too complex
            dict(q, SORTBY=",".join(["index"] * 3000)),            # SQLite: ORDER BY too long
            dict(q, RESOURCEID=",".join(f"steps.{i}" for i in range(40000))),  # too many variables
            dict(q, TYPENAMES=",".join(["traverse:steps"] * 50)),  # fifty counts of the table
        ]
        for params in cases:
            r = self.post(urllib.parse.urlencode(params), "application/x-www-form-urlencoded")
            self.assertIn(r.status, (200, 400), (list(params)[-1], r.body[:400]))
            self.assert_no_internals(r.body)
            if r.status == 400:
                self.assertRegex(r.body, rb"at most \d+|more than \d+")
        self.assert_alive()

    # --- Finding 5: a WFS XML request is parsed within bounds -----------------------------------

    def test_elements_past_the_cap_stop_the_parse(self):
        names = "<wfs:PropertyName>geom</wfs:PropertyName>" * 20000  # 820 kB, all WFS
        code, _, text = self.exception(self.post(get_feature(names)))
        self.assertEqual(code, "OperationParsingFailed")
        self.assertIn("more than 10000 XML elements", text)
        self.assert_alive()

    def test_elements_of_no_wfs_vocabulary_are_refused_naming_them(self):
        # A body of <x/> (the 60 MB one took 2.6 GB and was answered 200): the first one ends it.
        junk = get_feature("", extra="").replace("</wfs:GetFeature>", "<x/>" * 200000 + "</wfs:GetFeature>")
        code, _, text = self.exception(self.post(junk))
        self.assertEqual(code, "OperationParsingFailed")
        self.assertIn("<x> (line 1) is not a WFS, FES, GML or OWS element", text)
        # Another namespace, named with it.
        other = get_feature('<evil:thing xmlns:evil="http://example.org/evil"/>')
        code, _, text = self.exception(self.post(other))
        self.assertIn("<evil:thing>", text)
        self.assertIn("http://example.org/evil", text)
        # In a KVP FILTER too, with the parameter as locator.
        q = urllib.parse.urlencode({
            "SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature", "TYPENAMES": "traverse:steps",
            "FILTER": '<fes:Filter xmlns:fes="http://www.opengis.net/fes/2.0"><fes:Not><y/></fes:Not></fes:Filter>'})
        r = self.server.request("GET", "/wfs?" + q, token=self.tokens["reader"])
        code, locator, text = self.exception(r)
        self.assertEqual((code, locator), ("InvalidParameterValue", "filter"))
        self.assertIn("<y>", text)
        self.assert_alive()

    def test_what_clients_send_is_still_read(self):
        index = ('<PropertyIsLessThan><ValueReference>index</ValueReference><Literal>3</Literal>'
                 '</PropertyIsLessThan>')
        fes_index = ('<fes:PropertyIsLessThan><fes:ValueReference>index</fes:ValueReference>'
                     '<fes:Literal>3</fes:Literal></fes:PropertyIsLessThan>')
        forms = [
            # An un-namespaced POST body, as hand-written requests come.
            ('POST', f'<GetFeature service="WFS" version="2.0.0"><Query typeNames="traverse:steps">'
                     f'<Filter>{index}</Filter></Query></GetFeature>'),
            # KVP filters without declarations: none, and the usual prefix left undeclared.
            ('GET', f'<Filter>{index}</Filter>'),
            ('GET', f'<fes:Filter>{fes_index}</fes:Filter>'),
            # A default namespace (GDAL writes them so).
            ('GET', f'<Filter xmlns="http://www.opengis.net/fes/2.0">{index}</Filter>'),
            # OWSLib's PostRequest_2_0_0: its own prefix, typenames in lower case, PropertyName
            # without a namespace.
            ('POST', '<wfs20:GetFeature xmlns:wfs20="http://www.opengis.net/wfs/2.0" service="WFS" '
                     'version="2.0.0"><wfs20:Query typenames="traverse:steps"><fes:Filter '
                     f'xmlns:fes="http://www.opengis.net/fes/2.0">{fes_index}</fes:Filter>'
                     '<PropertyName>index</PropertyName></wfs20:Query></wfs20:GetFeature>'),
        ]
        want = sorted(r["fid"] for r in self.store.rows("steps", '"index" < 3'))
        self.assertTrue(want)
        for method, text in forms:
            if method == "POST":
                r = self.post(text)
            else:
                q = urllib.parse.urlencode({"SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature",
                                            "TYPENAMES": "traverse:steps", "FILTER": text})
                r = self.server.request("GET", "/wfs?" + q, token=self.tokens["reader"])
            self.assertEqual(r.status, 200, (text, r.body[:400]))
            got = sorted(int(i) for i in re.findall(rb'gml:id="steps\.(\d+)"', r.body))
            self.assertEqual(got, want, text)
        # ...but an undeclared prefix of no WFS vocabulary is not.
        q = urllib.parse.urlencode({"SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature",
                                    "TYPENAMES": "traverse:steps", "FILTER": f"<my:Filter>{index}</my:Filter>"})
        _, _, text = self.exception(self.server.request("GET", "/wfs?" + q, token=self.tokens["reader"]))
        self.assertIn("'my' is not declared", text)

    # --- Finding 11: a CRS is one of PROJ's database ------------------------------------------

    def crs_answers(self, crs):
        sid = self.sessions[0]
        v = urllib.parse.quote(crs)
        return [self.server.request("GET", f"/api/v1/sessions/{sid}/trajectory?crs={v}",
                                    token=self.tokens["reader"]),
                self.server.request("GET", f"/api/v1/sessions/{sid}/export?format=csv&crs={v}",
                                    token=self.tokens["reader"])]

    def test_crs_strings_that_name_files_or_other_planets_are_400(self):
        for crs in ("+proj=longlat +nadgrids=/etc/shadow", "+init=/etc/passwd:x",
                    "IAU_2015:49900", "+proj=longlat +R=3389500 +no_defs",
                    "urn:ogc:def:crs:IAU_2015::49900",
                    'GEOGCRS["x",DATUM["d",ELLIPSOID["e",6378137,298.257]],CS[ellipsoidal,2],'
                    'AXIS["lat",north],AXIS["lon",east],UNIT["degree",0.0174532925199433]]',
                    "/etc/passwd", "EPSG:99999999"):
            for r in self.crs_answers(crs):
                self.assertEqual(r.status, 400, (crs, r.body[:400]))
                detail = r.json()["detail"]
                self.assertTrue(detail.startswith("crs: "), detail)
                self.assertNotIn("Invalid content", detail)
                self.assertNotIn("PROJ says", detail)
        mars = self.crs_answers("IAU_2015:49900")[0].json()["detail"]
        self.assertIn("Mars", mars)
        # A file that exists and one that does not: the same answer, but for the name itself.
        for template in ("+proj=longlat +nadgrids={}", "+init={}:x", "+proj=longlat +geoidgrids={}"):
            there = [r.json()["detail"].replace("/etc/passwd", "F")
                     for r in self.crs_answers(template.format("/etc/passwd"))]
            absent = [r.json()["detail"].replace("/no/such/file", "F")
                      for r in self.crs_answers(template.format("/no/such/file"))]
            self.assertEqual(there, absent, template)
        # The forms a client names a CRS in are read, as that CRS.
        for crs in ("EPSG:2056", "urn:ogc:def:crs:EPSG::2056", "http://www.opengis.net/def/crs/EPSG/0/2056"):
            trajectory, export = self.crs_answers(crs)
            self.assertEqual(trajectory.status, 200, (crs, trajectory.body[:300]))
            self.assertIn("2056", trajectory.json()["crs"]["properties"]["name"])
            self.assertEqual(export.status, 200, (crs, export.body[:300]))
            self.assertEqual(export.headers.get("content-crs"), "<http://www.opengis.net/def/crs/EPSG/0/2056>")
        self.assertEqual(self.crs_answers("utm")[1].status, 200)
        self.assert_alive()


def ring_around(rows, n):
    """A circle of n positions (lat lon, as urn EPSG:4326 orders them) around every row."""
    lons = [r["coords"][0][0] for r in rows]
    lats = [r["coords"][0][1] for r in rows]
    cx, cy = (min(lons) + max(lons)) / 2, (min(lats) + max(lats)) / 2
    radius = max(max(lons) - min(lons), max(lats) - min(lats)) + 0.01
    pts = [(cy + radius * math.sin(2 * math.pi * k / n), cx + radius * math.cos(2 * math.pi * k / n))
           for k in range(n)]
    return " ".join(f"{a:.7f} {b:.7f}" for a, b in pts + pts[:1])


class QueryDeadline(WalksTest):
    """Every feature query has a deadline (--query-timeout-s); past it, SQLite stops the query and
    the client gets 503 with Retry-After and a message naming the limit, never a 500 or a hang.
    A tiny limit and a filter of exact tests against a polygon of 20,000 positions make any
    query outlast it."""
    server_args = ("--query-timeout-s", "0.001")

    def test_a_query_past_its_deadline_is_503_naming_the_limit(self):
        ring = ring_around(self.store.rows("steps"), 20000)
        intersects = ('<fes:Intersects><fes:ValueReference>geom</fes:ValueReference>'
                      '<gml:Polygon gml:id="p" srsName="urn:ogc:def:crs:EPSG::4326"><gml:exterior>'
                      f'<gml:LinearRing><gml:posList>{ring}</gml:posList></gml:LinearRing></gml:exterior>'
                      '</gml:Polygon></fes:Intersects>')
        body = get_feature(f"<fes:Filter>{intersects}</fes:Filter>")
        for attempt in range(2):  # and again: the connection it ran on is fine afterwards
            r = self.server.request("POST", "/wfs", body, {"Content-Type": "text/xml"},
                                    token=self.tokens["reader"])
            self.assertEqual(r.status, 503, r.body[:600])
            self.assertIn("retry-after", r.headers)
            text = r.body.decode()
            self.assertIn("the query took longer than 0.001 s", text)
            self.assertIn("narrow the filter", text)
            self.assertNotIn("SELECT", text)
            self.assertNotIn("sqlite", text)
            self.assertIn('exceptionCode="OperationProcessingFailed"', text)
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)
        self.assertIsNone(self.server.proc.poll())
        self.assertIn("--query-timeout-s S", run("serve", "--help", check=False).stdout)


if __name__ == "__main__":
    import unittest
    unittest.main()
