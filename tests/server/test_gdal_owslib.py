"""GDAL/OGR (`ogrinfo`/`ogr2ogr` with WFS: and OAPIF:), OWSLib and xmllint against a real server."""
import json
import os
import re
import subprocess
import unittest

from gis import WalksTest

try:
    from owslib.wfs import WebFeatureService
except ImportError:  # pragma: no cover - python3-owslib is installed by scripts/install-deps.sh
    WebFeatureService = None


class Gdal(WalksTest):
    def gdal(self, *args):
        cmd = [*args, "--config", "GDAL_HTTP_AUTH", "BASIC",
               "--config", "GDAL_HTTP_USERPWD", "gdal:" + self.tokens["reader"]]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr[-2000:])
        return p.stdout

    def feature_count(self, info, layer):
        m = re.search(r"Layer name: " + re.escape(layer) + r".*?Feature Count: (\d+)", info, re.S)
        self.assertIsNotNone(m, info[:2000])
        return int(m.group(1))

    def test_ogrinfo_wfs_lists_the_four_types(self):
        info = self.gdal("ogrinfo", "-ro", "-so", "-al", "WFS:" + self.base + "/wfs")
        for t in ("steps", "trajectories", "gnss_fixes", "control_points"):
            self.assertIn(t, info)
        self.assertEqual(self.feature_count(info, "traverse:steps"), self.store.count("steps"))

    def test_ogr2ogr_wfs_and_oapif_to_geojson(self):
        for src, layer in (("WFS:" + self.base + "/wfs", "traverse:steps"),
                           ("OAPIF:" + self.base + "/ogc", "steps")):
            out = os.path.join(self.tmp, "out.geojson")
            if os.path.exists(out):
                os.remove(out)
            self.gdal("ogr2ogr", "-f", "GeoJSON", out, src, layer)
            with open(out) as f:
                doc = json.load(f)
            self.assertEqual(len(doc["features"]), self.store.count("steps"), src)
            stored = {(r["session_id"], r["index"]): r for r in self.store.rows("steps")}
            for feat in doc["features"][::40]:
                p = feat["properties"]
                r = stored[(p["session_id"], p["index"])]
                self.assertAlmostEqual(feat["geometry"]["coordinates"][0], r["coords"][0][0], delta=1e-7)
                self.assertAlmostEqual(feat["geometry"]["coordinates"][1], r["coords"][0][1], delta=1e-7)

    def test_ogrinfo_oapif(self):
        info = self.gdal("ogrinfo", "-ro", "-so", "-al", "OAPIF:" + self.base + "/ogc")
        self.assertEqual(self.feature_count(info, "steps"), self.store.count("steps"))
        self.assertEqual(self.feature_count(info, "trajectories"), self.store.count("trajectories"))


@unittest.skipIf(WebFeatureService is None, "python3-owslib is not installed")
class OwsLib(WalksTest):
    def test_wfs_2_0_and_1_1(self):
        for version in ("2.0.0", "1.1.0"):
            wfs = WebFeatureService(self.base + "/wfs", version=version, username="owslib",
                                    password=self.tokens["reader"], timeout=60)
            names = list(wfs.contents)
            for t in ("steps", "trajectories", "gnss_fixes", "control_points"):
                self.assertTrue(any(n.endswith(t) for n in names), (version, names))
            steps = [n for n in names if n.endswith("steps")][0]
            self.assertIn("getfeature", [op.name.lower() for op in wfs.operations])
            r = wfs.getfeature(typename=[steps], maxfeatures=25)
            body = r.read()
            body = body.encode() if isinstance(body, str) else body
            self.assertEqual(body.count(b"<traverse:steps"), 25, version)
            subprocess.run(["xmllint", "--noout", "-"], input=body, check=True)


