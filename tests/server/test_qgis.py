"""QGIS itself (headless PyQGIS, the WFS and OAPIF providers) against a real `traverse serve`."""
import math
import os
from urllib.parse import urlsplit
import subprocess
import unittest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
try:
    from qgis.core import (QgsApplication, QgsDataSourceUri, QgsFeatureRequest, QgsRectangle,
                           QgsVectorLayer, QgsWkbTypes)
except ImportError:  # pragma: no cover - python3-qgis is installed by scripts/install-deps.sh
    QgsApplication = None

from gis import WalksTest

_app = None


def qgis():
    global _app
    if _app is None:
        QgsApplication.setPrefixPath("/usr", True)
        _app = QgsApplication([], False)
        _app.initQgis()
    return _app


def store_layer(test, table):
    """A layer opened on the store itself, bypassing the server: the GeoPackage file (the ogr
    provider), or the PostGIS table (the postgres provider)."""
    if test.store_uri:
        u = urlsplit(test.store_uri)
        uri = QgsDataSourceUri()
        uri.setConnection(u.hostname, str(u.port), u.path.lstrip("/"), u.username or "", "")
        uri.setDataSource("public", table, "geom", "", "fid")
        layer = QgsVectorLayer(uri.uri(False), table, "postgres")
    else:
        layer = QgsVectorLayer(os.path.join(test.data, "traverse.gpkg") + "|layername=" + table,
                               table, "ogr")
    return layer


