"""Issue 26, the HTTP front as an attacker tries it: credentials never leave in a body, a link or
the log; a request's cost is settled on its headers (who asks, what its route takes, what the
bodies in flight leave room for) before its body is read; label sets stay bounded; a
Transfer-Encoding that does not end in chunked is refused and the connection closed.
"""
import gzip
import json
import os
import random
import socket
import time
import unittest

from harness import Server, ServerTest, basic, run, simulate


def rss_mb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


def raw_exchange(port, data, timeout=10):
    """Sends bytes as they are and reads until the server closes (or the timeout)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    s.sendall(data)
    answer = b""
    try:
        while part := s.recv(65536):
            answer += part
    except socket.timeout:
        pass
    s.close()
    return answer.decode(errors="replace")


class Credentials(ServerTest):
    """Finding 1: the response cache handed the first requester's ?token= to whoever came next."""

    def setUp(self):
        super().setUp()
        body = simulate("loop", self.tmp)
        r = self.upload(body)
        self.assertEqual(r.status, 201, r)
        self.server.wait_done(r.json()["id"], self.tokens["reader"])

    def assert_no_token(self, body, *tokens):
        text = body.decode(errors="replace")
        for t in tokens:
            self.assertNotIn(t, text)
        self.assertNotIn("token=", text)

    def test_links_never_carry_the_token_and_cached_answers_do_not_depend_on_who_asked(self):
        admin, reader = self.tokens["admin"], self.tokens["reader"]
        for path in ("/ogc/collections/steps/items?limit=2",
                     "/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&TYPENAMES=steps&COUNT=2",
                     "/ogc/collections/steps/items/1"):
            sep = "&" if "?" in path else "?"
            first = self.server.request("GET", path + sep + "token=" + admin)
            self.assertEqual(first.status, 200, (path, first))
            self.assert_no_token(first.body, admin)
            # The same URL from a reader, without token=: the kept answer names no credential.
            second = self.server.request("GET", path, headers={"Authorization": basic(reader)})
            self.assertEqual(second.status, 200, (path, second))
            self.assert_no_token(second.body, admin, reader)
            self.assertEqual(first.body, second.body)
        # A next link followed as it is needs the credential again.
        page = self.server.request("GET", "/ogc/collections/steps/items?limit=2&token=" + admin).json()
        nxt = [l["href"] for l in page["links"] if l["rel"] == "next"][0]
        path = nxt[nxt.index("/ogc"):]
        self.assertEqual(self.server.request("GET", path).status, 401)
        self.assertEqual(self.server.request("GET", path, token=reader).status, 200)
        # An upper-case TOKEN in a WFS query is not echoed into next either.
        r = self.server.request("GET", "/wfs?SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&"
                                "TYPENAMES=steps&COUNT=2&TOKEN=" + admin, token=reader)
        self.assertEqual(r.status, 200, r)
        self.assertNotIn(admin, r.body.decode())
        # Nor one in a form-encoded POST body, whose KVP the links are made of as well.
        r = self.server.request("POST", "/wfs", "SERVICE=WFS&VERSION=2.0.0&REQUEST=GetFeature&"
                                "TYPENAMES=steps&COUNT=2&TOKEN=" + admin,
                                {"Content-Type": "application/x-www-form-urlencoded"}, token=reader)
        self.assertEqual(r.status, 200, r)
        self.assertIn("STARTINDEX=2", r.body.decode())  # it has a next link
        self.assertNotIn(admin, r.body.decode())
        # The admin token that was handed out before could then write: check it never leaves in
        # the REST lists either.
        r = self.server.request("GET", "/api/v1/sessions?limit=1&token=" + admin)
        self.assertEqual(r.status, 200, r)
        self.assert_no_token(r.body, admin)

    def test_the_request_log_redacts_token(self):
        admin = self.tokens["admin"]
        self.server.request("GET", "/ogc/collections/steps/items?limit=1&token=" + admin)
        self.server.request("GET", "/api/v1/sessions?Token=" + admin + "&limit=1")
        self.server.request("GET", "/nowhere?x=1&token=" + admin)
        self.server.stop()
        log = self.server.read_log()
        self.assertNotIn(admin, log)
        self.assertIn("token=REDACTED", log)
        self.assertIn("Token=REDACTED", log)


class PublicRead(ServerTest):
    server_args = ("--public-read",)

    def test_anonymous_readers_get_no_token(self):
        body = simulate("straight", self.tmp)
        r = self.upload(body)
        self.server.wait_done(r.json()["id"], self.tokens["reader"])
        admin = self.tokens["admin"]
        self.server.request("GET", "/ogc/collections/steps/items?limit=2&token=" + admin)
        anonymous = self.server.request("GET", "/ogc/collections/steps/items?limit=2")
        self.assertEqual(anonymous.status, 200, anonymous)
        self.assertNotIn(admin, anonymous.body.decode())


