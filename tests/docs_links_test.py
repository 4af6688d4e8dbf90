#!/usr/bin/python3
"""The README and docs/*.md as a reader follows them: every relative link resolves to a file of
the repository and every #anchor to a heading of the page it names (GitHub's heading slugs); the
README opens with the two commands that work on a fresh machine.

Usage (ctest): docs_links_test.py SOURCE_DIR
"""
import glob
import os
import re
import sys
import unittest

SOURCE_DIR = None
LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)")


def prose_lines(text):
    """The lines outside ``` fences, with `inline code` blanked (links there are not links)."""
    fence = False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fence = not fence
            continue
        if not fence:
            yield re.sub(r"`[^`]*`", "``", line)


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = heading.strip().lower().replace("`", "")
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    seen = {}
    result = set()
    with open(path, encoding="utf-8") as f:
        fence = False
        for line in f.read().splitlines():
            if line.lstrip().startswith("```"):
                fence = not fence
            m = None if fence else re.match(r"^#{1,6} (.*)$", line)
            if m:
                s = slug(m.group(1))
                n = seen.get(s, 0)
                result.add(s if n == 0 else "%s-%d" % (s, n))
                seen[s] = n + 1
    return result


def broken_links(page):
    """(line, target, why) for every link of `page` that does not resolve."""
    broken = []
    base = os.path.dirname(page)
    with open(page, encoding="utf-8") as f:
        text = f.read()
    for number, line in enumerate(prose_lines(text), 1):
        for target in LINK.findall(line):
            if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
                continue
            path, _, anchor = target.partition("#")
            file = os.path.normpath(os.path.join(base, path)) if path else page
            if not os.path.exists(file):
                broken.append((number, target, "no such file"))
            elif anchor and file.endswith(".md") and anchor not in anchors(file):
                broken.append((number, target, "no such heading"))
    return broken


def pages():
    return [os.path.join(SOURCE_DIR, "README.md")] + sorted(glob.glob(os.path.join(SOURCE_DIR, "docs", "*.md")))


class DocsLinks(unittest.TestCase):
    def test_every_relative_link_resolves(self):
        report = []
        for page in pages():
            for number, target, why in broken_links(page):
                report.append("%s: link %s: %s" % (os.path.relpath(page, SOURCE_DIR), target, why))
        self.assertEqual(report, [])

    def test_readme_links_every_docs_page(self):
        with open(os.path.join(SOURCE_DIR, "README.md"), encoding="utf-8") as f:
            readme = f.read()
        for page in glob.glob(os.path.join(SOURCE_DIR, "docs", "*.md")):
            self.assertIn("](docs/%s)" % os.path.basename(page), readme)

    def test_readme_opens_with_the_two_commands(self):
        with open(os.path.join(SOURCE_DIR, "README.md"), encoding="utf-8") as f:
            first_block = f.read().split("```")[1]
        commands = [line.split("#")[0].strip() for line in first_block.strip().splitlines()]
        self.assertEqual(commands, ["make demo", "make test"])

    def test_the_checker_sees_broken_links(self):
        import tempfile

        with tempfile.TemporaryDirectory() as root:
            with open(os.path.join(root, "a.md"), "w", encoding="utf-8") as f:
                f.write("# The `eval` page: Table 6.1 (peers)\n\n## Speed\n## Speed\n")
            page = os.path.join(root, "b.md")
            with open(page, "w", encoding="utf-8") as f:
                f.write("[ok](a.md#the-eval-page-table-61-peers) [ok](a.md#speed-1) [x](a.md#nope)\n"
                        "[y](missing.md) `[code](ignored.md)` [web](https://example.org/x)\n"
                        "```\n[fenced](ignored.md)\n```\n")
            self.assertEqual([(t, why) for _, t, why in broken_links(page)],
                             [("a.md#nope", "no such heading"), ("missing.md", "no such file")])


if __name__ == "__main__":
    SOURCE_DIR = sys.argv[1]
    unittest.main(argv=sys.argv[:1], verbosity=2)
