"""`traverse token create | list | revoke` on a real data directory, and what a running server
makes of a revoked token."""
import os
import re
import shutil
import subprocess
import tempfile
import unittest

from harness import BIN, ServerTest, gpkg_only, run


class TokenCommand(ServerTest):
    def token(self, *args):
        return run("token", *args, *self.store_args(), check=False)

    def listed(self):
        p = self.token("list")
        self.assertEqual(p.returncode, 0, p.stderr)
        header, *rows = p.stdout.splitlines()
        self.assertEqual(header.split(), ["ID", "NAME", "ROLE", "CREATED", "STATE"])
        return {r.split()[1]: (r.split()[0], r.split()[2], r.split()[-1]) for r in rows}

    def test_list_and_revoke_by_name_and_by_id(self):
        self.assertEqual({n: (role, state) for n, (_, role, state) in self.listed().items()},
                         {"device-1": ("device", "active"), "reader-1": ("reader", "active"),
                          "admin-1": ("admin", "active")})
        listing = "/api/v1/sessions"
        self.assertEqual(self.server.request("GET", listing, token=self.tokens["reader"]).status, 200)

        p = self.token("revoke", "reader-1")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(self.listed()["reader-1"][2], "revoked")
        # The running server refuses it from now on, and still takes the others.
        self.assertEqual(self.server.request("GET", listing, token=self.tokens["reader"]).status, 401)
        self.assertEqual(self.server.request("GET", listing, token=self.tokens["admin"]).status, 200)

        # A revoked token's name is not given again, so a name in the log means one token.
        p = self.token("create", "--name", "reader-1", "--role", "reader")
        self.assertEqual(p.returncode, 2, p.stdout)
        self.assertIn("a token named 'reader-1' was revoked", p.stderr)
        p = self.token("create", "--name", "reader-2", "--role", "reader")
        self.assertEqual(p.returncode, 0, p.stderr)
        fresh = p.stdout.strip().splitlines()[-1]
        self.assertRegex(p.stdout, r"created reader token 'reader-2' \(id \S+\)")
        self.assertEqual(self.server.request("GET", listing, token=fresh).status, 200)
        device_id = self.listed()["device-1"][0]
        p = self.token("revoke", device_id)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertEqual(self.listed()["device-1"][2], "revoked")
        self.assertEqual(self.upload(b"{}").status, 401)
        self.assertEqual(self.server.request("GET", listing, token=fresh).status, 200)

    def test_mistakes_are_named(self):
        cases = [
            (("create", "--role", "reader"), "--name NAME is required"),
            (("create", "--name", "x", "--role", "boss"), "expected device, reader or admin, found 'boss'"),
            (("create", "--name", "admin-1", "--role", "admin"), "a token named 'admin-1' exists (id "),
            (("revoke",), "expected the token's ID or NAME"),
            (("revoke", "nobody"), "no active token with id or name 'nobody'"),
            (("rename",), "expected create, list or revoke"),
            (("list", "--colour"), "unknown option --colour"),
            (("list", "a", "b"), "unexpected argument 'b'"),
        ]
        for args, expected in cases:
            p = self.token(*args)
            self.assertEqual(p.returncode, 2, (args, p.stdout, p.stderr))
            self.assertIn(expected, p.stderr, args)
        # Nothing above changed the tokens.
        self.assertEqual(len(self.listed()), 3)

    @gpkg_only("a data directory without a GeoPackage")
    def test_a_mistyped_data_directory_is_named(self):
        # Listing in a mistyped directory says so, and does not make a store there.
        missing = os.path.join(self.tmp, "typo")
        p = run("token", "list", "--data", missing, check=False)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("no Traverse data directory", p.stderr)
        self.assertFalse(os.path.exists(missing))


class TokenHelp(unittest.TestCase):
    def test_help(self):
        p = run("token", "--help")
        for word in ("create", "list", "revoke", "--role", "--data"):
            self.assertIn(word, p.stdout)

    @gpkg_only("the GeoPackage a data directory from the environment gets")
    def test_data_dir_from_the_environment(self):
        tmp = tempfile.mkdtemp(prefix="traverse-test-")
        try:
            env = dict(os.environ, TRAVERSE_DATA_DIR=os.path.join(tmp, "d"))
            p = subprocess.run([BIN, "token", "create", "--name", "n", "--role", "device"],
                               capture_output=True, text=True, env=env)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertTrue(os.path.exists(os.path.join(tmp, "d", "traverse.gpkg")))
            self.assertTrue(re.search(r"created device token 'n'", p.stdout), p.stdout)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    unittest.main()
