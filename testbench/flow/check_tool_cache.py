#!/usr/bin/env python3
"""The cache of tool runs (scripts/flow/tool_cache.py), with a stand-in tool that counts its runs:
the same inputs run the tool once and give the same result and files; a changed input (also a
project header a C++ input includes), changed settings or a changed tool version run it again; a
damaged entry is reported, removed and built again; SSS_TOOL_CACHE=off always runs the tool; a
run that fails records nothing; a killed writer's temporary is removed by the next run; over its
size the entries used least recently are removed.

Usage: check_tool_cache.py WORKDIR"""
import contextlib
import io
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from flow import files, tool_cache  # noqa: E402

work = os.path.abspath(sys.argv[1])
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.environ["SSS_TOOL_CACHE"] = os.path.join(work, "cache")
tool = os.path.join(work, "tool.sh")
open(tool, "w").write("#!/bin/sh\necho 'tool 1.0'\n")
os.chmod(tool, 0o755)

source, header = os.path.join(work, "bench.cpp"), os.path.join(work, "bench_ports.h")
open(source, "w").write('#include "bench_ports.h"\nint main() { return 0; }\n')
open(header, "w").write("// ports\n")
output = os.path.join(work, "out", "binary")
runs = []


def produce():
    runs.append(1)
    os.makedirs(os.path.dirname(output), exist_ok=True)
    open(output, "w").write("built from %s\n" % open(source).read())
    os.chmod(output, 0o755)
    return {"runs": len(runs)}


def build(settings="-O2 " + source):
    tool_cache.tool_version.cache_clear()
    return tool_cache.run("stand_in", [(tool,)], settings, [source], [output], produce)


def check(condition, message):
    if not condition:
        print("check_tool_cache: FAILED: " + message)
        sys.exit(1)


first = build()
expected = open(output).read()
os.remove(output)
check(build() == first and len(runs) == 1, "the same inputs ran the tool again: %d runs" % len(runs))
check(open(output).read() == expected and os.access(output, os.X_OK), "the cached file is not the tool's, or lost its mode")

# The key follows content, not paths: the same bytes under another name hit.
moved = os.path.join(work, "moved")
os.makedirs(moved)
for name in ("bench.cpp", "bench_ports.h"):
    shutil.copy(os.path.join(work, name), moved)
tool_cache.run("stand_in", [(tool,)], "-O2 " + os.path.join(moved, "bench.cpp"), [os.path.join(moved, "bench.cpp")], [output], produce)
check(len(runs) == 1, "the same content under another path ran the tool")

for what, change in (("the input", lambda: open(source, "a").write("// changed\n")),
                     ("an included header", lambda: open(header, "a").write("// changed\n")),
                     ("the tool's version", lambda: open(tool, "w").write("#!/bin/sh\necho 'tool 1.1'\n"))):
    before = len(runs)
    change()
    build()
    check(len(runs) == before + 1, "a change of %s did not run the tool again" % what)
before = len(runs)
build("-O3 " + source)
check(len(runs) == before + 1, "changed settings did not run the tool again")

# A damaged entry: reported, removed, built again, and then trusted.
entry = tool_cache.key("stand_in", [(tool,)], "-O3 " + source, [source])
path = os.path.join(os.environ["SSS_TOOL_CACHE"], entry, "0")
open(path, "a").write("damage\n")
said = io.StringIO()
with contextlib.redirect_stdout(said):
    found = tool_cache.lookup(os.path.dirname(path), [output])
check("cannot be trusted" in said.getvalue() and found == (False, None), "a damaged entry was not refused: " + said.getvalue())
check(not os.path.exists(os.path.dirname(path)), "the damaged entry was left in the cache")
before = len(runs)
build("-O3 " + source)
build("-O3 " + source)
check(len(runs) == before + 1 and files.manifest_problem(os.path.dirname(path)) is None, "the entry was not built again once")

# A failing run records nothing; switched off, the tool always runs.
def failing():
    raise RuntimeError("the tool failed")


try:
    tool_cache.run("stand_in", [(tool,)], "-O1", [source], [output], failing)
    check(False, "the failure did not reach the caller")
except RuntimeError:
    pass
check(not os.path.exists(os.path.join(os.environ["SSS_TOOL_CACHE"], tool_cache.key("stand_in", [(tool,)], "-O1", [source]))),
      "a failed run left an entry")
os.environ["SSS_TOOL_CACHE"] = "off"
before = len(runs)
build()
build()
check(len(runs) == before + 2, "SSS_TOOL_CACHE=off did not run the tool every time")

# A writer killed mid-entry leaves a partial folder named by its process id: the next run removes it.
os.environ["SSS_TOOL_CACHE"] = os.path.join(work, "cache")
dead = subprocess.Popen(["true"])
dead.wait()
abandoned = os.path.join(os.environ["SSS_TOOL_CACHE"], "0" * 64 + ".partial%d" % dead.pid)
os.makedirs(abandoned)
build("-O0 " + source)
check(not os.path.exists(abandoned), "a killed writer's temporary was left in the cache")
check(json.load(open(os.path.join(os.environ["SSS_TOOL_CACHE"], entry, tool_cache.RESULT)))["outputs"] == ["binary"],
      "the entry does not name its file")
# Over its size, the entries used least recently go: room for two, A and B recorded, A used, C
# recorded: B goes. A bad size is refused, naming the setting, before the tool runs.
os.environ["SSS_TOOL_CACHE"] = os.path.join(work, "bounded")
names = {}
for what in ("A", "B"):
    build("-O2 %s %s" % (what, source))
    names[what] = tool_cache.key("stand_in", [(tool,)], "-O2 %s %s" % (what, source), [source])
entry_bytes = sum(f.stat().st_size for f in os.scandir(os.path.join(os.environ["SSS_TOOL_CACHE"], names["A"])))
os.environ["SSS_TOOL_CACHE_MAX_MB"] = str(2.5 * entry_bytes / 1e6)
before = len(runs)
build("-O2 A " + source)
build("-O2 C " + source)
names["C"] = tool_cache.key("stand_in", [(tool,)], "-O2 C " + source, [source])
kept = sorted(what for what, name in names.items() if os.path.isdir(os.path.join(os.environ["SSS_TOOL_CACHE"], name)))
check(len(runs) == before + 1 and kept == ["A", "C"], "over its size the cache kept %s, not A and C" % kept)
os.environ["SSS_TOOL_CACHE_MAX_MB"] = "lots"
try:
    tool_cache.run("stand_in", [(tool,)], "-O2 D", [source], [output], produce)
    check(False, "SSS_TOOL_CACHE_MAX_MB=lots was accepted")
except ValueError as error:
    check("SSS_TOOL_CACHE_MAX_MB" in str(error) and len(runs) == before + 1, "the refusal of a bad size: %s" % error)
print("check_tool_cache: all checks passed (%d tool runs)" % len(runs))
