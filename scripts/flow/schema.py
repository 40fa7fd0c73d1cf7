"""The pipeline description exported by the C++ side (DIR/pipeline.json, docs/pipeline_schema.md)
as dataclasses, and the cycle model it carries, evaluated as hls/pipeline/schedule.h walks it."""
import dataclasses
import json

SCHEMA_VERSION = 1


@dataclasses.dataclass(frozen=True)
class Field:
    name: str
    width: int
    frac: int
    signed: bool
    origin: str = ""  # "record.field", "unit.output" or "host"; empty for a unit's outputs

    @property
    def source(self):
        """(record or unit, field) of `origin`."""
        owner, _, field = self.origin.partition(".")
        return owner, field


@dataclasses.dataclass(frozen=True)
class Record:
    name: str
    description: str
    fields: tuple

    def field(self, name):
        return next(f for f in self.fields if f.name == name)


@dataclasses.dataclass(frozen=True)
class Unit:
    name: str
    kernel: str
    stage: str  # "pass1", "lane" or "output"
    description: str
    inputs: tuple
    outputs: tuple

    def output(self, name):
        return next(f for f in self.outputs if f.name == name)


@dataclasses.dataclass(frozen=True)
class Phase:
    name: str
    pass_: str
    per_group: bool
    needs_entries: bool
    constant: int
    per_stl: int
    per_pixel: int
    per_entry_slot: int
    latency_of: tuple


@dataclasses.dataclass(frozen=True)
class Top:
    lanes: int
    asl_depth: int
    asl_capacity: int
    slots_minimum: int
    slots_latency_margin: int


@dataclasses.dataclass(frozen=True)
class Pipeline:
    records: dict
    units: dict  # in pipeline order
    kernels: dict
    asl_write_enable: str
    top: Top
    phases: tuple

    def record(self, name):
        return self.records[name]

    def unit(self, name):
        return self.units[name]

    def units_of(self, stage):
        return [u for u in self.units.values() if u.stage == stage]

    @property
    def lane_units(self):
        return [u.name for u in self.units_of("lane")]

    def slots_for(self, lane_cycles):
        """hls::pipeline::slots_for_lane_latency."""
        slots = self.top.slots_minimum
        while slots < lane_cycles + self.top.slots_latency_margin:
            slots *= 2
        return slots

    def frame_cycles(self, latency, stl, asl, pixels, lanes, slots):
        """(pass 1, pass 2) cycles of a frame: hls::pipeline::frame_cycles on the same phases."""
        group = lanes * slots
        groups = [min(group, pixels - first) for first in range(0, pixels, group)]
        totals = {"pass1": 0, "pass2": 0}
        for phase in self.phases:
            def cycles(group_pixels):
                if phase.needs_entries and asl == 0:
                    return 0
                c = phase.constant + phase.per_stl * stl + phase.per_pixel * group_pixels + phase.per_entry_slot * asl * slots
                for unit in phase.latency_of:
                    c += sum(latency[u] for u in self.lane_units) if unit == "lane" else latency[unit]
                return c
            totals[phase.pass_] += sum(cycles(g) for g in groups) if phase.per_group else cycles(0)
        return totals["pass1"], totals["pass2"]


def _fields(items):
    return tuple(Field(f["name"], f["width"], f["frac"], f["signed"], f.get("origin", "")) for f in items)


def load(path):
    """Reads DIR/pipeline.json; a schema of another version is an error naming the file."""
    with open(path) as f:
        raw = json.load(f)
    if raw.get("schema") != "sss-pipeline" or raw.get("version") != SCHEMA_VERSION:
        raise ValueError("%s: not an sss-pipeline schema of version %d (%s %s)"
                         % (path, SCHEMA_VERSION, raw.get("schema"), raw.get("version")))
    top = raw["top"]
    return Pipeline(
        records={r["name"]: Record(r["name"], r["description"], _fields(r["fields"])) for r in raw["records"]},
        units={u["name"]: Unit(u["name"], u["kernel"], u["stage"], u["description"], _fields(u["inputs"]),
                               _fields(u["outputs"])) for u in raw["units"]},
        kernels=raw["kernels"],
        asl_write_enable=raw["asl_write_enable"],
        top=Top(top["lanes"], top["asl_depth"], top["asl_capacity"], top["slots_rule"]["minimum"],
                top["slots_rule"]["latency_margin"]),
        phases=tuple(Phase(p["name"], p["pass"], p["per_group"], p["needs_entries"], p["constant"], p["per_stl"], p["per_pixel"],
                           p["per_entry_slot"], tuple(p["latency_of"])) for p in raw["cycle_model"]["phases"]))
