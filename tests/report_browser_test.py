#!/usr/bin/python3
"""report.html in a real headless browser (Debian's chromium, scripts/check_page.py over the
DevTools pipe): the report of fixture runs loads from file:// with no console error and every
<img> decoded; and the check fails on a broken page: a missing image, a script that throws,
a console.error.

Usage (ctest): report_browser_test.py SCRIPTS_DIR
Skipped (exit 77) when chromium is absent and VISMAP_REQUIRE_DATA is unset; with
VISMAP_REQUIRE_DATA=1 (CI) a missing chromium is a failure.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import report_fixture as fx

SCRIPTS = None
SKIP = 77


def run(*args):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=240)


def read_text(path):
    with open(path) as f:
        return f.read()


class ReportBrowserTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        root = cls.tmp.name
        a = fx.write_run(os.path.join(root, "runs"), "a", loops=(2, 2, 0), full_ba_points=900)
        b = fx.write_run(os.path.join(root, "runs"), "b")
        runs_json = fx.write_runs_json(os.path.join(root, "runs.json"), "browser", [
            {"id": "with loops", "run_dir": a}, {"id": "plain", "run_dir": b},
            {"id": "failed", "run_dir": os.path.join(root, "runs", "c"), "status": "failed", "error": "boom"}])
        cls.out = os.path.join(root, "report")
        r = run(os.path.join(SCRIPTS, "report.py"), runs_json, "--out", cls.out)
        assert r.returncode == 0, r.stderr
        cls.page = os.path.join(cls.out, "report.html")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def check(self, page, *extra):
        return run(os.path.join(SCRIPTS, "check_page.py"), page, *extra)

    def broken_copy(self, name, edit=None, remove=None):
        """A copy of the report folder with its page edited or one file removed."""
        folder = os.path.join(self.tmp.name, name)
        shutil.copytree(self.out, folder)
        page = os.path.join(folder, "report.html")
        if edit:
            text = edit(read_text(page))
            with open(page, "w") as f:
                f.write(text)
        if remove:
            os.remove(os.path.join(folder, remove))
        return page

    def test_report_loads_clean(self):
        shot = os.path.join(self.tmp.name, "shot.png")
        r = self.check(self.page, "--screenshot", shot)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        n_img = len(re.findall(r"<img ", read_text(self.page)))
        self.assertEqual(n_img, 9)  # 5 figures of the loops run, 4 of the plain one
        self.assertIn(f"loaded, {n_img} images, no console error", r.stdout)
        with open(shot, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def assert_fails(self, page, expected):
        r = self.check(page)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn(expected, r.stdout, r.stderr)

    def test_missing_image_fails(self):
        page = self.broken_copy("no_png", remove=os.path.join("figures", "plain", "timing.png"))
        self.assert_fails(page, "image not loaded: figures/plain/timing.png")

    def test_throwing_script_fails(self):
        script = "<script>document.getElementById('nothing').remove();</script>"
        page = self.broken_copy("throws", edit=lambda t: t.replace("</body>", script + "</body>"))
        self.assert_fails(page, "script exception: TypeError")

    def test_console_error_fails(self):
        script = "<script>console.error('figure', 3, 'is wrong')</script>"
        page = self.broken_copy("console", edit=lambda t: t.replace("</body>", script + "</body>"))
        self.assert_fails(page, "console.error: figure 3 is wrong")

    def test_missing_page_is_an_error(self):
        r = self.check(os.path.join(self.tmp.name, "nothing.html"))
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertRegex(r.stderr, r"^check_page: .*nothing\.html: missing\n$")


if __name__ == "__main__":
    SCRIPTS = os.path.abspath(sys.argv.pop(1))
    if not (shutil.which("chromium") or shutil.which("chromium-browser")):
        if os.environ.get("VISMAP_REQUIRE_DATA") == "1":
            print("chromium missing (VISMAP_REQUIRE_DATA=1): scripts/install_deps.sh installs it", file=sys.stderr)
            sys.exit(1)
        print("SKIPPED: chromium not installed (Debian: apt-get install chromium, or scripts/install_deps.sh)")
        sys.exit(SKIP)
    unittest.main(verbosity=2)
