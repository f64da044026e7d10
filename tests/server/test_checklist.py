"""The black-box checklist of ../shared/reference/gis-clients.md, item by item, against a real
server: what QGIS's WFS and OAPIF providers and the OGC CITE suites expect."""
import json
import os
import re
import subprocess
import urllib.parse
import xml.etree.ElementTree as ET

from osgeo import osr

from gis import WalksTest
from harness import simulate


def srs(epsg):
    """An EPSG CRS with longitude/easting first, whatever its declared axis order."""
    s = osr.SpatialReference()
    s.ImportFromEPSG(epsg)
    s.SetAxisMappingStrategy(osr.OAMS_TRADITIONAL_GIS_ORDER)
    return s

NS = {
    "wfs": "http://www.opengis.net/wfs/2.0",
    "wfs11": "http://www.opengis.net/wfs",
    "ows": "http://www.opengis.net/ows/1.1",
    "fes": "http://www.opengis.net/fes/2.0",
    "gml": "http://www.opengis.net/gml/3.2",
    "gml31": "http://www.opengis.net/gml",
    "xs": "http://www.w3.org/2001/XMLSchema",
}


class Checklist(WalksTest):
    server_args = ("--public-url", "http://gis.example.org/traverse")

    def wfs(self, query, status=200):
        r = self.server.request("GET", "/wfs?" + query, token=self.tokens["reader"])
        self.assertEqual(r.status, status, (query, r.body[:600]))
        return r

    def xml(self, query, status=200):
        return ET.fromstring(self.wfs(query, status).body)

    def exception_code(self, root):
        e = root.find(".//ows:Exception", NS)
        if e is None:
            e = root.find(".//{http://www.opengis.net/ows}Exception")
        if e is None:
            e = root.find(".//{http://www.opengis.net/ogc}ServiceException")
            return e.get("code")
        return e.get("exceptionCode")

    # 1. Version negotiation, case-insensitive KVP, TYPENAME and TYPENAMES, missing SERVICE.
    def test_01_negotiation_and_kvp(self):
        root = self.xml("service=wfs&request=GetCapabilities&AcceptVersions=1.1.0,2.0.0")
        self.assertEqual(root.get("version"), "1.1.0")
        root = self.xml("SERVICE=WFS&REQUEST=GetCapabilities&ACCEPTVERSIONS=3.0.0,2.0.0")
        self.assertEqual(root.get("version"), "2.0.0")
        root = self.xml("SERVICE=WFS&REQUEST=GetCapabilities")
        self.assertEqual(root.get("version"), "2.0.0")
        a = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&COUNT=3").body
        b = self.wfs("service=WFS&version=2.0.0&request=GetFeature&typename=traverse:steps&count=3").body
        self.assertEqual(a.count(b"<wfs:member"), 3)
        self.assertEqual(b.count(b"<wfs:member"), 3)
        root = self.xml("REQUEST=GetCapabilities", status=400)
        self.assertEqual(self.exception_code(root), "MissingParameterValue")

    # 2. Capabilities QGIS reads.
    def test_02_capabilities(self):
        body = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetCapabilities").body.decode()
        root = ET.fromstring(body)
        constraints = {c.get("name"): c for c in root.iter("{%s}Constraint" % NS["ows"])}
        for name in ("ImplementsBasicWFS", "ImplementsTransactionalWFS", "ImplementsLockingWFS",
                     "KVPEncoding", "XMLEncoding", "SOAPEncoding", "ImplementsInheritance",
                     "ImplementsRemoteResolve", "ImplementsResultPaging", "ImplementsStandardJoins",
                     "ImplementsSpatialJoins", "ImplementsTemporalJoins", "ImplementsFeatureVersioning",
                     "ManageStoredQueries"):
            self.assertIn(name, constraints, name)
            self.assertIsNotNone(constraints[name].find("ows:DefaultValue", NS), name)
        value = lambda n: constraints[n].find("ows:DefaultValue", NS).text.strip().upper()
        self.assertEqual(value("ImplementsResultPaging"), "TRUE")
        self.assertEqual(value("ImplementsTransactionalWFS"), "FALSE")
        self.assertEqual(value("KVPEncoding"), "TRUE")
        self.assertGreaterEqual(int(constraints["CountDefault"].find("ows:DefaultValue", NS).text), 10000)
        self.assertNotIn("Transaction", [o.get("name") for o in root.iter("{%s}Operation" % NS["ows"])])
        for href in re.findall(r'xlink:href="([^"]+)"', body):
            if "/wfs" in href:
                self.assertTrue(href.startswith("http://gis.example.org/traverse/wfs"), href)
        self.assertIn("application/json", body)
        self.assertIn("hits", body)
        # WGS84BoundingBox covers the stored steps.
        stored = self.store.rows("steps")
        lo = [float(v) for v in root.find(".//ows:WGS84BoundingBox/ows:LowerCorner", NS).text.split()]
        hi = [float(v) for v in root.find(".//ows:WGS84BoundingBox/ows:UpperCorner", NS).text.split()]
        for r in stored:
            x, y, _ = r["coords"][0]
            self.assertTrue(lo[0] - 1e-9 <= x <= hi[0] + 1e-9 and lo[1] - 1e-9 <= y <= hi[1] + 1e-9)
        filt = root.find(".//fes:Filter_Capabilities", NS)
        self.assertIsNotNone(filt)
        self.assertIn("BBOX", ET.tostring(filt).decode())

    # 3. Axis order per CRS form; BBOX with a CRS; unsupported SRSNAME.
    def test_03_axis_order(self):
        first = self.store.rows("steps")[0]
        lon, lat, _ = first["coords"][0]
        q = "SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&RESOURCEID=steps.%d" % first["fid"]

        def pos(srs):
            root = self.xml(q + "&SRSNAME=" + urllib.parse.quote(srs))
            return [float(v) for v in root.find(".//gml:pos", NS).text.split()]
        p = pos("EPSG:4326")
        self.assertAlmostEqual(p[0], lon, places=7)
        self.assertAlmostEqual(p[1], lat, places=7)
        for srs in ("urn:ogc:def:crs:EPSG::4326", "http://www.opengis.net/def/crs/EPSG/0/4326"):
            p = pos(srs)
            self.assertAlmostEqual(p[0], lat, places=7, msg=srs)
            self.assertAlmostEqual(p[1], lon, places=7, msg=srs)
        # The same box in both orders finds the same step.
        d = 1e-6
        box_lonlat = f"{lon - d},{lat - d},{lon + d},{lat + d},EPSG:4326"
        box_latlon = f"{lat - d},{lon - d},{lat + d},{lon + d},urn:ogc:def:crs:EPSG::4326"
        for box in (box_lonlat, box_latlon):
            root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&BBOX=" + box)
            ids = [m.get("{%s}id" % NS["gml"]) for m in root.iter("{http://traverse.example/ns}steps")] or \
                  re.findall(r'gml:id="(steps\.\d+)"', ET.tostring(root).decode())
            self.assertIn("steps.%d" % first["fid"], ids, box)
        # The walks' UTM zone (32 N at Lausanne) is offered and used, easting first.
        caps = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetCapabilities").body.decode()
        self.assertIn("32632", caps)
        e, n = pos("EPSG:32632")[:2]
        self.assertTrue(2e5 < e < 8e5 and 4e6 < n < 6e6, (e, n))
        p = pos("OGC:CRS84")
        self.assertAlmostEqual(p[0], lon, places=7)
        root = self.xml(q + "&SRSNAME=EPSG:99999", status=400)
        self.assertEqual(self.exception_code(root), "InvalidParameterValue")

    # 4. DescribeFeatureType.
    def test_04_describe_feature_type(self):
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=DescribeFeatureType&TYPENAMES=traverse:steps")
        self.assertEqual(root.tag, "{%s}schema" % NS["xs"])
        text = ET.tostring(root).decode()
        self.assertIn("PointPropertyType", text)
        self.assertTrue(any(e.get("name") == "steps" for e in root.findall("xs:element", NS)))
        self.assertTrue(root.findall("xs:complexType", NS))
        # A line: gml:CurvePropertyType in GML 3.2 (which has no LineStringPropertyType, see
        # tests/server/xsd/gml32.xsd), gml:LineStringPropertyType in GML 3.1.1 and 2.1.2.
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=DescribeFeatureType&TYPENAMES=traverse:trajectories")
        self.assertIn('type="gml:CurvePropertyType"', ET.tostring(root).decode())
        for v in ("1.1.0", "1.0.0"):
            root = self.xml(f"SERVICE=WFS&VERSION={v}&REQUEST=DescribeFeatureType&TYPENAME=traverse:trajectories")
            self.assertIn("LineStringPropertyType", ET.tostring(root).decode(), v)
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=DescribeFeatureType&TYPENAMES=traverse:nothing", status=400)
        self.assertEqual(self.exception_code(root), "InvalidParameterValue")

    # 5. Paging: deterministic, full pages, stable gml:id, numberMatched, next, hits.
    def test_05_paging(self):
        total = self.store.count("steps")
        ids, start, pages = [], 0, 0
        while True:
            body = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
                            f"&STARTINDEX={start}&COUNT=100").body.decode()
            root = ET.fromstring(body)
            self.assertEqual(root.get("numberMatched"), str(total))
            page = re.findall(r'<traverse:steps gml:id="(steps\.\d+)"', body)
            self.assertEqual(int(root.get("numberReturned")), len(page))
            if start + 100 < total:
                self.assertEqual(len(page), 100)
                self.assertIn("STARTINDEX=%d" % (start + 100), urllib.parse.unquote(root.get("next")).upper())
            ids += page
            pages += 1
            if len(page) < 100:
                break
            start += 100
        self.assertEqual(len(ids), total)
        self.assertEqual(len(set(ids)), total)
        again = re.findall(r'<traverse:steps gml:id="(steps\.\d+)"', self.wfs(
            "SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&STARTINDEX=200&COUNT=100").body.decode())
        self.assertEqual(again, ids[200:300])
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&RESULTTYPE=hits")
        self.assertEqual(root.get("numberMatched"), str(total))
        self.assertEqual(root.get("numberReturned"), "0")

    # 6. Encodings and filters.
    def test_06_encodings_and_filters(self):
        body = self.wfs("SERVICE=WFS&VERSION=1.1.0&REQUEST=GetFeature&TYPENAME=traverse:steps&MAXFEATURES=4").body.decode()
        self.assertIn("http://www.opengis.net/gml", body)
        self.assertEqual(body.count("featureMember") // 2 or body.count("<gml:featureMember"), 4)
        gj = json.loads(self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
                                 "&COUNT=7&OUTPUTFORMAT=application/json").body)
        self.assertEqual(len(gj["features"]), 7)
        stored = self.store.rows("steps")
        sid = self.sessions[1]
        mine = [r for r in stored if r["session_id"] == sid]

        def count(filter_xml, version="2.0.0"):
            tn = "TYPENAMES" if version == "2.0.0" else "TYPENAME"
            root = self.xml(f"SERVICE=WFS&VERSION={version}&REQUEST=GetFeature&{tn}=traverse:steps"
                            "&RESULTTYPE=hits&FILTER=" + urllib.parse.quote(filter_xml))
            return int(root.get("numberMatched") or root.get("numberOfFeatures"))
        fes = 'xmlns:fes="http://www.opengis.net/fes/2.0" xmlns:gml="http://www.opengis.net/gml/3.2"'
        eq = (f'<fes:Filter {fes}><fes:PropertyIsEqualTo><fes:ValueReference>session_id</fes:ValueReference>'
              f'<fes:Literal>{sid}</fes:Literal></fes:PropertyIsEqualTo></fes:Filter>')
        self.assertEqual(count(eq), len(mine))
        between = (f'<fes:Filter {fes}><fes:PropertyIsBetween><fes:ValueReference>length_m</fes:ValueReference>'
                   '<fes:LowerBoundary><fes:Literal>0.7</fes:Literal></fes:LowerBoundary>'
                   '<fes:UpperBoundary><fes:Literal>0.8</fes:Literal></fes:UpperBoundary>'
                   '</fes:PropertyIsBetween></fes:Filter>')
        self.assertEqual(count(between), sum(1 for r in stored if 0.7 <= r["length_m"] <= 0.8))
        lt = (f'<fes:Filter {fes}><fes:And><fes:PropertyIsLessThan><fes:ValueReference>index</fes:ValueReference>'
              '<fes:Literal>10</fes:Literal></fes:PropertyIsLessThan>'
              f'<fes:PropertyIsEqualTo><fes:ValueReference>session_id</fes:ValueReference><fes:Literal>{sid}'
              '</fes:Literal></fes:PropertyIsEqualTo></fes:And></fes:Filter>')
        self.assertEqual(count(lt), 10)
        rid = f'<fes:Filter {fes}><fes:ResourceId rid="steps.{stored[3]["fid"]}"/></fes:Filter>'
        self.assertEqual(count(rid), 1)
        times = sorted(r["time"] for r in mine)
        during = (f'<fes:Filter {fes}><fes:During><fes:ValueReference>time</fes:ValueReference>'
                  f'<gml:TimePeriod gml:id="p"><gml:beginPosition>{times[10]}</gml:beginPosition>'
                  f'<gml:endPosition>{times[19]}</gml:endPosition></gml:TimePeriod></fes:During></fes:Filter>')
        self.assertEqual(count(during), sum(1 for r in stored if times[10] <= r["time"] <= times[19]))
        ogc = ('<ogc:Filter xmlns:ogc="http://www.opengis.net/ogc"><ogc:PropertyIsEqualTo>'
               f'<ogc:PropertyName>session_id</ogc:PropertyName><ogc:Literal>{sid}</ogc:Literal>'
               '</ogc:PropertyIsEqualTo></ogc:Filter>')
        self.assertEqual(count(ogc, "1.1.0"), len(mine))
        body = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&COUNT=5"
                        "&OUTPUTFORMAT=application/json&SORTBY=length_m%20DESC").body
        lengths = [f["properties"]["length_m"] for f in json.loads(body)["features"]]
        self.assertEqual(lengths, sorted((r["length_m"] for r in stored), reverse=True)[:5])

    # 7. Stored queries.
    def test_07_stored_queries(self):
        body = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=ListStoredQueries").body.decode()
        self.assertIn("urn:ogc:def:query:OGC-WFS::GetFeatureById", body)
        self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=DescribeStoredQueries")
        first = self.store.rows("steps")[0]
        body = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&STOREDQUERY_ID="
                        f"urn:ogc:def:query:OGC-WFS::GetFeatureById&ID=steps.{first['fid']}").body.decode()
        self.assertIn(f'gml:id="steps.{first["fid"]}"', body)
        self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&STOREDQUERY_ID="
                 "urn:ogc:def:query:OGC-WFS::GetFeatureById&ID=steps.999999999", status=404)

    # 8. Errors are exception reports with the right status.
    def test_08_exceptions(self):
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=Transaction", status=400)
        self.assertIn(self.exception_code(root), ("OperationNotSupported", "InvalidParameterValue"))
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&COUNT=x", status=400)
        self.assertEqual(self.exception_code(root), "InvalidParameterValue")
        r = self.server.request("GET", "/wfs?SERVICE=WFS&REQUEST=GetCapabilities")
        self.assertEqual(r.status, 401)
        self.assertIn("Basic", r.headers.get("www-authenticate", ""))

    def ogc(self, path, status=200):
        r = self.server.request("GET", "/ogc" + path, token=self.tokens["reader"])
        self.assertEqual(r.status, status, (path, r.body[:500]))
        return r

    # 9. Landing page.
    def test_09_landing(self):
        doc = self.ogc("").json()
        rels = {l["rel"]: l["href"] for l in doc["links"]}
        for rel in ("service-desc", "data", "conformance"):
            self.assertIn(rel, rels)
        self.assertTrue(rels["data"].startswith("http://gis.example.org/traverse/ogc"))
        conf = self.ogc("/conformance").json()["conformsTo"]
        for c in ("conf/core", "conf/geojson", "conf/oas30"):
            self.assertTrue(any(x.endswith(c) and "features-1" in x for x in conf), c)
        self.assertTrue(any("features-2" in x and x.endswith("conf/crs") for x in conf))

    # 10. OpenAPI: limit default and maximum; every parameter; unknown parameters refused.
    def test_10_openapi(self):
        api = self.ogc("/api").json()
        self.assertTrue(api["openapi"].startswith("3.0"))
        text = json.dumps(api)
        for p in ("limit", "bbox", "bbox-crs", "crs", "datetime"):
            self.assertIn(f'"{p}"', text, p)
        limits = re.findall(r'"name": "limit".*?"schema": (\{[^}]*\})', text)
        self.assertTrue(limits)
        for lim in limits:
            self.assertIn("default", lim)
            self.assertIn("maximum", lim)
        r = self.ogc("/collections/steps/items?colour=red", status=400)
        self.assertIn("colour", r.body.decode())
        self.assertIn('"enum": ["level", "slope", "stairs", "elevator"]', text)

    # 11. Items: ids, links, numberMatched consistent with next; limit; bbox; datetime; crs.
    def test_11_items(self):
        total = self.store.count("steps")
        url, seen, matched = "/collections/steps/items?limit=250", [], None
        while url:
            doc = self.ogc(url).json()
            matched = doc["numberMatched"] if matched is None else matched
            self.assertEqual(doc["numberReturned"], len(doc["features"]))
            seen += [f["id"] for f in doc["features"]]
            nxt = [l["href"] for l in doc["links"] if l["rel"] == "next"]
            self.assertIn("self", [l["rel"] for l in doc["links"]])
            url = nxt[0].split("/ogc", 1)[1] if nxt else None
        self.assertEqual(matched, total)
        self.assertEqual(len(seen), total)
        self.assertEqual(len(set(map(str, seen))), total)
        self.ogc("/collections/steps/items?limit=0", status=400)
        self.ogc("/collections/steps/items?limit=abc", status=400)
        stored = self.store.rows("steps")
        # A property filter on a closed vocabulary: its values select, any other is refused.
        forward = sum(1 for r in stored if r["motion"] == "forward")
        self.assertGreater(forward, 0)
        doc = self.ogc("/collections/steps/items?limit=1&motion=forward").json()
        self.assertEqual(doc["numberMatched"], forward)
        r = self.ogc("/collections/steps/items?motion=flying", status=400)
        self.assertIn("motion: expected one of forward, backward", r.json()["detail"])
        self.ogc("/collections/steps/items?vertical_mode=Stairs", status=400)
        r0 = stored[0]
        lon, lat, _ = r0["coords"][0]
        d = 1e-6
        doc = self.ogc(f"/collections/steps/items?bbox={lon - d},{lat - d},{lon + d},{lat + d}").json()
        self.assertIn(r0["fid"], [int(f["id"]) for f in doc["features"]])
        times = sorted(r["time"] for r in stored)
        doc = self.ogc(f"/collections/steps/items?limit=10000&datetime={times[5]}/{times[9]}").json()
        self.assertEqual(doc["numberMatched"], sum(1 for t in times if times[5] <= t <= times[9]))
        doc = self.ogc(f"/collections/steps/items?limit=10000&datetime=../{times[9]}").json()
        self.assertEqual(doc["numberMatched"], sum(1 for t in times if t <= times[9]))
        r = self.ogc("/collections/steps/items?limit=1&crs=" +
                     urllib.parse.quote("http://www.opengis.net/def/crs/EPSG/0/2056"))
        self.assertIn("2056", r.headers.get("content-crs", ""))
        x, y = r.json()["features"][0]["geometry"]["coordinates"][:2]
        self.assertGreater(x, 2e6)
        self.assertGreater(y, 1e6)
        r = self.ogc("/collections/steps/items?limit=1")
        self.assertIn("CRS84", r.headers.get("content-crs", ""))

    # 11b. A box in a projected CRS selects by that box, not by the wider lon/lat box around it
    # (grid north is turned from true north: the two differ by metres at every edge).
    def test_11b_projected_box_is_exact(self):
        lv95 = urllib.parse.quote("http://www.opengis.net/def/crs/EPSG/0/2056")
        doc = self.ogc(f"/collections/steps/items?limit=10000&crs={lv95}").json()
        xy = {int(f["id"]): f["geometry"]["coordinates"][:2] for f in doc["features"]}
        xs, ys = sorted(x for x, _ in xy.values()), sorted(y for _, y in xy.values())
        box = [xs[len(xs) // 4], ys[len(ys) // 4], xs[3 * len(xs) // 4], ys[3 * len(ys) // 4]]
        inside = {i for i, (x, y) in xy.items() if box[0] <= x <= box[2] and box[1] <= y <= box[3]}
        # Steps within a centimetre of an edge may fall either way (the edges are densified).
        edge = {i for i, (x, y) in xy.items()
                if min(abs(x - box[0]), abs(x - box[2]), abs(y - box[1]), abs(y - box[3])) < 0.01}
        # The lon/lat box around this one would take these too: there must be some to leave out.
        lv95_to_lon_lat = osr.CoordinateTransformation(srs(2056), srs(4326))
        outline = [lv95_to_lon_lat.TransformPoint(x, y)[:2]
                   for k in range(33) for x, y in ((box[0] + (box[2] - box[0]) * k / 32, box[1]),
                                                    (box[0] + (box[2] - box[0]) * k / 32, box[3]),
                                                    (box[0], box[1] + (box[3] - box[1]) * k / 32),
                                                    (box[2], box[1] + (box[3] - box[1]) * k / 32))]
        lons, lats = [p[0] for p in outline], [p[1] for p in outline]
        around = {r["fid"] for r in self.store.rows("steps")
                  if min(lons) <= r["coords"][0][0] <= max(lons)
                  and min(lats) <= r["coords"][0][1] <= max(lats)}
        self.assertGreater(len(around - inside - edge), 0)
        numbers = ",".join(repr(v) for v in box)
        got = self.ogc(f"/collections/steps/items?limit=10000&bbox-crs={lv95}&bbox={numbers}").json()
        ids = {int(f["id"]) for f in got["features"]}
        self.assertGreater(len(inside), 50)
        self.assertEqual(ids - edge, inside - edge)
        # The same box in the WFS, by KVP and as a FES BBOX.
        for query in (f"BBOX={numbers},EPSG:2056",
                      "FILTER=" + urllib.parse.quote(
                          '<fes:Filter xmlns:fes="http://www.opengis.net/fes/2.0" '
                          'xmlns:gml="http://www.opengis.net/gml/3.2"><fes:BBOX><gml:Envelope '
                          f'srsName="EPSG:2056"><gml:lowerCorner>{box[0]} {box[1]}</gml:lowerCorner>'
                          f'<gml:upperCorner>{box[2]} {box[3]}</gml:upperCorner></gml:Envelope>'
                          '</fes:BBOX></fes:Filter>')):
            gj = json.loads(self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES="
                                     "traverse:steps&COUNT=10000&OUTPUTFORMAT=application/json&"
                                     + query).body)
            ids = {int(f["id"].split(".")[-1]) for f in gj["features"]}
            self.assertEqual(ids - edge, inside - edge, query[:40])

    # 12. One item; unknown → 404 problem JSON.
    def test_12_item(self):
        fid = self.store.rows("steps")[0]["fid"]
        doc = self.ogc(f"/collections/steps/items/{fid}").json()
        rels = [l["rel"] for l in doc["links"]]
        for rel in ("self", "collection"):
            self.assertIn(rel, rels)
        r = self.ogc("/collections/steps/items/999999999", status=404)
        self.assertTrue(r.headers["content-type"].startswith("application/problem+json"))

    # 13. A large page comes whole and correct.
    def test_13_large_page(self):
        doc = self.ogc("/collections/steps/items?limit=10000").json()
        self.assertEqual(len(doc["features"]), self.store.count("steps"))

    # 14. A retried upload creates no duplicate features.
    def test_14_idempotent_upload_no_duplicates(self):
        before = self.store.count("steps")
        r = self.upload(simulate("straight", self.tmp))
        self.assertEqual(r.status, 200)
        self.assertEqual(self.store.count("steps"), before)
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&RESULTTYPE=hits")
        self.assertEqual(int(root.get("numberMatched")), before)

    # 15. GNSS outliers are flagged, not deleted: every fix is served with its verdict.
    def test_15_outliers_flagged_not_deleted(self):
        fixes = self.store.rows("gnss_fixes")
        self.assertGreater(len(fixes), 0)
        doc = self.ogc("/collections/gnss_fixes/items?limit=10000").json()
        self.assertEqual(doc["numberMatched"], len(fixes))
        for f in doc["features"][:20]:
            self.assertIn("accepted", f["properties"])
            self.assertIn("reason", f["properties"])

    # 16. Every step of a session can be selected by session (replay per session, not per point).
    def test_16_session_filter(self):
        sid = self.sessions[0]
        n = sum(1 for r in self.store.rows("steps") if r["session_id"] == sid)
        doc = self.ogc(f"/collections/steps/items?limit=10000&session_id={sid}").json()
        self.assertEqual(doc["numberMatched"], n)
        root = self.xml(f"SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps&RESULTTYPE=hits&SESSION={sid}")
        self.assertEqual(int(root.get("numberMatched")), n)


    # 17. PROPERTYNAME (issue 5): only the properties asked for, in schema order, plus the
    # mandatory ones (minOccurs=1: session_id, index, t); the geometry only when named; the id
    # always. The GML stays well-formed and valid against the served schema.
    def test_17_property_name(self):
        # A third walk, so that a page of every step (over 2,000) is streamed.
        r = self.upload(simulate("intermittent-gnss", self.tmp))
        self.assertEqual(r.status, 201, r)
        self.assertEqual(self.server.wait_done(r.json()["id"], self.tokens["reader"])["status"], "done")
        asked = ["length_m", "motion"]
        expected = ["session_id", "index", "t"] + asked
        stored = {r["fid"]: r for r in self.store.rows("steps")}
        xsd_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "xsd")
        tn = {"2.0.0": "TYPENAMES", "1.1.0": "TYPENAME"}

        def lint(body, version, name):
            p = subprocess.run(["xmllint", "--noout", "-"], input=body, capture_output=True)
            self.assertEqual(p.returncode, 0, p.stderr.decode()[:500])
            # Valid against DescribeFeatureType, with the OGC schemas from tests/server/xsd.
            schema = os.path.join(self.tmp, f"steps-{name}.xsd")
            with open(schema, "wb") as f:
                f.write(self.wfs(f"SERVICE=WFS&VERSION={version}&REQUEST=DescribeFeatureType"
                                 f"&{tn[version]}=traverse:steps").body)
            wfs_ns, wfs_xsd = {
                "2.0.0": ("http://www.opengis.net/wfs/2.0",
                          "http://schemas.opengis.net/wfs/2.0/wfs.xsd"),
                "1.1.0": ("http://www.opengis.net/wfs", "http://schemas.opengis.net/wfs/1.1.0/wfs.xsd"),
            }[version]
            driver = os.path.join(self.tmp, f"driver-{name}.xsd")
            with open(driver, "w") as f:
                f.write('<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema">'
                        f'<xs:import namespace="{wfs_ns}" schemaLocation="{wfs_xsd}"/>'
                        f'<xs:import namespace="http://traverse.example/ns" schemaLocation="{schema}"/>'
                        '</xs:schema>')
            doc = os.path.join(self.tmp, f"{name}.xml")
            with open(doc, "wb") as f:
                f.write(body)
            p = subprocess.run(["xmllint", "--noout", "--nonet", "--schema", driver, doc],
                               capture_output=True, text=True, timeout=120,
                               env=dict(os.environ, XML_CATALOG_FILES=os.path.join(xsd_dir, "catalog.xml")))
            self.assertEqual((p.returncode, p.stderr.strip()), (0, f"{doc} validates"))

        def gml_steps(version, extra, name):
            count = "COUNT" if version == "2.0.0" else "MAXFEATURES"
            body = self.wfs(f"SERVICE=WFS&VERSION={version}&REQUEST=GetFeature&{tn[version]}=traverse:steps"
                            f"&{count}=6{extra}").body
            lint(body, version, name)
            gml = NS["gml"] if version == "2.0.0" else NS["gml31"]
            steps = list(ET.fromstring(body).iter("{http://traverse.example/ns}steps"))
            self.assertEqual(len(steps), 6, body[:500])
            out = []
            for step in steps:
                fid = int(step.get("{%s}id" % gml).split(".")[1])
                props = {c.tag.split("}")[1]: c for c in step}
                out.append((fid, [c.tag.split("}")[1] for c in step], props))
            return out

        for version in ("2.0.0", "1.1.0"):
            with self.subTest(version=version):
                names = ",".join(("traverse:" if version == "1.1.0" else "") + n for n in asked)
                for fid, order, props in gml_steps(version, "&PROPERTYNAME=" + names, "sel-" + version):
                    self.assertEqual(order, expected)
                    self.assertAlmostEqual(float(props["length_m"].text), stored[fid]["length_m"], places=6)
                    self.assertEqual(props["motion"].text, stored[fid]["motion"])
                    self.assertEqual(props["session_id"].text, stored[fid]["session_id"])
                # The geometry comes only when named, first; without PROPERTYNAME (or with '*')
                # everything comes.
                for fid, order, _ in gml_steps(version, "&PROPERTYNAME=motion,geom", "geom-" + version):
                    self.assertEqual(order, ["geom", "session_id", "index", "t", "motion"])
                for extra in ("", "&PROPERTYNAME=*"):
                    for _, order, _ in gml_steps(version, extra, "all-" + version + str(len(extra))):
                        self.assertIn("frequency_hz", order)
                        self.assertEqual(order[0], "geom")

        r = self.wfs("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
                     "&OUTPUTFORMAT=application/json&PROPERTYNAME=length_m,motion")
        self.assertGreater(len(stored), 2000)
        self.assertEqual(r.headers.get("transfer-encoding"), "chunked")  # the streamed page
        gj = json.loads(r.body)
        self.assertEqual(len(gj["features"]), len(stored))
        for f in gj["features"]:
            self.assertRegex(f["id"], r"^steps\.\d+$")
            self.assertIsNone(f["geometry"])
            self.assertEqual(list(f["properties"]), expected)
            self.assertEqual(f["properties"]["motion"], stored[int(f["id"].split(".")[1])]["motion"])

        # XML POST, and GetFeatureById with PROPERTYNAME.
        post = ('<wfs:GetFeature service="WFS" version="2.0.0" count="3" '
                'xmlns:wfs="http://www.opengis.net/wfs/2.0"><wfs:Query typeNames="traverse:steps">'
                '<wfs:PropertyName>traverse:motion</wfs:PropertyName></wfs:Query></wfs:GetFeature>')
        r = self.server.request("POST", "/wfs", body=post.encode(), token=self.tokens["reader"],
                                headers={"Content-Type": "text/xml"})
        self.assertEqual(r.status, 200, r.body[:500])
        for step in ET.fromstring(r.body).iter("{http://traverse.example/ns}steps"):
            self.assertEqual([c.tag.split("}")[1] for c in step], ["session_id", "index", "t", "motion"])
        fid = min(stored)
        by_id = ("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&STOREDQUERY_ID="
                 f"urn:ogc:def:query:OGC-WFS::GetFeatureById&ID=steps.{fid}")
        root = ET.fromstring(self.wfs(by_id + "&PROPERTYNAME=length_m").body)
        self.assertEqual([c.tag.split("}")[1] for c in root], ["session_id", "index", "t", "length_m"])
        self.assertIn("time", [c.tag.split("}")[1] for c in ET.fromstring(self.wfs(by_id).body)])
        root = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
                        "&PROPERTYNAME=colour", status=400)
        self.assertEqual(self.exception_code(root), "InvalidParameterValue")

if __name__ == "__main__":
    import unittest
    unittest.main()
