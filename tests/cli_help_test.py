#!/usr/bin/python3
"""Every vismap command's --help says what it writes (issue 13, part 5).

The commands are the ones `vismap --help` lists (and, recursively, the sub-commands a command's
own --help lists, e.g. `vocab train`); that list must equal the commands registered in
pipeline/app/cmd_*.cc, so a new command is tested the day it is added. Each help text must hold a
"Writes:" paragraph of at least one line of content.

Usage (ctest): cli_help_test.py PATH/TO/vismap SOURCE_DIR
"""
import glob
import os
import re
import subprocess
import sys
import unittest

VISMAP = None
SOURCE_DIR = None


def help_text(args):
    out = subprocess.run([VISMAP] + args + ["--help"], capture_output=True, text=True, timeout=30)
    if out.returncode != 0:
        raise AssertionError("vismap %s --help: exit %d: %s" % (" ".join(args), out.returncode, out.stderr))
    return out.stdout


def listed_subcommands(text):
    """The names under "Subcommands:" of a CLI11 help text."""
    names = []
    lines = text.splitlines()
    if "Subcommands:" not in lines:
        return names
    for line in lines[lines.index("Subcommands:") + 1:]:
        if not line.strip():
            break
        m = re.match(r"^  (\S+)", line)
        if m:
            names.append(m.group(1))
    return names


def all_commands():
    """(path, help) for every command reachable from `vismap --help`, depth first."""
    found = []
    todo = [[name] for name in listed_subcommands(help_text([]))]
    while todo:
        path = todo.pop(0)
        text = help_text(path)
        found.append((path, text))
        todo.extend(path + [name] for name in listed_subcommands(text))
    return found


def registered_commands():
    """The top-level names registered by pipeline/app/cmd_*.cc."""
    names = set()
    for path in glob.glob(os.path.join(SOURCE_DIR, "pipeline", "app", "cmd_*.cc")):
        with open(path, encoding="utf-8") as f:
            names.update(re.findall(r'CommandRegistrar\s+\w+\s*\(\s*"([^"]+)"', f.read()))
    return names


class HelpSaysWhatItWrites(unittest.TestCase):
    def test_listed_commands_are_the_registered_ones(self):
        listed = set(listed_subcommands(help_text([])))
        registered = registered_commands()
        self.assertGreaterEqual(len(registered), 12, registered)
        self.assertEqual(listed, registered)

    def test_every_command_states_its_outputs(self):
        commands = all_commands()
        self.assertIn(["vocab", "train"], [path for path, _ in commands])
        missing = []
        for path, text in commands:
            m = re.search(r"^Writes: (.*)$", text, re.MULTILINE)
            if not m or len(m.group(1).strip()) < 10:
                missing.append(" ".join(path))
        self.assertEqual(missing, [], "commands whose --help has no 'Writes:' paragraph")

    def test_the_check_sees_a_help_without_it(self):
        # The parser above on a help text without the paragraph: the assertion can fail.
        self.assertIsNone(re.search(r"^Writes: (.*)$", "Usage: vismap x [OPTIONS]\n\nOptions:\n  -h\n", re.MULTILINE))
        self.assertEqual(listed_subcommands("Subcommands:\n  a   does a\n  b   does b\n\n"), ["a", "b"])

    def test_stage_commands_name_their_main_files(self):
        # What a user looks for first, per stage (docs/*.md describe the rest).
        expected = {
            "features": ["RUN/features/", "frames/NNNNNN.bin"],
            "track": ["RUN/keyframes/", "RUN/local_ba/", "trajectory_frames.tum", "map.bin"],
            "loops": ["RUN/loop_candidates/", "loops.json"],
            "ba": ["RUN/full_ba/", "trajectory_frames.tum"],
            "eval": ["metrics.json", "errors.csv"],
            "run": ["run.json", "eval/"],
            "synth": ["dataset.json"],
        }
        for name, words in expected.items():
            text = help_text([name])
            for word in words:
                self.assertIn(word, text, "vismap %s --help" % name)


if __name__ == "__main__":
    VISMAP, SOURCE_DIR = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1], verbosity=2)
