#!/usr/bin/env python3
"""Checks the structure of the code: the floors of common/ and what each
library links.

1. Floors. common/ is built in floors, from the ground up (FLOORS below;
   common/CMakeLists.txt says what each holds). A file on a floor may
   include files of its own floor and of floors below it, never above.
2. No cycle. The include graph of the project's own files (common/, actor/,
   learner/, replay/, spy/) has no cycle: no file reaches itself through its
   includes, a .cc and its header counted as one unit.
3. Links match includes. Every library target of those folders links
   exactly the libraries whose headers its files include: each airdrop
   library it includes from, and Eigen, spdlog, protobuf and Fast DDS when
   it includes their headers; nothing it does not include (Threads and the
   flag targets excepted).

Prints every problem as "path: what" and exits 1 if there is any, else
prints a one-line summary and exits 0.
Usage: deploy/check_layers.py [--root DIR]
"""
import argparse
import os
import re
import sys

FLOORS = ["base", "proto", "nn", "sim", "policy", "config", "rl", "runtime", "dds"]
FOLDERS = ["common", "actor", "learner", "replay", "spy"]
SOURCE_EXT = (".h", ".cc")
# Link items that carry flags or the standard library, not headers.
IGNORED_LINKS = {"Threads::Threads", "airdrop_options", "airdrop_arch", "airdrop_warnings",
                 "airdrop_sanitizers", "PUBLIC", "PRIVATE", "INTERFACE"}
# Third-party headers and the link item that provides them (any of them).
EXTERNAL = [
    (re.compile(r"^<Eigen/"), "Eigen3::Eigen", {"Eigen3::Eigen"}),
    (re.compile(r"^<spdlog/"), "spdlog::spdlog", {"spdlog::spdlog"}),
    (re.compile(r"^<google/protobuf/"), "protobuf", {"protobuf::libprotobuf", "airdrop_proto"}),
    (re.compile(r"^<(fastdds|fastrtps)/"), "fastrtps", {"fastrtps"}),
    (re.compile(r"^<fastcdr/"), "fastcdr", {"fastcdr"}),
]
INCLUDE = re.compile(r'^\s*#\s*include\s+([<"][^>"]+[>"])', re.M)


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def cmake_commands(path, name):
    """Yields the argument lists of every `name(...)` call in a CMake file."""
    text = re.sub(r"#[^\n]*", "", open(path, encoding="utf-8").read())
    for m in re.finditer(r"\b" + name + r"\s*\(([^)]*)\)", text):
        yield m.group(1).split()


class Tree:
    def __init__(self, root):
        self.root = root
        self.files = []
        for folder in FOLDERS:
            for base, _, names in os.walk(os.path.join(root, folder)):
                for n in sorted(names):
                    if n.endswith(SOURCE_EXT):
                        self.files.append(os.path.relpath(os.path.join(base, n), root))
        self.includes = {}
        for f in self.files:
            text = strip_comments(open(os.path.join(root, f), encoding="utf-8").read())
            self.includes[f] = [m.group(1) for m in INCLUDE.finditer(text)]

    def own(self, include):
        """The project file an include names, or None."""
        if include.startswith('"'):
            path = include.strip('"')
            if path in self.includes:
                return path
        return None


def floor_of(path):
    parts = path.split("/")
    if parts[0] == "common" and len(parts) > 2 and parts[1] in FLOORS:
        return parts[1]
    return None


def check_floors(tree, problems):
    for f in tree.files:
        own_floor = floor_of(f)
        if f.startswith("common/") and own_floor is None:
            problems.append(f"{f}: in common/ but on no floor (floors: {', '.join(FLOORS)})")
            continue
        for inc in tree.includes[f]:
            target = inc.strip('"<>')
            if inc.startswith('"') and target.startswith("common/proto/"):
                target_floor = "proto"
            else:
                target_floor = floor_of(target) if inc.startswith('"') else None
            if inc.startswith('"') and target.startswith(("actor/", "learner/", "replay/", "spy/")):
                if own_floor is not None:
                    problems.append(f"{f}: includes {target}, a program's folder, from common/")
                continue
            if own_floor is None or target_floor is None:
                continue
            if FLOORS.index(target_floor) > FLOORS.index(own_floor):
                problems.append(f"{f}: includes {target}, which is up on floor '{target_floor}' "
                                f"(this file is on '{own_floor}')")


def unit_of(path):
    return os.path.splitext(path)[0]


