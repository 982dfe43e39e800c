#!/usr/bin/env python3
"""deploy/check_layers.py finds what it is meant to find: an include up a
floor, an include cycle, a library that includes what it does not link, and
one that links what it does not include; and passes a tree without them."""
import os
import subprocess
import sys
import tempfile
import unittest

CHECK = os.path.join(os.path.dirname(__file__), "..", "..", "deploy", "check_layers.py")


def write(root, path, text):
    full = os.path.join(root, path)
    os.makedirs(os.path.dirname(full), exist_ok=True)
    with open(full, "w", encoding="utf-8") as f:
        f.write(text)


def good_tree(root):
    write(root, "common/base/CMakeLists.txt",
          "add_library(airdrop_base STATIC status.cc)\n"
          "target_link_libraries(airdrop_base PUBLIC Threads::Threads)\n")
    write(root, "common/base/status.h", "#pragma once\n#include <string>\n")
    write(root, "common/base/status.cc", '#include "common/base/status.h"\n')
    write(root, "common/sim/CMakeLists.txt",
          "add_library(airdrop_sim STATIC env.cc)\n"
          "target_link_libraries(airdrop_sim PUBLIC airdrop_base PRIVATE airdrop_options)\n")
    write(root, "common/sim/env.h", '#pragma once\n#include "common/base/status.h"\n')
    write(root, "common/sim/env.cc", '#include "common/sim/env.h"\n')


def run(root):
    return subprocess.run([sys.executable, CHECK, "--root", root], capture_output=True, text=True)


class CheckLayersTest(unittest.TestCase):
    def test_passes_a_tree_that_follows_the_rules(self):
        with tempfile.TemporaryDirectory() as root:
            good_tree(root)
            r = run(root)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_finds_an_include_up_a_floor(self):
        with tempfile.TemporaryDirectory() as root:
            good_tree(root)
            write(root, "common/base/status.cc",
                  '#include "common/base/status.h"\n#include "common/sim/env.h"\n')
            r = run(root)
            self.assertEqual(r.returncode, 1)
            self.assertIn("common/base/status.cc: includes common/sim/env.h, which is up on floor "
                          "'sim'", r.stdout)

    def test_finds_an_include_cycle(self):
        with tempfile.TemporaryDirectory() as root:
            good_tree(root)
            write(root, "common/sim/task.h", '#pragma once\n#include "common/sim/env.h"\n')
            write(root, "common/sim/env.h", '#pragma once\n#include "common/sim/task.h"\n')
            r = run(root)
            self.assertEqual(r.returncode, 1)
            self.assertIn("include cycle", r.stdout)

    def test_finds_a_library_that_does_not_link_what_it_includes(self):
        with tempfile.TemporaryDirectory() as root:
            good_tree(root)
            write(root, "common/sim/env.cc", '#include "common/sim/env.h"\n#include <Eigen/Core>\n')
            r = run(root)
            self.assertEqual(r.returncode, 1)
            self.assertIn("airdrop_sim does not link Eigen3::Eigen", r.stdout)

    def test_finds_a_library_that_links_what_it_does_not_include(self):
        with tempfile.TemporaryDirectory() as root:
            good_tree(root)
            write(root, "common/sim/CMakeLists.txt",
                  "add_library(airdrop_sim STATIC env.cc)\n"
                  "target_link_libraries(airdrop_sim PUBLIC airdrop_base spdlog::spdlog)\n")
            r = run(root)
            self.assertEqual(r.returncode, 1)
            self.assertIn("airdrop_sim links spdlog::spdlog, but none of its files includes it",
                          r.stdout)

    def test_finds_a_file_in_common_on_no_floor(self):
        with tempfile.TemporaryDirectory() as root:
            good_tree(root)
            write(root, "common/loose.h", "#pragma once\n")
            r = run(root)
            self.assertEqual(r.returncode, 1)
            self.assertIn("common/loose.h: in common/ but on no floor", r.stdout)


if __name__ == "__main__":
    unittest.main()
