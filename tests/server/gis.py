"""What the GIS-client tests compare against: the features as stored in the GeoPackage, read
with Python's sqlite3 (GeoPackage binary geometry decoded here), or in PostgreSQL, read with
psql; and a store with walks in it."""
import json
import os
import re
import sqlite3
import struct

from harness import ServerTest, psql, simulate


def decode_gpkg_geometry(blob):
    """GeoPackage binary → list of (x, y, z) (z = None for 2-D)."""
    if blob is None:
        return []
    assert blob[:2] == b"GP", blob[:4]
    flags = blob[3]
    envelope = (flags >> 1) & 7
    offset = 8 + {0: 0, 1: 32, 2: 48, 3: 48, 4: 64}[envelope]
    wkb = blob[offset:]
    order = "<" if wkb[0] == 1 else ">"
    (kind,) = struct.unpack(order + "I", wkb[1:5])
    has_z = kind >= 1000
    base = kind % 1000
    n = 3 if has_z else 2
    if base == 1:
        v = struct.unpack(order + "d" * n, wkb[5:5 + 8 * n])
        return [tuple(v) if has_z else (v[0], v[1], None)]
    if base == 2:
        (count,) = struct.unpack(order + "I", wkb[5:9])
        pts = []
        for i in range(count):
            v = struct.unpack(order + "d" * n, wkb[9 + i * 8 * n:9 + (i + 1) * 8 * n])
            pts.append(tuple(v) if has_z else (v[0], v[1], None))
        return pts
    raise AssertionError(f"unexpected WKB type {kind}")


# PostgreSQL's JSON form of a timestamptz, "2026-01-01T00:00:01.5+00:00", and the GeoPackage's.
_PG_TIME = re.compile(r"^(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d)(?:\.(\d+))?\+00:00$")


def _gpkg_time(v):
    m = _PG_TIME.match(v) if isinstance(v, str) else None
    return f"{m.group(1)}.{(m.group(2) or '').ljust(3, '0')[:3]}Z" if m else v


class Store:
    """The stored features: DATA_DIR/traverse.gpkg, or the PostgreSQL database `uri`. Rows are
    dicts of the columns, the geometry as "coords" [(x, y, z or None)], times as the
    GeoPackage writes them."""

    def __init__(self, data_dir, uri=None):
        self.path = os.path.join(data_dir, "traverse.gpkg")
        self.uri = uri

    def rows(self, table, where="1=1", params=()):
        if self.uri:
            assert not params, "on PostgreSQL, put the values in `where`"
            # Coordinates to the last digit (17: round trip); the row's alias is no column's name
            # (steps has a column t).
            sql = (f"SELECT (to_jsonb(row_) - 'geom') || jsonb_build_object('coords', "
                   f"ST_AsGeoJSON(row_.geom, 17)::jsonb) FROM {table} row_ WHERE {where} ORDER BY fid")
            out = []
            for (doc,) in psql(self.uri, sql):
                d = {k: _gpkg_time(v) for k, v in json.loads(doc).items()}
                g = d.pop("coords")
                pts = [g["coordinates"]] if g and g["type"] == "Point" else (g or {}).get("coordinates", [])
                d["coords"] = [tuple(p) if len(p) == 3 else (p[0], p[1], None) for p in pts]
                out.append(d)
            return out
        con = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True)
        con.row_factory = sqlite3.Row
        out = []
        for r in con.execute(f"SELECT * FROM {table} WHERE {where} ORDER BY fid", params):
            d = dict(r)
            d["coords"] = decode_gpkg_geometry(d.pop("geom"))
            out.append(d)
        con.close()
        return out

    def count(self, table):
        if self.uri:
            return int(psql(self.uri, f"SELECT count(*) FROM {table}")[0][0])
        con = sqlite3.connect(f"file:{self.path}?mode=ro", uri=True)
        n = con.execute(f"SELECT count(*) FROM {table}").fetchone()[0]
        con.close()
        return n


class WalksTest(ServerTest):
    """A server with two reconstructed walks (a loop with control points, a straight street)."""
    server_args = ()

    def setUp(self):
        super().setUp()
        self.sessions = []
        for scenario in ("loop", "straight"):
            r = self.upload(simulate(scenario, self.tmp))
            assert r.status == 201, r
            self.sessions.append(r.json()["id"])
        for sid in self.sessions:
            s = self.server.wait_done(sid, self.tokens["reader"])
            assert s["status"] == "done", s
        self.store = Store(self.data, self.store_uri)
        self.base = f"http://127.0.0.1:{self.server.port}"