def check_cycles(tree, problems):
    graph = {}
    for f in tree.files:
        u = unit_of(f)
        graph.setdefault(u, set())
        for inc in tree.includes[f]:
            t = tree.own(inc)
            if t is not None and unit_of(t) != u:
                graph[u].add(unit_of(t))
    state, stack = {}, []

    def visit(u):
        state[u] = 1
        stack.append(u)
        for v in sorted(graph.get(u, ())):
            if state.get(v) == 1:
                cycle = stack[stack.index(v):] + [v]
                problems.append(f"{u}: include cycle " + " -> ".join(cycle))
            elif v not in state:
                visit(v)
        stack.pop()
        state[u] = 2

    for u in sorted(graph):
        if u not in state:
            visit(u)


def library_targets(tree):
    """name -> (folder, [source paths], set of link items)."""
    targets = {}
    for folder in FOLDERS:
        for base, _, names in os.walk(os.path.join(tree.root, folder)):
            if "CMakeLists.txt" not in names:
                continue
            path = os.path.join(base, "CMakeLists.txt")
            rel = os.path.relpath(base, tree.root)
            for args in cmake_commands(path, "add_library"):
                name, rest = args[0], args[1:]
                kind = rest[0] if rest and rest[0] in ("STATIC", "SHARED", "INTERFACE",
                                                       "OBJECT") else "STATIC"
                if kind == "INTERFACE" and len(rest) <= 1:
                    srcs = []
                else:
                    srcs = [os.path.normpath(os.path.join(rel, s)) for s in rest
                            if s.endswith(SOURCE_EXT) and "$" not in s]
                targets[name] = (rel, srcs, set(), kind)
            for args in cmake_commands(path, "target_link_libraries"):
                if args and args[0] in targets:
                    targets[args[0]][2].update(a for a in args[1:] if a not in IGNORED_LINKS)
    return targets


def check_links(tree, problems):
    targets = library_targets(tree)
    owner = {}
    for name, (folder, srcs, _, kind) in targets.items():
        for s in srcs:
            owner[unit_of(s)] = name
    # Header-only files belong to the folder's library that owns the most
    # sources (the folder's main one).
    folder_main = {}
    for name, (folder, srcs, _, kind) in targets.items():
        if srcs and (folder not in folder_main or
                     len(srcs) > len(targets[folder_main[folder]][1])):
            folder_main[folder] = name

    def owner_of(path):
        u = unit_of(path)
        if u in owner:
            return owner[u]
        return folder_main.get(os.path.dirname(path))

    checked = 0
    for name, (folder, srcs, links, kind) in sorted(targets.items()):
        if not srcs:
            continue
        checked += 1
        files = set()
        for s in srcs:
            files.add(s)
            header = unit_of(s) + ".h"
            if header in tree.includes:
                files.add(header)
        for f in tree.files:  # header-only files of this target
            if f.endswith(".h") and owner_of(f) == name:
                files.add(f)
        needed = {}
        for f in sorted(files):
            if f not in tree.includes:
                problems.append(f"{folder}/CMakeLists.txt: {name} lists {f}, which does not exist")
                continue
            for inc in tree.includes[f]:
                target = inc.strip('"<>')
                lib = None
                if inc.startswith('"') and target.startswith("common/proto/"):
                    lib = ("airdrop_proto", {"airdrop_proto"})
                elif inc.startswith('"') and target.startswith("idl/"):
                    lib = ("airdrop_idl", {"airdrop_idl"})
                elif inc.startswith('"') and target.startswith("fastdds_statistics/"):
                    lib = ("airdrop_fastdds_statistics_types",
                           {"airdrop_fastdds_statistics_types"})
                elif tree.own(inc) is not None:
                    o = owner_of(tree.own(inc))
                    if o is not None and o != name:
                        lib = (o, {o})
                else:
                    for pattern, label, providers in EXTERNAL:
                        if pattern.match(inc):
                            lib = (label, providers)
                if lib is not None:
                    needed.setdefault(lib[0], (lib[1], f, target))
        for label, (providers, f, target) in sorted(needed.items()):
            if not providers & links:
                problems.append(f"{folder}/CMakeLists.txt: {name} does not link {label}, but "
                                f"{f} includes {target}")
        used = set()
        for providers, _, _ in needed.values():
            used |= providers
        for item in sorted(links - used):
            problems.append(f"{folder}/CMakeLists.txt: {name} links {item}, but none of its "
                            f"files includes it")
    return checked


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=os.path.join(os.path.dirname(__file__), ".."))
    args = parser.parse_args()
    tree = Tree(os.path.abspath(args.root))
    problems = []
    check_floors(tree, problems)
    check_cycles(tree, problems)
    libraries = check_links(tree, problems)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} problem(s)", file=sys.stderr)
        return 1
    print(f"check_layers: {len(tree.files)} files, {libraries} libraries: every include goes down "
          f"the floors ({' < '.join(FLOORS)}), no cycle, every library links what it includes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
