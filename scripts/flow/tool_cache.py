"""A cache of the flow's slow, deterministic tool runs, by the content of what they read: a
Verilator bench's binary, a Yosys resource count, a unit's ECP5 synthesis, place and route. The
same inputs give the same outputs, so a run whose key is in the cache copies the outputs it
recorded instead of running the tool again (as ccache does for a compiler). Across the flows of
one test suite the same units are built many times: this is what keeps the suite within CI's time.

The key is the SHA-256 of: the kind of run; the versions of the tools it calls; its settings
(flags, script, seed) with every input file named by its digest rather than its path; the bytes
of every input file, with the project headers a C++ input includes (followed from its quoted
#includes); and the source of this flow package (scripts/flow/*.py), so that a change to the
harness or to a netlist pass cannot reuse an entry built before it.

An entry is a folder written whole or not at all (built under a partial_path name, renamed into
place, its SHA256SUMS written last as files.py's folders are); a reader that finds the digests
wrong says so, removes the entry and runs the tool. Where: $SSS_TOOL_CACHE, else
~/.cache/sss/tool_runs; SSS_TOOL_CACHE=off runs every tool. Deleting the folder is always safe.
Its size is bounded: past $SSS_TOOL_CACHE_MAX_MB (default 2048) the entries used least recently
are removed after a new one is recorded."""
import functools
import glob
import hashlib
import json
import os
import re
import shutil
import subprocess

from . import files

RESULT = "result.json"


def directory():
    """The cache's folder, or None when it is switched off."""
    setting = os.environ.get("SSS_TOOL_CACHE", "")
    if setting == "off":
        return None
    return setting or os.path.join(os.path.expanduser("~"), ".cache", "sss", "tool_runs")


@functools.lru_cache(maxsize=None)
def tool_version(command):
    """What `command` (a tuple: the program and its version flag) prints of its version."""
    run = subprocess.run(list(command), capture_output=True, text=True)
    return (run.stdout + run.stderr).strip()


@functools.lru_cache(maxsize=None)
def flow_source_digest():
    digest = hashlib.sha256()
    for path in sorted(glob.glob(os.path.join(os.path.dirname(os.path.abspath(__file__)), "*.py"))):
        digest.update(open(path, "rb").read())
    return digest.hexdigest()


INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def with_project_includes(paths, include_dirs):
    """`paths` and the project files they include (quoted #includes found next to the includer
    or in `include_dirs`, as the compiler looks for them), each once, in a fixed order."""
    seen, order, pending = set(), [], [os.path.abspath(p) for p in paths]
    while pending:
        path = pending.pop(0)
        if path in seen:
            continue
        seen.add(path)
        order.append(path)
        if not path.endswith((".cpp", ".h", ".hpp", ".cc")):
            continue
        for name in INCLUDE.findall(open(path, errors="replace").read()):
            for folder in [os.path.dirname(path)] + list(include_dirs):
                candidate = os.path.join(folder, name)
                if os.path.isfile(candidate):
                    pending.append(os.path.abspath(candidate))
                    break
    return order


def key(kind, tools, settings, inputs, include_dirs=()):
    """The entry's name: see the module's comment. `settings` is JSON text or a JSON-able value;
    the input paths in it are replaced by their digests."""
    digests = {path: files.sha256_of(path) for path in with_project_includes(inputs, include_dirs)}
    text = json.dumps(settings, sort_keys=True) if not isinstance(settings, str) else settings
    for path in sorted(inputs, key=len, reverse=True):  # a path that is another's prefix last
        text = text.replace(os.path.abspath(path), digests[os.path.abspath(path)]).replace(path, digests[os.path.abspath(path)])
    parts = [kind, [tool_version(tuple(t)) for t in tools], text, flow_source_digest(), list(digests.values())]
    return hashlib.sha256(json.dumps(parts).encode()).hexdigest()


