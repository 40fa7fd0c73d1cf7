"""Vector sets (host/support/vector_set.h, docs/pipeline_schema.md): DIR/manifest.json and a
DIR/<stream>.hex per stream, a record a line in hexadecimal words."""
import dataclasses
import json
import os


@dataclasses.dataclass
class Stream:
    fields: list  # [{"name", "width", "frac", "signed"}]
    rows: list    # [[int]]

    @property
    def widths(self):
        return [f["width"] for f in self.fields]


@dataclasses.dataclass
class VectorSet:
    directory: str
    manifest: dict

    @property
    def notes(self):
        return self.manifest.get("notes", {})

    def fields(self, name):
        return self.manifest["streams"][name]["fields"]

    def stream(self, name, limit=None):
        entry = self.manifest["streams"].get(name)
        if entry is None:
            raise ValueError("%s: no stream '%s'" % (self.directory, name))
        rows = []
        with open(os.path.join(self.directory, entry["file"])) as f:
            for line in f:
                if limit is not None and len(rows) >= limit:
                    break
                rows.append([int(w, 16) for w in line.split()])
        if limit is None and len(rows) != entry["records"]:
            raise ValueError("%s: %d records, the manifest says %d" % (entry["file"], len(rows), entry["records"]))
        return Stream(entry["fields"], rows)


def read(directory):
    path = os.path.join(directory, "manifest.json")
    if not os.path.exists(path):
        raise ValueError("%s: no manifest.json (not a complete vector set)" % directory)
    manifest = json.load(open(path))
    if manifest.get("format") != "sss-vectors":
        raise ValueError("%s: not an sss-vectors manifest" % path)
    return VectorSet(directory, manifest)
