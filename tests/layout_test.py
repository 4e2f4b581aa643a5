#!/usr/bin/python3
"""The house's rules, checked from the tree itself (no build needed):

1. links: every relative link of the Markdown files (README.md, CONTRIBUTING.md, docs/, experiments/,
   and the rest) points at a file or folder that exists, and a link to a heading of a Markdown file
   (FILE.md#heading) at a heading that file has (GitHub's anchors);
2. folders: the core folders include each other exactly as CONTRIBUTING.md's list says (every
   edge listed is in the code, every edge in the code is listed), with no cycle; plugins and the
   SDK include nothing of the core;
3. unit tests mirror the source tree: tests/unit/core/M/F_test.cpp tests core/M/F.{h,cpp},
   tests/unit/plugins/K/P/F_test.cpp plugins/K/P/F.{h,cpp}, tests/unit/sdk/H_test.cpp
   sdk/include/densereward/H.h (tests/unit/support/ holds what they share).

Usage: layout_test.py SOURCE_DIR"""
import glob
import os
import re
import subprocess
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
failures = []


def fail(message):
    failures.append(message)


def tracked(pattern, root=None):
    """Files of the work tree (tracked or new, not ignored) matching a glob, relative to the root."""
    root = root or ROOT
    if not os.path.isdir(os.path.join(root, ".git")):
        return sorted(os.path.relpath(f, root) for f in glob.glob(os.path.join(root, "**", pattern), recursive=True))
    out = subprocess.run(["git", "-C", root, "ls-files", "--cached", "--others", "--exclude-standard", pattern],
                         capture_output=True, text=True, check=True).stdout.split("\n")
    return sorted(f for f in out if f and os.path.exists(os.path.join(root, f)))


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"`|\*\*|\*|_(?=\w)|(?<=\w)_", "", heading.strip().lower())
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    seen, out = {}, set()
    in_code = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            in_code = not in_code
        if in_code or not line.startswith("#"):
            continue
        base = slug(line.lstrip("#"))
        n = seen.get(base, 0)
        out.add(base if n == 0 else f"{base}-{n}")
        seen[base] = n + 1
    return out


def check_links(root=None):
    root = root or ROOT
    link = re.compile(r"\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
    for md in tracked("*.md", root):
        if md.startswith(("build", "tests/fuzz/corpus")):
            continue
        path = os.path.join(root, md)
        in_code = False
        for number, line in enumerate(open(path, encoding="utf-8"), 1):
            if line.startswith("```"):
                in_code = not in_code
            if in_code:
                continue
            for target in link.findall(re.sub(r"`[^`]*`", "", line)):
                if re.match(r"^[a-z]+:", target):  # http:, https:, mailto:
                    continue
                file, _, anchor = target.partition("#")
                resolved = os.path.normpath(os.path.join(os.path.dirname(path), file)) if file else path
                if not os.path.exists(resolved):
                    fail(f"{md}:{number}: the link '{target}' points at nothing ({os.path.relpath(resolved, root)})")
                elif anchor and resolved.endswith(".md") and anchor not in anchors(resolved):
                    fail(f"{md}:{number}: the link '{target}' names a heading {os.path.relpath(resolved, root)} has not")


def listed_folder_edges():
    """CONTRIBUTING.md's list: lines "- `A/` -> `B/`, `C/`" (or "-> nothing of the core")."""
    edges, folders = set(), set()
    for line in open(os.path.join(ROOT, "CONTRIBUTING.md"), encoding="utf-8"):
        m = re.match(r"^- `(\w+)/` -> (.*)$", line.strip())
        if not m:
            continue
        folders.add(m.group(1))
        for dst in re.findall(r"`(\w+)/`", m.group(2)):
            edges.add((m.group(1), dst))
    return folders, edges


def check_folders():
    actual = set()
    for f in tracked("core/*"):
        parts = f.split("/")
        if len(parts) < 3 or not f.endswith((".h", ".cpp")):
            continue
        for dst in re.findall(r'#include "core/(\w+)/', open(os.path.join(ROOT, f), encoding="utf-8", errors="replace").read()):
            if dst != parts[1]:
                actual.add((parts[1], dst))
    folders, listed = listed_folder_edges()
    if not folders:
        fail("CONTRIBUTING.md lists no core folder dependencies (lines '- `A/` -> `B/`, ...')")
    code_folders = {f.split("/")[1] for f in tracked("core/*") if f.count("/") >= 2}
    for missing in sorted(code_folders - folders):
        fail(f"CONTRIBUTING.md's folder list has no line for core/{missing}/")
    for a, b in sorted(actual - listed):
        fail(f"core/{a}/ includes core/{b}/, which CONTRIBUTING.md's folder list does not say")
    for a, b in sorted(listed - actual):
        fail(f"CONTRIBUTING.md says core/{a}/ includes core/{b}/, which the code does not")
    # One way: no cycle among the folders.
    graph = {}
    for a, b in actual:
        graph.setdefault(a, set()).add(b)
    state = {}

    def visit(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                fail("core folders include each other in a circle: " + " -> ".join(path + [nxt]))
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    for f in tracked("plugins/*") + tracked("sdk/*"):
        if f.endswith((".h", ".cpp")) and '#include "core/' in open(os.path.join(ROOT, f), encoding="utf-8", errors="replace").read():
            fail(f"{f} includes the core: plugins and the SDK depend on sdk/ only")


def check_unit_mirror():
    for test in tracked("tests/unit/*"):
        if not test.endswith("_test.cpp"):
            continue
        rel = test[len("tests/unit/"):]
        if rel.startswith("support/"):
            continue
        stem = rel[: -len("_test.cpp")]
        if rel.startswith("sdk/"):
            candidates = [os.path.join("sdk/include/densereward", os.path.basename(stem) + ".h")]
        elif rel.startswith(("core/", "plugins/")):
            candidates = [stem + ".h", stem + ".cpp"]
        else:
            candidates = []
        if not any(os.path.exists(os.path.join(ROOT, c)) for c in candidates):
            fail(f"{test} mirrors no source file (looked for {', '.join(candidates) or 'core/, plugins/ or sdk/'})")


def check_the_link_check():
    """The link check on a tree made for it: a link to a missing file and one to a missing heading
    are the two failures it must report, and a good link none."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        os.makedirs(os.path.join(tmp, "docs"))
        with open(os.path.join(tmp, "docs", "a.md"), "w") as f:
            f.write("# A page\n\n## The `x` part, too\n\n[ok](b.md#b) [ok](#the-x-part-too) [gone](c.md) [gone](b.md#nowhere)\n")
        with open(os.path.join(tmp, "docs", "b.md"), "w") as f:
            f.write("# B\n")
        before = len(failures)
        check_links(tmp)
        found = failures[before:]
        del failures[before:]
        if len(found) != 2 or "c.md" not in found[0] or "nowhere" not in found[1]:
            fail("the link check itself: expected a missing file and a missing heading, got " + repr(found))


check_the_link_check()
check_links()
check_folders()
check_unit_mirror()
for f in failures:
    print("FAIL:", f)
if failures:
    sys.exit(1)
print("layout: links, folder dependencies and the unit tests' mirror as CONTRIBUTING.md says")