def copy_whole(source, target):
    """`source` to `target` through a temporary and a rename (mode bits kept: a binary stays one)."""
    os.makedirs(os.path.dirname(os.path.abspath(target)), exist_ok=True)
    temporary = files.partial_path(target)
    shutil.copy2(source, temporary)
    os.replace(temporary, target)


def lookup(entry, outputs):
    """(True, the recorded result of `entry`), its files copied to `outputs`; (False, None) when
    there is no entry, or when it cannot be trusted (then it is removed)."""
    if not os.path.isdir(entry):
        return False, None
    problem = files.manifest_problem(entry)
    if problem:
        print("tool cache: %s cannot be trusted (%s); running the tool again" % (entry, problem), flush=True)
        shutil.rmtree(entry, ignore_errors=True)
        return False, None
    try:
        for index, path in enumerate(outputs):
            copy_whole(os.path.join(entry, str(index)), path)
        os.utime(entry)  # used now: the last to go when the cache is over its size
        return True, json.load(open(os.path.join(entry, RESULT)))["result"]
    except OSError:  # removed meanwhile by another run's prune(): a miss
        return False, None


ENTRY_NAME = re.compile(r"[0-9a-f]{64}")


def size_limit_bytes():
    setting = os.environ.get("SSS_TOOL_CACHE_MAX_MB", "2048")
    try:
        megabytes = float(setting)
    except ValueError:
        raise ValueError("SSS_TOOL_CACHE_MAX_MB=%r: expected a number of megabytes" % setting) from None
    if megabytes < 0:
        raise ValueError("SSS_TOOL_CACHE_MAX_MB=%r: expected a number of megabytes, at least 0" % setting)
    return megabytes * 1e6


def prune(root, keep):
    """Removes the entries used least recently until the cache is within its size, never `keep`
    (the entry just recorded)."""
    limit = size_limit_bytes()
    entries = []
    for name in os.listdir(root):
        path = os.path.join(root, name)
        if ENTRY_NAME.fullmatch(name) and os.path.isdir(path):
            try:
                entries.append((os.stat(path).st_mtime, path, sum(f.stat().st_size for f in os.scandir(path))))
            except OSError:  # removed meanwhile by another run
                continue
    total = sum(size for _, _, size in entries)
    for _, path, size in sorted(entries):
        if total <= limit:
            break
        if path != keep:
            shutil.rmtree(path, ignore_errors=True)
            total -= size


def store(entry, outputs, result):
    """Records `result` and the files `outputs` as `entry`; a second writer of the same entry
    (another flow running the same tool) leaves the first one's."""
    os.makedirs(os.path.dirname(entry), exist_ok=True)
    temporary = files.partial_path(entry)
    shutil.rmtree(temporary, ignore_errors=True)
    os.makedirs(temporary)
    names = []
    for index, path in enumerate(outputs):
        shutil.copy2(path, os.path.join(temporary, str(index)))
        names.append(str(index))
    files.write_json(os.path.join(temporary, RESULT), {"result": result, "outputs": [os.path.basename(p) for p in outputs]})
    files.write_manifest(temporary, names + [RESULT])
    try:
        os.rename(temporary, entry)
    except OSError:  # the other writer's entry is there
        shutil.rmtree(temporary, ignore_errors=True)
    prune(os.path.dirname(entry), entry)


def run(kind, tools, settings, inputs, outputs, produce, include_dirs=()):
    """The result of `produce()`, a run that reads `inputs` (C++ ones with the headers they
    include from `include_dirs`) and writes the files `outputs`, and returns a JSON-able value:
    taken from the cache when its key is there, else run and recorded."""
    root = directory()
    if root is None:
        return produce()
    size_limit_bytes()  # a bad setting refused before the tool runs
    # What writers killed while recording an entry left (the entries are the cache's top level).
    if os.path.isdir(root):
        files.remove_abandoned_partials(root, below=False)
    entry = os.path.join(root, key(kind, tools, settings, inputs, include_dirs))
    found, result = lookup(entry, outputs)
    if found:
        return result
    result = produce()
    store(entry, outputs, result)
    return result