class Admission(ServerTest):
    """Finding 2: memory was reserved from Content-Length before authorization; finding 6: gzip
    was inflated before authorization."""
    server_args = ("--max-upload-mb", "4", "--body-memory-mb", "6", "--request-timeout-s", "3")

    def test_a_large_announcement_to_a_route_without_bodies_is_refused_at_once(self):
        t0 = time.time()
        answer = raw_exchange(self.server.port, b"POST /healthz HTTP/1.1\r\nHost: x\r\n"
                              b"Content-Length: 4000000\r\n\r\nx")
        self.assertTrue(answer.startswith("HTTP/1.1 413"), answer[:200])
        self.assertIn("this resource accepts at most 65536", answer)
        self.assertLess(time.time() - t0, 2.5)  # not the 3 s body timeout: it was never waited for

    def test_an_upload_without_a_token_is_refused_before_its_body(self):
        answer = raw_exchange(self.server.port, b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\n"
                              b"Content-Length: 4000000\r\nExpect: 100-continue\r\n\r\n")
        self.assertTrue(answer.startswith("HTTP/1.1 401"), answer[:200])
        self.assertNotIn("100 Continue", answer)
        # A reader may not send one either.
        answer = raw_exchange(self.server.port, b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\n"
                              b"Authorization: Bearer " + self.tokens["reader"].encode() +
                              b"\r\nContent-Length: 1000\r\n\r\n")
        self.assertTrue(answer.startswith("HTTP/1.1 403"), answer[:200])
        # Nor an admin's JSON route a body larger than a few fields.
        answer = raw_exchange(self.server.port, b"PUT /api/v1/subjects/x HTTP/1.1\r\nHost: x\r\n"
                              b"Authorization: Bearer " + self.tokens["admin"].encode() +
                              b"\r\nContent-Length: 1000000\r\n\r\n")
        self.assertTrue(answer.startswith("HTTP/1.1 413"), answer[:200])

    def test_a_gzip_bomb_without_a_token_is_refused_uninflated(self):
        bomb = gzip.compress(b"\0" * (20 << 20))  # 20 MB inflated, over the 4 MB upload limit
        r = self.server.request("POST", "/api/v1/sessions", bomb,
                                {"Content-Encoding": "gzip", "Content-Type": "application/json"})
        self.assertEqual(r.status, 401, r)  # not 413 "inflates beyond": it was never inflated
        r = self.upload(bomb, headers={"Content-Encoding": "gzip"})
        self.assertEqual(r.status, 413, r)
        self.assertIn("inflates beyond", r.json()["detail"])
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)

    def test_bodies_in_flight_share_one_budget(self):
        device = self.tokens["device"].encode()
        head = (b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + device +
                b"\r\nContent-Type: application/json\r\nContent-Length: 4000000\r\n\r\n")
        holders = []
        for _ in range(2):  # 2 × 4 MB announced: the 6 MB budget holds one of them
            s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
            s.sendall(head + b"{")
            holders.append(s)
        time.sleep(0.5)
        answers = []
        for s in holders:
            s.settimeout(1.0)
            try:
                answers.append(s.recv(65536).decode(errors="replace"))
            except socket.timeout:
                answers.append("")
        refused = [a for a in answers if a.startswith("HTTP/1.1 503")]
        self.assertEqual(len(refused), 1, answers)
        self.assertIn("Retry-After: 5", refused[0])
        self.assertIn("--body-memory-mb", refused[0])
        for s in holders:
            s.close()
        # Once those are gone the budget is free again.
        time.sleep(0.5)
        doc = simulate("straight", self.tmp)
        self.assertEqual(self.upload(doc).status, 201)

    def test_a_body_slow_overall_is_cut(self):
        s = socket.create_connection(("127.0.0.1", self.server.port), timeout=20)
        s.sendall(b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                  self.tokens["device"].encode() +
                  b"\r\nContent-Type: application/json\r\nContent-Length: 1000000\r\n\r\n")
        t0 = time.time()
        answer = ""
        s.settimeout(0.2)
        while time.time() - t0 < 15:  # a byte every 0.5 s: never a pause of 3 s
            try:
                s.sendall(b" ")
            except (BrokenPipeError, ConnectionResetError):
                break
            try:
                part = s.recv(65536)
                if part:
                    answer += part.decode(errors="replace")
                    break
            except socket.timeout:
                pass
            time.sleep(0.3)
        s.close()
        self.assertTrue(answer.startswith("HTTP/1.1 408"), answer[:200])
        self.assertIn("bytes/s on average", answer)
        self.assertLess(time.time() - t0, 10)

    def test_many_large_announcements_hold_no_memory(self):
        before = rss_mb(self.server.proc.pid)
        device = self.tokens["device"].encode()
        socks = []
        for i in range(16):
            s = socket.create_connection(("127.0.0.1", self.server.port), timeout=10)
            target = b"/healthz" if i % 2 else b"/api/v1/sessions"
            s.sendall(b"POST " + target + b" HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " +
                      device + b"\r\nContent-Length: 4000000\r\n\r\nx")
            socks.append(s)
        time.sleep(1)
        self.assertLess(rss_mb(self.server.proc.pid) - before, 40)
        for s in socks:
            s.close()
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)


