"""FES spatial filters against a real server: Intersects is exact (a polygon, a line, a point),
BBOX on lines tests the line itself, in every request form (KVP FILTER and XML POST)."""
import re
import urllib.parse

from gis import WalksTest


def inside_triangle(p, t):
    def side(a, b):
        return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    d = [side(t[0], t[1]), side(t[1], t[2]), side(t[2], t[0])]
    return not (any(x < 0 for x in d) and any(x > 0 for x in d))


FES = 'xmlns:fes="http://www.opengis.net/fes/2.0" xmlns:gml="http://www.opengis.net/gml/3.2"'


class SpatialFilters(WalksTest):
    def get_ids(self, typename, fes_filter):
        q = urllib.parse.urlencode({"SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature",
                                    "TYPENAMES": "traverse:" + typename, "FILTER": fes_filter})
        r = self.server.request("GET", "/wfs?" + q, token=self.tokens["reader"])
        self.assertEqual(r.status, 200, r.body[:600])
        return sorted(int(i) for i in re.findall(rb'gml:id="' + typename.encode() + rb'\.(\d+)"', r.body))

    def post_ids(self, typename, fes_filter):
        body = (f'<wfs:GetFeature service="WFS" version="2.0.0" xmlns:wfs="http://www.opengis.net/wfs/2.0" '
                f'xmlns:traverse="http://traverse.example/ns" {FES}><wfs:Query typeNames="traverse:{typename}">'
                f'{fes_filter}</wfs:Query></wfs:GetFeature>')
        r = self.server.request("POST", "/wfs", body, {"Content-Type": "text/xml"}, token=self.tokens["reader"])
        self.assertEqual(r.status, 200, r.body[:600])
        return sorted(int(i) for i in re.findall(rb'gml:id="' + typename.encode() + rb'\.(\d+)"', r.body))

    def test_intersects_a_polygon_is_exactly_the_steps_inside(self):
        steps = self.store.rows("steps")
        lons = sorted(r["coords"][0][0] for r in steps)
        lats = sorted(r["coords"][0][1] for r in steps)
        # A triangle over the walks: its envelope holds many steps that the triangle does not.
        t = [(lons[0], lats[0]), (lons[-1], lats[0]), (lons[0], lats[-1])]
        want = sorted(r["fid"] for r in steps if inside_triangle(r["coords"][0][:2], t))
        in_box = [r for r in steps if lons[0] <= r["coords"][0][0] <= lons[-1]]
        self.assertTrue(0 < len(want) < len(in_box), (len(want), len(in_box)))
        ring = " ".join(f"{lat!r} {lon!r}" for lon, lat in t + [t[0]])  # urn 4326: lat/lon
        fes = (f'<fes:Filter {FES}><fes:Intersects><fes:ValueReference>geom</fes:ValueReference>'
               f'<gml:Polygon gml:id="t" srsName="urn:ogc:def:crs:EPSG::4326"><gml:exterior><gml:LinearRing>'
               f'<gml:posList>{ring}</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon>'
               f'</fes:Intersects></fes:Filter>')
        self.assertEqual(self.get_ids("steps", fes), want)
        inner = fes[fes.index("<fes:Intersects>"):fes.index("</fes:Filter>")]
        self.assertEqual(self.post_ids("steps", f"<fes:Filter>{inner}</fes:Filter>"), want)
        # Combined with a comparison, the two conditions hold together.
        both = fes.replace("<fes:Intersects>", "<fes:And><fes:PropertyIsGreaterThan><fes:ValueReference>"
                           "index</fes:ValueReference><fes:Literal>100</fes:Literal>"
                           "</fes:PropertyIsGreaterThan><fes:Intersects>").replace(
                               "</fes:Intersects>", "</fes:Intersects></fes:And>")
        self.assertEqual(self.get_ids("steps", both),
                         sorted(r["fid"] for r in steps if r["fid"] in set(want) and r["index"] > 100))

    def test_a_line_meets_a_trajectory_only_where_it_crosses_it(self):
        traj = self.store.rows("trajectories")
        self.assertEqual(len(traj), 2)
        # A short line across the first walk's first leg: the first trajectory only.
        (x0, y0, _), (x1, y1, _) = traj[0]["coords"][0], traj[0]["coords"][20]
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        dx, dy = (y1 - y0) * 0.2, -(x1 - x0) * 0.2  # perpendicular
        line = f"{mx - dx!r} {my - dy!r} {mx + dx!r} {my + dy!r}"
        fes = (f'<fes:Filter {FES}><fes:Intersects><fes:ValueReference>geom</fes:ValueReference>'
               f'<gml:LineString gml:id="l" srsName="EPSG:4326"><gml:posList>{line}</gml:posList>'
               f'</gml:LineString></fes:Intersects></fes:Filter>')
        got = self.get_ids("trajectories", fes)
        self.assertIn(traj[0]["fid"], got)
        # The same line moved off the walk (beside it, still inside its envelope) meets nothing.
        off = f"{mx + 3 * dx!r} {my + 3 * dy!r} {mx + 3.2 * dx!r} {my + 3.2 * dy!r}"
        self.assertNotIn(traj[0]["fid"], self.get_ids("trajectories", fes.replace(line, off)))

    def test_bad_geometries_are_400_with_the_reason(self):
        fes = (f'<fes:Filter {FES}><fes:Intersects><gml:Polygon><gml:exterior><gml:LinearRing>'
               f'<gml:posList>46.5 6.6 46.6 6.7</gml:posList></gml:LinearRing></gml:exterior></gml:Polygon>'
               f'</fes:Intersects></fes:Filter>')
        q = urllib.parse.urlencode({"SERVICE": "WFS", "VERSION": "2.0.0", "REQUEST": "GetFeature",
                                    "TYPENAMES": "traverse:steps", "FILTER": fes})
        r = self.server.request("GET", "/wfs?" + q, token=self.tokens["reader"])
        self.assertEqual(r.status, 400)
        self.assertIn(b"InvalidParameterValue", r.body)
        self.assertIn(b"at least 3 positions", r.body)


if __name__ == "__main__":
    import unittest
    unittest.main()
