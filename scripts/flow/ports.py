"""Port maps for integration: every bus of a unit, of sss_top and of its AXI4-Stream wrapper, with
its bit fields (name, bit range, format, origin), from the pipeline schema (DIR/pipeline.json).
Fields are packed as XLS packs a tuple: element 0 in the most significant bits."""
import dataclasses


def format_name(field):
    """A field's format as "s<integer bits>.<fraction bits>" (u: unsigned; the integer bits include
    the sign), e.g. s4.20 is a signed 24-bit word with 20 fraction bits (as the benches print it)."""
    return "%s%d.%d" % ("s" if field.signed else "u", field.width - field.frac, field.frac)


def bus(port, direction, fields, handshake, note=""):
    """A bus and its fields' bit ranges."""
    width = sum(f.width for f in fields)
    described, hi = [], width - 1
    for f in fields:
        described.append({"name": f.name, "bits": "[%d:%d]" % (hi, hi - f.width + 1), "msb": hi, "lsb": hi - f.width + 1,
                          "format": format_name(f), "width": f.width, "frac": f.frac, "signed": f.signed,
                          "origin": f.origin or "-"})
        hi -= f.width
    return {"port": port, "direction": direction, "width": width, "handshake": handshake, "note": note, "fields": described}


def scalar(port, direction, width, note):
    return {"port": port, "direction": direction, "width": width, "handshake": [], "note": note, "fields": []}


def unit_ports(unit):
    """A unit's ports: clk, rst (synchronous, active high), <unit>_in and <unit>_out, ready/valid."""
    outputs = [dataclasses.replace(f, origin=unit.name + "." + f.name) for f in unit.outputs]  # computed here
    return [scalar("clk", "input", 1, "clock"), scalar("rst", "input", 1, "synchronous reset, active high"),
            bus(unit.name + "_in", "input", unit.inputs, [unit.name + "_in_vld", unit.name + "_in_rdy"]),
            bus(unit.name + "_out", "output", outputs, [unit.name + "_out_vld", unit.name + "_out_rdy"])]


FRAME_CONTROL = [("stl_count", "input", 32, "the frame's STL records; hold for the frame"),
                 ("pixel_count", "input", 32, "the frame's pixels; hold for the frame"),
                 ("asl_count", "output", 32, "ASL entries kept"),
                 ("asl_overflow", "output", 32, "survivors dropped beyond the ASL's capacity"),
                 ("done", "output", 1, "the frame's last L_sss has left")]


def top_ports(pipeline):
    """sss_top's ports (scripts/flow/top.py's module header)."""
    stl, pixel, l_sss = pipeline.record("stl"), pipeline.record("pixel"), pipeline.record("l_sss")
    return ([scalar("clk", "input", 1, "clock"), scalar("rst", "input", 1, "synchronous reset, active high; starts a frame")]
            + [scalar(*c) for c in FRAME_CONTROL[:2]]
            + [bus("stl_in", "input", stl.fields, ["stl_in_vld", "stl_in_rdy"], "pass 1: stl_count records"),
               bus("pixel_in", "input", pixel.fields, ["pixel_in_vld", "pixel_in_rdy"], "pass 2: pixel_count records"),
               bus("l_sss_out", "output", l_sss.fields, ["l_sss_out_vld", "l_sss_out_rdy"], "pixel_count records, in pixel order")]
            + [scalar(*c) for c in FRAME_CONTROL[2:]])


def byte_width(bits):
    """AXI4-Stream tdata is a whole number of bytes."""
    return 8 * ((bits + 7) // 8)


def axi_stream_ports(pipeline):
    """sss_top_axis's ports (scripts/flow/axi_stream.py): a record in the low bits of tdata, the
    rest zero (outputs) or ignored (inputs)."""
    stl, pixel, l_sss = pipeline.record("stl"), pipeline.record("pixel"), pipeline.record("l_sss")

    def stream(prefix, direction, record, last):
        width = sum(f.width for f in record.fields)
        entry = bus(prefix + "_tdata", direction, record.fields, [prefix + "_tvalid", prefix + "_tready", prefix + "_tlast"],
                    "tlast: %s; bits [%d:%d] of tdata %s" % (last, byte_width(width) - 1, width,
                                                             "zero" if direction == "output" else "ignored")
                    if byte_width(width) > width else "tlast: " + last)
        entry["width"] = byte_width(width)
        return entry

    return ([scalar("aclk", "input", 1, "clock"), scalar("aresetn", "input", 1, "synchronous reset, active low; starts a frame")]
            + [scalar(*c) for c in FRAME_CONTROL[:2]]
            + [stream("s_axis_stl", "input", stl, "the frame's last STL record"),
               stream("s_axis_pixel", "input", pixel, "the frame's last pixel"),
               stream("m_axis_l_sss", "output", l_sss, "the frame's last L_sss")]
            + [scalar(*c) for c in FRAME_CONTROL[2:]]
            + [scalar("framing_error", "output", 1, "sticky: an input tlast disagreed with stl_count or pixel_count")])


def port_maps(pipeline):
    return {"units": {name: unit_ports(unit) for name, unit in pipeline.units.items()},
            "sss_top": top_ports(pipeline), "sss_top_axis": axi_stream_ports(pipeline)}


def markdown(name, ports):
    """A module's ports as a readable table: a row per port, then a row per field."""
    lines = ["### `%s`" % name, "", "| port | dir | bits | field | format | origin / note |", "|---|---|---|---|---|---|"]
    for p in ports:
        handshake = (" (%s)" % ", ".join(p["handshake"])) if p["handshake"] else ""
        lines.append("| `%s`%s | %s | [%d:0] | | | %s |" % (p["port"], handshake, p["direction"], p["width"] - 1, p["note"]))
        for f in p["fields"]:
            lines.append("| | | %s | %s | %s | %s |" % (f["bits"], f["name"], f["format"], f["origin"]))
    return lines + [""]