class Connections(ServerTest):
    """The same class as finding 2: every open connection may hold a 64 kB header buffer, so
    their number is bounded too."""
    server_args = ("--max-connections", "8")

    def test_beyond_the_limit_new_connections_are_turned_away(self):
        held = []
        for _ in range(8):
            s = socket.create_connection(("127.0.0.1", self.server.port), timeout=5)
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")  # headers left unfinished
            held.append(s)
        time.sleep(0.3)
        answer = raw_exchange(self.server.port, b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        self.assertTrue(answer.startswith("HTTP/1.1 503"), answer[:200])
        self.assertIn("Retry-After: 1", answer)
        for s in held:
            s.close()
        time.sleep(0.3)
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)
        self.server.stop()
        self.assertIn("at the connection limit (8", self.server.read_log())


class LiveSessions(ServerTest):
    """The same class again: every live push session holds a real-time engine in memory, so a
    device token may not open them without end."""

    def test_a_device_token_has_a_few_live_sessions_at_most(self):
        out = os.path.join(self.tmp, "push.jsonl")
        run("simulate", "straight", "-o", out, "--as", "sensorlogger-push")
        with open(out, "rb") as f:
            first = json.loads(f.readline())
        answers = []
        for i in range(5):
            first["sessionId"] = f"recording-{i}"
            answers.append(self.server.request(
                "POST", "/api/v1/push/sensorlogger", json.dumps(first),
                {"Content-Type": "application/json"}, token=self.tokens["device"]))
        self.assertEqual([r.status for r in answers[:4]], [200] * 4, answers)
        self.assertEqual(answers[4].status, 429, answers[4])
        self.assertIn("4 live push sessions open", answers[4].json()["detail"])
        self.assertEqual(answers[4].headers.get("retry-after"), "10")
        # Finishing one makes room; an admin is not held to one device's share.
        sid = answers[0].json()["session_id"]
        f = self.server.request("POST", "/api/v1/push/sensorlogger/recording-0/finish", b"",
                                token=self.tokens["device"])
        self.assertIn(f.status, (200, 202), f)
        first["sessionId"] = "recording-5"
        r = self.server.request("POST", "/api/v1/push/sensorlogger", json.dumps(first),
                                {"Content-Type": "application/json"}, token=self.tokens["device"])
        self.assertEqual(r.status, 200, r)
        self.assertNotEqual(r.json()["session_id"], sid)


class Labels(ServerTest):
    """Finding 3: /metrics kept every method name it had seen."""

    def test_invented_methods_are_counted_as_other(self):
        rng = random.Random(26)
        for _ in range(40):
            method = "".join(rng.choice("ABCDEFGHIJKLMNOPQRSTUVWXYZ") for _ in range(2000))
            answer = raw_exchange(self.server.port,
                                  method.encode() + b" /healthz HTTP/1.1\r\nHost: x\r\n"
                                  b"Connection: close\r\n\r\n")
            self.assertTrue(answer.startswith("HTTP/1.1"), answer[:100])
        metrics = self.server.request("GET", "/metrics").body.decode()
        self.assertLess(len(metrics), 20000)
        self.assertIn('method="other"', metrics)
        for line in metrics.splitlines():
            if line.startswith("traverse_http_requests_total{"):
                method = line.split('method="')[1].split('"')[0]
                self.assertIn(method, {"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS",
                                       "PATCH", "other"}, line[:200])
        self.server.stop()
        self.assertLess(max(len(l) for l in self.server.read_log().splitlines()), 3000)


class TransferEncoding(ServerTest):
    """Finding 9: a Transfer-Encoding that does not end in chunked was taken as no body, and the
    body then read as the next request."""

    def test_refused_and_closed(self):
        smuggled = b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"
        for coding in (b"xchunked", b"chunked, identity", b"gzip", b"identity"):
            body = b"%x\r\n" % len(smuggled) + smuggled + b"\r\n0\r\n\r\n"
            answer = raw_exchange(self.server.port,
                                  b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\n"
                                  b"Transfer-Encoding: " + coding + b"\r\n"
                                  b"Authorization: Bearer " + self.tokens["device"].encode() +
                                  b"\r\n\r\n" + smuggled)
            self.assertTrue(answer.startswith("HTTP/1.1 400"), (coding, answer[:200]))
            self.assertIn("RFC 9112", answer)
            self.assertEqual(answer.count("HTTP/1.1 "), 1, (coding, answer))  # nothing smuggled
        answer = raw_exchange(self.server.port,
                              b"POST /api/v1/sessions HTTP/1.1\r\nHost: x\r\n"
                              b"Transfer-Encoding: gzip, chunked\r\n\r\n0\r\n\r\n")
        self.assertTrue(answer.startswith("HTTP/1.1 501"), answer[:200])
        self.assertEqual(self.server.request("GET", "/healthz").status, 200)


if __name__ == "__main__":
    unittest.main()
