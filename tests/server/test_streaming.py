"""Large pages of features are written onto the socket as they are read (chunked), complete and
consistent, whatever the client does: HTTP/1.0, keep-alive, leaving in the middle."""
import http.client
import json
import re
import socket
import time
import xml.etree.ElementTree as ET

from gis import Store
from harness import ServerTest, basic, simulate

GML32 = "{http://www.opengis.net/gml/3.2}"


class Streaming(ServerTest):
    def setUp(self):
        super().setUp()
        # Over 2,000 steps: pages of all of them are streamed (server/http/page_stream.hpp).
        self.sessions = []
        for scenario in ("intermittent-gnss", "straight"):
            r = self.upload(simulate(scenario, self.tmp))
            self.assertEqual(r.status, 201, r)
            self.sessions.append(r.json()["id"])
        for sid in self.sessions:
            self.assertEqual(self.server.wait_done(sid, self.tokens["reader"])["status"], "done")
        self.store = Store(self.data, self.store_uri)
        self.n = self.store.count("steps")
        self.assertGreater(self.n, 2000)

    def get(self, path, version=None):
        """The response's status, headers (lower-case) and whole body, over one connection."""
        conn = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=60)
        if version == 10:
            conn._http_vsn, conn._http_vsn_str = 10, "HTTP/1.0"
        conn.request("GET", path, headers={"Authorization": basic(self.tokens["reader"])})
        r = conn.getresponse()
        body = r.read()
        headers = {k.lower(): v for k, v in r.getheaders()}
        conn.close()
        return r.status, headers, body

    def test_wfs_gml_page_of_every_step_is_chunked_and_complete(self):
        for version, count in (("2.0.0", "COUNT"), ("1.1.0", "MAXFEATURES"), ("1.0.0", "MAXFEATURES")):
            tn = "TYPENAMES" if version == "2.0.0" else "TYPENAME"
            status, headers, body = self.get(
                f"/wfs?SERVICE=WFS&VERSION={version}&REQUEST=GetFeature&{tn}=traverse:steps&{count}=10000")
            self.assertEqual(status, 200, body[:300])
            self.assertEqual(headers.get("transfer-encoding"), "chunked", version)
            self.assertNotIn("content-length", headers)
            self.assertGreater(len(body), 2 * 256 * 1024)  # several parts
            root = ET.fromstring(body)  # well-formed to the last byte
            ids = re.findall(rb'<traverse:steps (?:gml:id|fid)="steps\.(\d+)"', body)
            self.assertEqual(sorted(int(i) for i in ids),
                             [r["fid"] for r in self.store.rows("steps")], version)
            if version == "2.0.0":
                self.assertEqual(root.get("numberMatched"), str(self.n))
                self.assertEqual(root.get("numberReturned"), str(self.n))
            elif version == "1.1.0":
                self.assertEqual(root.get("numberOfFeatures"), str(self.n))

    def test_wfs_page_in_a_projected_crs_matches_the_whole_answer(self):
        # A streamed page (all steps) and the same steps in whole pages of 1,000 agree exactly.
        q = ("/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps"
             "&SRSNAME=EPSG:2056&OUTPUTFORMAT=application/json")
        status, headers, body = self.get(q)
        self.assertEqual(headers.get("transfer-encoding"), "chunked")
        streamed = json.loads(body)
        self.assertEqual(streamed["numberReturned"], self.n)
        whole = []
        for start in range(0, self.n, 1000):
            s2, h2, b2 = self.get(q + f"&COUNT=1000&STARTINDEX={start}")
            self.assertIn("content-length", h2)
            whole += json.loads(b2)["features"]
        self.assertEqual(streamed["features"], whole)

    def test_oapif_items_beyond_the_page_cap_are_streamed(self):
        status, headers, body = self.get("/ogc/collections/steps/items?limit=10000&offset=7")
        self.assertEqual(status, 200, body[:300])
        self.assertEqual(headers.get("transfer-encoding"), "chunked")
        self.assertEqual(headers.get("content-type"), "application/geo+json")
        self.assertIn("content-crs", headers)
        doc = json.loads(body)
        self.assertEqual(doc["numberMatched"], self.n)
        self.assertEqual(doc["numberReturned"], self.n - 7)
        self.assertEqual([f["id"] for f in doc["features"]],
                         [r["fid"] for r in self.store.rows("steps")][7:])
        self.assertNotIn("next", [link["rel"] for link in doc["links"]])
        # A streamed page that stops short of the end links to the rest.
        _, _, body = self.get("/ogc/collections/steps/items?limit=2100")
        doc = json.loads(body)
        self.assertEqual(doc["numberReturned"], 2100)
        nxt = [link["href"] for link in doc["links"] if link["rel"] == "next"]
        self.assertEqual(len(nxt), 1)
        self.assertIn("offset=2100", nxt[0])

    def test_http_1_0_client_gets_the_body_until_the_close(self):
        status, headers, body = self.get("/ogc/collections/steps/items?limit=10000", version=10)
        self.assertEqual(status, 200)
        self.assertNotIn("transfer-encoding", headers)  # HTTP/1.0 has no chunks
        self.assertEqual(len(json.loads(body)["features"]), self.n)

    def test_keep_alive_after_a_streamed_page(self):
        conn = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=60)
        h = {"Authorization": basic(self.tokens["reader"])}
        for path in ("/ogc/collections/steps/items?limit=10000", "/ogc/collections/steps/items?limit=5",
                     "/ogc/collections/steps/items?limit=10000&offset=1"):
            conn.request("GET", path, headers=h)
            r = conn.getresponse()
            doc = json.loads(r.read())
            self.assertEqual(r.status, 200)
            self.assertEqual(r.getheader("Connection", "keep-alive").lower(), "keep-alive")
            self.assertEqual(len(doc["features"]), min(self.n - (1 if "offset" in path else 0),
                                                        5 if "limit=5" in path else 10000))
        conn.close()

    def test_head_gives_the_headers_and_no_body(self):
        conn = http.client.HTTPConnection("127.0.0.1", self.server.port, timeout=60)
        h = {"Authorization": basic(self.tokens["reader"])}
        small = "/ogc/collections/steps/items?limit=5"
        conn.request("GET", small, headers=h)
        r = conn.getresponse()
        length = len(r.read())
        for path, chunked in ((small, False), ("/ogc/collections/steps/items?limit=10000", True),
                              ("/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps",
                               True)):
            conn.request("HEAD", path, headers=h)
            r = conn.getresponse()
            self.assertEqual(r.status, 200, path)
            self.assertEqual(r.read(), b"")
            if chunked:
                self.assertEqual(r.getheader("Transfer-Encoding"), "chunked", path)
            else:
                self.assertEqual(int(r.getheader("Content-Length")), length)
        # The connection is still in step: no body was sent after the headers.
        conn.request("GET", small, headers=h)
        r = conn.getresponse()
        self.assertEqual(len(json.loads(r.read())["features"]), 5)
        conn.close()

    def test_clients_leaving_midway_release_their_page(self):
        request = (f"GET /wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=traverse:steps "
                   f"HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {self.tokens['reader']}\r\n\r\n").encode()
        # More clients than the reader connections a page may hold: each must give its back.
        for _ in range(40):
            s = socket.create_connection(("127.0.0.1", self.server.port))
            s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
            s.sendall(request)
            self.assertTrue(s.recv(4096).startswith(b"HTTP/1.1 200"))
            s.close()  # a reset: the server's next write fails
        deadline = time.time() + 20
        while time.time() < deadline and " 499 " not in self.server.read_log():
            time.sleep(0.1)
        self.assertIn(" 499 ", self.server.read_log())
        status, headers, body = self.get("/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature"
                                         "&TYPENAMES=traverse:steps")
        self.assertEqual(status, 200, body[:300])
        self.assertEqual(len(ET.fromstring(body).findall("{http://www.opengis.net/wfs/2.0}member")),
                         self.n)
        # The store is still written to and read from afterwards: the snapshots ended.
        r = self.upload(simulate("loop", self.tmp))
        self.assertEqual(self.server.wait_done(r.json()["id"], self.tokens["reader"])["status"], "done")
        status, _, body = self.get("/ogc/collections/steps/items?limit=10000")
        self.assertEqual(json.loads(body)["numberMatched"], self.store.count("steps"))
        self.assertGreater(self.store.count("steps"), self.n)


if __name__ == "__main__":
    import unittest
    unittest.main()