class XmlLint(WalksTest):
    """Every XML response is well-formed (xmllint --noout), and GetFeature output is valid
    (xmllint --schema) against the application schema DescribeFeatureType serves, with the OGC
    schemas it names replaced offline by the stand-ins in tests/server/xsd (see catalog.xml)."""

    XSD_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "xsd")
    CATALOG = os.path.join(XSD_DIR, "catalog.xml")
    # version → (WFS namespace, WFS schema the documents name, type-name key, count key)
    WFS = {
        "2.0.0": ("http://www.opengis.net/wfs/2.0", "http://schemas.opengis.net/wfs/2.0/wfs.xsd",
                  "TYPENAMES", "COUNT"),
        "1.1.0": ("http://www.opengis.net/wfs", "http://schemas.opengis.net/wfs/1.1.0/wfs.xsd",
                  "TYPENAME", "MAXFEATURES"),
        "1.0.0": ("http://www.opengis.net/wfs",
                  "http://schemas.opengis.net/wfs/1.0.0/WFS-basic.xsd", "TYPENAME", "MAXFEATURES"),
    }

    def xml(self, query, status=200):
        r = self.server.request("GET", "/wfs?" + query, token=self.tokens["reader"])
        self.assertEqual(r.status, status, (query, r.body[:500]))
        p = subprocess.run(["xmllint", "--noout", "-"], input=r.body, capture_output=True)
        self.assertEqual(p.returncode, 0, (query, p.stderr.decode()[:500]))
        return r

    def test_every_response(self):
        for v in ("2.0.0", "1.1.0", "1.0.0"):
            self.xml(f"SERVICE=WFS&VERSION={v}&REQUEST=GetCapabilities")
            tn = "TYPENAMES" if v == "2.0.0" else "TYPENAME"
            self.xml(f"SERVICE=WFS&VERSION={v}&REQUEST=DescribeFeatureType&{tn}=traverse:steps")
            count = "COUNT" if v == "2.0.0" else "MAXFEATURES"
            self.xml(f"SERVICE=WFS&VERSION={v}&REQUEST=GetFeature&{tn}=traverse:steps&{count}=5")
            self.xml(f"SERVICE=WFS&VERSION={v}&REQUEST=GetFeature&{tn}=traverse:trajectories")
        self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=ListStoredQueries")
        self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=DescribeStoredQueries")
        self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&STOREDQUERY_ID="
                 "urn:ogc:def:query:OGC-WFS::GetFeatureById&ID=steps.1")
        self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:nothing", status=400)
        self.xml("VERSION=2.0.0&REQUEST=GetCapabilities", status=400)

    # --- schema validation ---------------------------------------------------------------------

    def schema_dir(self):
        d = os.path.join(self.tmp, "xsd")
        os.makedirs(d, exist_ok=True)
        return d

    def save(self, name, body):
        path = os.path.join(self.schema_dir(), name)
        with open(path, "wb") as f:
            f.write(body)
        return path

    def application_schema(self, version, typename):
        """DescribeFeatureType for one type, saved; notes the namespace it declares."""
        key = self.WFS[version][2]
        r = self.xml(f"SERVICE=WFS&VERSION={version}&REQUEST=DescribeFeatureType&{key}={typename}")
        m = re.search(rb'targetNamespace="([^"]+)"', r.body)
        self.assertIsNotNone(m, r.body[:500])
        self.namespace = m.group(1).decode()
        return self.save(f"{typename.split(':')[-1]}-{version}.xsd", r.body)

    def driver(self, version, schema_path):
        """A schema that only imports the WFS stand-in (by its OGC address, through the catalog)
        and the saved application schema, so xmllint can validate against both at once."""
        wfs_ns, wfs_xsd = self.WFS[version][:2]
        text = ('<?xml version="1.0" encoding="UTF-8"?>\n'
                '<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema">\n'
                f'  <xs:import namespace="{wfs_ns}" schemaLocation="{wfs_xsd}"/>\n'
                f'  <xs:import namespace="{self.namespace}" schemaLocation="{schema_path}"/>\n'
                '</xs:schema>\n')
        return self.save(os.path.basename(schema_path)[:-4] + ".driver.xsd", text.encode())

    def schema_check(self, driver, body, name):
        """xmllint --schema on one document: (passed, what xmllint said)."""
        doc = self.save(name, body)
        p = subprocess.run(["xmllint", "--noout", "--nonet", "--schema", driver, doc],
                           capture_output=True, text=True, timeout=120,
                           env=dict(os.environ, XML_CATALOG_FILES=self.CATALOG))
        said = p.stderr.strip()
        # Anything besides the verdict line (a warning, a skipped import) is a failure too.
        clean = said == f"{doc} validates"
        return p.returncode == 0 and clean, said

    def assert_valid(self, driver, body, name, what):
        ok, said = self.schema_check(driver, body, name)
        self.assertTrue(ok, f"{what} is not valid against {os.path.basename(driver)}:\n"
                            + said[:3000])

    def assert_invalid(self, driver, body, name, what, expected_in_message):
        ok, said = self.schema_check(driver, body, name)
        self.assertFalse(ok, f"{what} was accepted, but it is broken")
        self.assertIn(expected_in_message, said, what)
        self.assertNotIn("failed to compile", said, what)

    def empty_collection(self, version):
        """The smallest valid GetFeature response: proves the schemas compile on their own."""
        if version == "2.0.0":
            return (b'<wfs:FeatureCollection xmlns:wfs="http://www.opengis.net/wfs/2.0" '
                    b'timeStamp="2024-05-01T10:00:00Z" numberMatched="0" numberReturned="0"/>')
        bounded = (b'<gml:boundedBy><gml:null>unknown</gml:null></gml:boundedBy>'
                   if version == "1.0.0" else b"")
        return (b'<wfs:FeatureCollection xmlns:wfs="http://www.opengis.net/wfs" '
                b'xmlns:gml="http://www.opengis.net/gml">' + bounded + b"</wfs:FeatureCollection>")

    def feature_types(self):
        types = ["steps", "trajectories"]
        types += [t for t in ("gnss_fixes", "control_points") if self.store.count(t) > 0]
        return types

    def get_feature(self, version, table, count=5, extra=""):
        """GetFeature of one type (count=None: all of it), checked to hold the features asked."""
        _, _, tn, count_key = self.WFS[version]
        query = f"SERVICE=WFS&VERSION={version}&REQUEST=GetFeature&{tn}=traverse:{table}{extra}"
        if count is not None:
            query += f"&{count_key}={count}"
        body = self.xml(query).body
        stored = self.store.count(table)
        expected = stored if count is None else min(count, stored)
        self.assertEqual(body.count(b"<traverse:" + table.encode() + b" "), expected, query)
        return body

    def test_get_feature_is_valid_against_the_served_schemas(self):
        for version in self.WFS:
            for table in self.feature_types():
                with self.subTest(version=version, type=table):
                    schema = self.application_schema(version, "traverse:" + table)
                    driver = self.driver(version, schema)
                    self.assert_valid(driver, self.empty_collection(version),
                                      f"empty-{table}-{version}.xml", "the schemas alone")
                    cases = [(5, "", "GetFeature")]
                    if version == "2.0.0":
                        cases.append((5, "&SRSNAME=EPSG:2056", "GetFeature in EPSG:2056"))
                        if table == "steps":
                            cases.append((None, "", "GetFeature of every step"))
                    for i, (count, extra, what) in enumerate(cases):
                        body = self.get_feature(version, table, count, extra)
                        self.assert_valid(driver, body, f"{table}-{version}-{i}.xml",
                                          f"{what} of {table}, WFS {version}")
        with self.subTest(request="GetFeatureById"):
            driver = self.driver("2.0.0", self.application_schema("2.0.0", "traverse:steps"))
            r = self.xml("SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&STOREDQUERY_ID="
                         "urn:ogc:def:query:OGC-WFS::GetFeatureById&ID=steps.1")
            self.assertRegex(r.body, rb'^<\?xml[^>]*>\s*<traverse:steps [^>]*gml:id="steps\.1"')
            self.assert_valid(driver, r.body, "by-id.xml", "GetFeatureById steps.1")

    def test_schema_check_rejects_broken_documents(self):
        driver = self.driver("2.0.0", self.application_schema("2.0.0", "traverse:steps"))
        good = self.get_feature("2.0.0", "steps")
        self.assert_valid(driver, good, "good.xml", "the untouched GetFeature")

        def broken(pattern, replacement):
            body, n = re.subn(pattern, replacement, good, count=1)
            self.assertEqual(n, 1, pattern)
            return body

        self.assert_invalid(
            driver, broken(rb"<traverse:index>\d+</traverse:index>",
                           b"<traverse:index>first</traverse:index>"),
            "text-index.xml", "a step with a text index", "}index': 'first'")
        # index moved in front of the geometry: the properties are out of order
        self.assert_invalid(
            driver, broken(rb"(<traverse:steps [^>]*>)(.*?)(<traverse:index>\d+</traverse:index>)",
                           rb"\1\3\2"),
            "out-of-order.xml", "a step whose index precedes its geometry",
            "}index': This element is not expected")
        self.assert_invalid(
            driver, broken(rb"<traverse:steps (.*?)</traverse:steps>",
                           rb"<traverse:stairs \1</traverse:stairs>"),
            "undeclared.xml", "a member of an undeclared feature type", "}stairs'")
        self.assert_invalid(
            driver, broken(rb'<traverse:steps gml:id="[^"]*"', b"<traverse:steps"),
            "no-id.xml", "a GML 3.2 feature without gml:id", "gml/3.2}id' is required")
        self.assert_invalid(
            driver, broken(rb' numberMatched="\d+"', b""),
            "no-matched.xml", "a collection without numberMatched",
            "'numberMatched' is required")
        # GML 2.1.2: a feature collection without gml:boundedBy is not valid.
        driver10 = self.driver("1.0.0", self.application_schema("1.0.0", "traverse:steps"))
        self.assert_valid(driver10, self.empty_collection("1.0.0"), "empty10.xml",
                          "a 1.0.0 collection bounded by gml:null")
        self.assert_invalid(
            driver10, b'<wfs:FeatureCollection xmlns:wfs="http://www.opengis.net/wfs"/>',
            "unbounded10.xml", "a 1.0.0 collection without gml:boundedBy", "gml}boundedBy")


if __name__ == "__main__":
    unittest.main()
