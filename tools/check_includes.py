#!/usr/bin/env python3
"""Fails when an #include goes against the direction of dependencies (DESIGN.md, CONTRIBUTING.md):

    engine  <-  host  <-  {cli (host/cli), tools}        tests may include anything

  engine/        includes engine/ only: the engine knows nothing about planes, scenes or the CLI
  host/ (but host/cli/)
                 engine/, host/ (not host/cli/), uniplane/ (the public header host/api implements)
  host/cli/      engine/, host/, and from tools/ only the registrations of a tool's commands
                 (tools/**/*_commands.h, e.g. tools/bench/bench_commands.h): the commands live with
                 their tools
  tools/         engine/, host/ (not host/cli/), tools/
  include/       engine/util/error.h and uniplane/ only: the installed headers (cmake/Install.cmake)
  examples/      the installed headers only, as an application sees them
  tests/         anything

Only project headers are checked (paths starting with engine/, host/, tools/, tests/, uniplane/), in
quotes or angle brackets. Prints FILE:LINE, the include and the rule for every violation; exit status 1
if there is one, 0 otherwise.

Usage: check_includes.py [ROOT]      (ROOT: the source tree, default: this script's parent folder)
       check_includes.py --self-test (checks the checker on a small tree of good and bad includes)
"""
import fnmatch
import os
import re
import sys
import tempfile

SCANNED = ("engine", "host", "tools", "tests", "include", "examples")
SUFFIXES = (".h", ".hpp", ".cpp", ".cc", ".inl")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]((?:engine|host|tools|tests|uniplane)/[^">]+)[">]')
INSTALLED = ("engine/util/error.h", "uniplane/*")

# (files it covers, allowed includes as fnmatch patterns, rule text); the first prefix that matches wins.
LAYERS = [
    ("host/cli/", ("engine/*", "host/*", "tools/*_commands.h"),
     "host/cli/ may include engine/, host/ and, from tools/, only a tool's command registration "
     "(tools/**/*_commands.h)"),
    ("host/", ("engine/*", "host/*", "uniplane/*"),
     "host/ may include engine/ and host/ (not host/cli/, tools/ or tests/)"),
    ("tools/", ("engine/*", "host/*", "tools/*"), "tools/ may include engine/, host/ (not host/cli/) and tools/"),
    ("engine/", ("engine/*",), "engine/ may include engine/ only"),
    ("include/", INSTALLED, "include/ may include only the installed headers (engine/util/error.h, uniplane/)"),
    ("examples/", INSTALLED, "examples/ may include only the installed headers (engine/util/error.h, uniplane/)"),
    ("tests/", ("*",), "tests/ may include anything"),
]
# Folders no layer but their own may include, even where the prefix above would allow it.
CLI_ONLY = "host/cli/"


def violation(rel, target):
    """The broken rule's text, or None when `rel` (a path under the root) may include `target`."""
    for prefix, allowed, rule in LAYERS:
        if not rel.startswith(prefix):
            continue
        ok = any(fnmatch.fnmatchcase(target, a) for a in allowed)
        if ok and target.startswith(CLI_ONLY) and prefix not in (CLI_ONLY, "tests/"):
            ok = False
        return None if ok else rule
    return None


def check(root):
    problems = []
    for top in SCANNED:
        base = os.path.join(root, top)
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames.sort()
            for name in sorted(filenames):
                if not name.endswith(SUFFIXES):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root).replace(os.sep, "/")
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        rule = violation(rel, m.group(1))
                        if rule:
                            problems.append(f'{rel}:{number}: #include "{m.group(1)}" goes against the '
                                            f"direction of dependencies: {rule}")
    return problems


def self_test():
    cases = {  # file -> (include, expected to be refused)
        "engine/a.cpp": [("engine/b.h", False), ("host/c.h", True), ("tools/bench/d.h", True),
                         ("uniplane/reconstructor.h", True)],
        "host/io/a.cpp": [("engine/b.h", False), ("host/c.h", False), ("host/cli/commands.h", True),
                          ("tools/bench/d.h", True), ("tests/support/e.h", True)],
        "host/cli/a.cpp": [("host/cli/commands.h", False), ("tools/bench/bench_commands.h", False),
                           ("tools/bench/d.h", True), ("tests/support/e.h", True)],
        "tools/bench/a.cpp": [("host/c.h", False), ("tools/bench/d.h", False), ("host/cli/commands.h", True)],
        "include/uniplane/a.h": [("engine/util/error.h", False), ("engine/vk/context.h", True)],
        "examples/a.cpp": [("uniplane/reconstructor.h", False), ("host/c.h", True)],
        "tests/a_test.cpp": [("host/cli/commands.h", False), ("tools/bench/d.h", False)],
    }
    failures = 0
    with tempfile.TemporaryDirectory() as root:
        for rel, includes in cases.items():
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                for target, _ in includes:
                    f.write(f'#include "{target}"  // comment\n')
        found = set(p.split(": #include")[0] for p in check(root))
        for rel, includes in cases.items():
            for number, (target, refused) in enumerate(includes, 1):
                if (f"{rel}:{number}" in found) != refused:
                    print(f"self-test: {rel} including {target}: expected "
                          f"{'a violation' if refused else 'no violation'}", file=sys.stderr)
                    failures += 1
    print("self-test: " + ("failed" if failures else "passed"))
    return 1 if failures else 0


def main(argv):
    if len(argv) > 1 and argv[1] == "--self-test":
        return self_test()
    root = argv[1] if len(argv) > 1 else os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    problems = check(root)
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        print(f"{len(problems)} include(s) against the direction of dependencies", file=sys.stderr)
        return 1
    print("includes: every dependency flows engine <- host <- {cli, tools}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
