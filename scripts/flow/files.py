"""Results written whole or not at all: through a temporary file in the same folder and a
rename, so that a run killed at any point leaves either the old file or the new one, never half
of one (a resumed run trusts what it finds)."""
import json
import os


def write_text(path, text):
    temporary = "%s.partial%d" % (path, os.getpid())
    with open(temporary, "w") as f:
        f.write(text)
    os.replace(temporary, path)


def write_json(path, value):
    write_text(path, json.dumps(value, indent=2) + "\n")
