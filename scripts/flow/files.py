"""Results written whole or not at all, and folders checked before they are reused.

A file is written through a temporary in the same folder ("name.partial<pid>.ext", the host's
partial_path in host/support/files.h) and a rename, so that a run killed at any point leaves
either the old file or the new one, never half of one. A folder that is reused as a cache entry
(a render, a synthesised design) carries SHA256SUMS, the `sha256sum` format that
host/support/content_manifest.h writes and checks too, written after every file it lists; a
reader trusts the folder only when every digest matches, and builds it again otherwise."""
import hashlib
import json
import os
import re
import shutil

MANIFEST = "SHA256SUMS"


def partial_path(path):
    stem, extension = os.path.splitext(path)
    return "%s.partial%d%s" % (stem, os.getpid(), extension)


def write_text(path, text):
    temporary = partial_path(path)
    with open(temporary, "w") as f:
        f.write(text)
    os.replace(temporary, path)


def write_json(path, value):
    write_text(path, json.dumps(value, indent=2) + "\n")


def sha256_of(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def write_manifest(directory, names):
    """DIR/SHA256SUMS over the files `names` (relative to DIR); written last."""
    write_text(os.path.join(directory, MANIFEST), "".join("%s  %s\n" % (sha256_of(os.path.join(directory, n)), n) for n in names))


def manifest_problem(directory):
    """Why DIR cannot be trusted ("no SHA256SUMS", "sss.exr: missing", ...), or None."""
    try:
        lines = open(os.path.join(directory, MANIFEST)).read().splitlines()
    except OSError:
        return "no " + MANIFEST
    if not lines:
        return MANIFEST + ": lists no file"
    for line in lines:
        if len(line) < 67 or line[64:66] != "  ":
            return MANIFEST + ": a malformed line"
        digest, name = line[:64], line[66:]
        try:
            if sha256_of(os.path.join(directory, name)) != digest:
                return "%s: its content differs from %s" % (name, MANIFEST)
        except OSError:
            return name + ": missing"
    return None


PARTIAL = re.compile(r"\.partial(\d{1,9})(\.|$)")


def remove_abandoned_partials(directory, below=True):
    """Removes, in DIR and (unless `below` is False) below, the temporaries (files and folders)
    of writers that no longer run: a partial_path name whose process id is gone."""
    for root, folders, names in os.walk(directory):
        for name in list(folders) + names:
            match = PARTIAL.search(name)
            if not match:
                continue
            try:
                os.kill(int(match.group(1)), 0)
                continue  # its writer still runs
            except ProcessLookupError:
                pass
            except PermissionError:
                continue
            path = os.path.join(root, name)
            if name in folders:
                folders.remove(name)  # not walked into
                shutil.rmtree(path, ignore_errors=True)
            else:
                os.remove(path)
        if not below:
            break