@unittest.skipIf(QgsApplication is None, "python3-qgis is not installed")
class Qgis(WalksTest):
    def setUp(self):
        super().setUp()
        qgis()

    def wfs_layer(self, typename, version, paging=True, srsname="EPSG:4326", page_size=None):
        uri = QgsDataSourceUri()
        uri.setParam("url", self.base + "/wfs")
        uri.setParam("typename", "traverse:" + typename)
        uri.setParam("version", version)
        uri.setParam("srsname", srsname)
        uri.setParam("pagingEnabled", "true" if paging else "false")
        if page_size:
            uri.setParam("pageSize", str(page_size))
        uri.setUsername("qgis")
        uri.setPassword(self.tokens["reader"])
        layer = QgsVectorLayer(uri.uri(False), typename, "WFS")
        self.assertTrue(layer.isValid(), f"WFS {version} {typename} is not valid in QGIS")
        return layer

    def oapif_layer(self, typename):
        uri = (f"url='{self.base}/ogc' typename='{typename}' username='qgis' "
               f"password='{self.tokens['reader']}'")
        layer = QgsVectorLayer(uri, typename, "OAPIF")
        self.assertTrue(layer.isValid(), f"OAPIF {typename} is not valid in QGIS")
        return layer

    def check_layer(self, layer, table, key):
        stored = self.store.rows(table)
        # The geometry type QGIS read from the schema (GML 3.2 names a line a curve).
        want = QgsWkbTypes.PointGeometry if table == "steps" else QgsWkbTypes.LineGeometry
        self.assertEqual(QgsWkbTypes.geometryType(layer.wkbType()), want,
                         QgsWkbTypes.displayString(layer.wkbType()))
        self.assertEqual(layer.featureCount(), len(stored))
        by_key = {tuple(r[k] for k in key): r for r in stored}
        seen = set()
        for f in layer.getFeatures():
            k = tuple(f[k] for k in key)
            self.assertNotIn(k, seen, f"feature {k} came twice")
            seen.add(k)
            r = by_key[k]
            g = f.geometry()
            if table == "steps":
                p = g.constGet()
                self.assertAlmostEqual(p.x(), r["coords"][0][0], delta=1e-7)
                self.assertAlmostEqual(p.y(), r["coords"][0][1], delta=1e-7)
                for col in ("length_m", "azimuth_deg", "sigma_e_m", "altitude_m"):
                    self.assertAlmostEqual(float(f[col]), r[col], places=6, msg=col)
                self.assertEqual(f["motion"], r["motion"])
                self.assertEqual(f["session_id"], r["session_id"])
            else:
                v = g.vertexAt(0)
                self.assertAlmostEqual(v.x(), r["coords"][0][0], delta=1e-7)
                self.assertAlmostEqual(v.y(), r["coords"][0][1], delta=1e-7)
        self.assertEqual(seen, set(by_key), "every stored feature comes exactly once")

    def test_the_store_opens_directly_as_layers(self):
        # A GIS user may bypass the server and open the store's tables as the layers they are.
        kinds = {"steps": QgsWkbTypes.PointZ, "trajectories": QgsWkbTypes.LineStringZ,
                 "gnss_fixes": QgsWkbTypes.Point, "control_points": QgsWkbTypes.Point}
        for table, wkb in kinds.items():
            layer = store_layer(self, table)
            self.assertTrue(layer.isValid(), f"{table} does not open in QGIS ({layer.providerType()})")
            self.assertEqual(layer.wkbType(), wkb, QgsWkbTypes.displayString(layer.wkbType()))
            self.assertEqual(layer.crs().authid(), "EPSG:4326")
            self.assertEqual(layer.featureCount(), len(self.store.rows(table)), table)
        steps = {(f["session_id"], f["index"]): f for f in store_layer(self, "steps").getFeatures()}
        for r in self.store.rows("steps"):
            f = steps[(r["session_id"], r["index"])]
            self.assertAlmostEqual(f.geometry().constGet().z(), r["coords"][0][2], places=6)
            self.assertAlmostEqual(float(f["length_m"]), r["length_m"], places=9)

    def test_wfs_2_steps_paging_on_and_off(self):
        # Pages of 100 make QGIS page many times over the ~740 steps.
        self.check_layer(self.wfs_layer("steps", "2.0.0", paging=True, page_size=100), "steps",
                         ("session_id", "index"))
        self.check_layer(self.wfs_layer("steps", "2.0.0", paging=False), "steps", ("session_id", "index"))

    def test_wfs_1_1_steps_and_trajectories(self):
        self.check_layer(self.wfs_layer("steps", "1.1.0"), "steps", ("session_id", "index"))
        self.check_layer(self.wfs_layer("trajectories", "1.1.0"), "trajectories", ("session_id",))

    def test_wfs_2_trajectories(self):
        self.check_layer(self.wfs_layer("trajectories", "2.0.0"), "trajectories", ("session_id",))

    def test_oapif_steps_and_trajectories(self):
        self.check_layer(self.oapif_layer("steps"), "steps", ("session_id", "index"))
        self.check_layer(self.oapif_layer("trajectories"), "trajectories", ("session_id",))

    def test_bbox_returns_exactly_the_features_inside(self):
        stored = self.store.rows("steps")
        xs = sorted(r["coords"][0][0] for r in stored)
        ys = sorted(r["coords"][0][1] for r in stored)
        # Edges half-way between two steps: none lies on them, whatever the rounding of BBOX.
        mid = lambda v, i: (v[i] + v[i + 1]) / 2
        rect = (mid(xs, len(xs) // 4), mid(ys, len(ys) // 4), mid(xs, 3 * len(xs) // 4),
                mid(ys, 3 * len(ys) // 4))
        inside = {(r["session_id"], r["index"]) for r in stored
                  if rect[0] <= r["coords"][0][0] <= rect[2] and rect[1] <= r["coords"][0][1] <= rect[3]}
        self.assertGreater(len(inside), 10)
        for layer in (self.wfs_layer("steps", "2.0.0"), self.wfs_layer("steps", "1.1.0"),
                      self.oapif_layer("steps")):
            req = QgsFeatureRequest().setFilterRect(QgsRectangle(*rect))
            got = {(f["session_id"], f["index"]) for f in layer.getFeatures(req)}
            self.assertEqual(got, inside, layer.providerType())

    def test_projected_srsname_equals_proj(self):
        layer = self.wfs_layer("steps", "2.0.0", srsname="EPSG:2056")
        stored = {(r["session_id"], r["index"]): r for r in self.store.rows("steps")}
        feats = list(layer.getFeatures())
        self.assertEqual(len(feats), len(stored))
        sample = feats[:: max(1, len(feats) // 25)]
        # PROJ's answer for the stored lon/lat (cs2cs reads lat lon for EPSG:4326).
        text = "".join(f"{stored[(f['session_id'], f['index'])]['coords'][0][1]} "
                       f"{stored[(f['session_id'], f['index'])]['coords'][0][0]}\n" for f in sample)
        out = subprocess.run(["cs2cs", "-f", "%.4f", "EPSG:4326", "EPSG:2056"], input=text,
                             capture_output=True, text=True, check=True).stdout.split("\n")
        for f, line in zip(sample, out):
            e, n = (float(v) for v in line.split()[:2])
            p = f.geometry().constGet()
            self.assertAlmostEqual(p.x(), e, delta=1e-3)
            self.assertAlmostEqual(p.y(), n, delta=1e-3)
            self.assertGreater(p.x(), 2e6)  # easting first: the axis order is right


if __name__ == "__main__":
    unittest.main()
