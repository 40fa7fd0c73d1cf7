"""Packs the pipeline registers around each MULT18X18D of a synth_ecp5 netlist into the DSP's own
input and output registers (Lattice TN1267, ECP5 sysDSP: REG_INPUTA/B and REG_OUTPUT, each on
one of CLK0-3, CE0-3, RST0-3). Yosys maps a product to a MULT18X18D without them and leaves the
design's flip-flops in the fabric, and nextpnr-ecp5 does not pack them either, so on a multi-lane
top the wire from a lane's input register to its multiplier, and from the multiplier to the
next register, are routed across the part (docs/realtime.md). With the registers inside the DSP
those wires leave the register-to-register paths.

A DSP's input registers are absorbed when every bit of A and of B is driven straight by a
TRELLIS_FF or is a constant, and each port's flip-flops share one clock, clock enable and reset;
a port that is all constant (a product by a constant) takes a register on the other port's (the DSP's registers
reset to 0, synchronously or not as RESETMODE says, the reset over the enable, as SRMODE
LSR_OVER_CE). The DSP then takes the flip-flops' D inputs, and a flip-flop that drives nothing else
is removed. An output register is absorbed when each used P bit drives one flip-flop's D and
nothing else; the DSP then drives the flip-flops' Q nets and they are removed. The cycle timing of
every path is unchanged: the same registers, moved into the DSP.

Usage (from scripts/): python3 -m flow.dsp_registers NETLIST.json [OUT.json] (in place without OUT);
prints what it packed."""
import copy
import json
import os
import sys
from collections import defaultdict

WIDTH = 18
PRODUCT_BITS = 36


def _control(ff, params_of_ff):
    """The flip-flop's clock, enable and reset as the DSP would need them, or None when the DSP's
    registers cannot stand in for it (an inverted clock or enable, a set to 1)."""
    # Yosys's JSON writes a string parameter that reads as bits ("1") with a trailing space.
    p = {k: v.strip() if isinstance(v, str) else v for k, v in params_of_ff.items()}
    c = ff["connections"]
    if p.get("CLKMUX", "CLK") != "CLK" or p.get("LSRMODE", "LSR") != "LSR":
        return None
    enable = {"CE": ("net", c["CE"][0]) if "CE" in c else ("const", "1"), "1": ("const", "1")}.get(p.get("CEMUX", "1"))
    if enable is None:
        return None
    if p.get("LSRMUX", "LSR") == "LSR" and "LSR" in c and c["LSR"][0] != "0":
        if p.get("REGSET", "RESET") != "RESET":
            return None
        reset = ("net", c["LSR"][0])
        mode = "ASYNC" if p.get("SRMODE", "LSR_OVER_CE") == "ASYNC" else "SYNC"
    elif p.get("LSRMUX", "LSR") in ("LSR", "0"):
        reset, mode = ("const", "0"), None
    else:
        return None
    return {"clock": c["CLK"][0], "enable": enable, "reset": reset, "mode": mode, "gsr": p.get("GSR", "ENABLED")}


class Netlist:
    def __init__(self, module):
        self.module = module
        self.cells = module["cells"]
        self.index()

    def index(self):
        self.driver, self.loads = {}, defaultdict(list)
        for name, cell in self.cells.items():
            for port, bits in cell["connections"].items():
                for i, bit in enumerate(bits):
                    if isinstance(bit, str):
                        continue
                    if cell["port_directions"][port] == "output":
                        self.driver[bit] = (name, port)
                    else:
                        self.loads[bit].append((name, port))
        self.port_bits = {b for port in self.module["ports"].values() for b in port["bits"] if not isinstance(b, str)}

    def flip_flop(self, name):
        cell = self.cells[name]
        return cell if cell["type"] == "TRELLIS_FF" else None


class ControlSlots:
    """The DSP's four (CE, RST) pin pairs, shared between its registers that use the same ones."""

    def __init__(self, cell):
        self.cell, self.used, self.clock, self.mode, self.gsr = cell, [], None, None, None

    def take(self, control):
        if self.clock is not None and (control["clock"] != self.clock or control["gsr"] != self.gsr):
            return None
        if control["mode"] is not None and self.mode is not None and control["mode"] != self.mode:
            return None
        key = (control["enable"], control["reset"])
        if key not in self.used:
            if len(self.used) == 4:
                return None
            self.used.append(key)
        self.clock, self.gsr = control["clock"], control["gsr"]
        self.mode = self.mode or control["mode"]
        return self.used.index(key)

    def commit(self):
        c, directions = self.cell["connections"], self.cell["port_directions"]
        c["CLK0"] = [self.clock]
        for i, (enable, reset) in enumerate(self.used):
            c["CE%d" % i] = [enable[1]]
            c["RST%d" % i] = [reset[1]]
        for port in c:
            directions.setdefault(port, "input")
        params = self.cell["parameters"]
        params["RESETMODE"] = self.mode or "SYNC"
        params["GSR"] = self.gsr


def _register_parameters(cell, register, slot):
    params = cell["parameters"]
    params["REG_%s_CLK" % register] = "CLK0"
    params["REG_%s_CE" % register] = "CE%d" % slot
    params["REG_%s_RST" % register] = "RST%d" % slot


def _unregistered(cell):
    return all(cell["parameters"].get("REG_%s_CLK" % r, "NONE") == "NONE"
               for r in ("INPUTA", "INPUTB", "INPUTC", "PIPELINE", "OUTPUT"))


def _input_flip_flops(net, cell, side):
    """The flip-flops driving `side` (A or B) of the DSP, bit by bit (None for a constant bit),
    and their common control (None for a port of constants); None when the port cannot take its
    register."""
    flops, control = [], None
    for i in range(WIDTH):
        bit = cell["connections"]["%s%d" % (side, i)][0]
        if isinstance(bit, str):
            flops.append(None)
            continue
        name, port = net.driver.get(bit, (None, None))
        ff = net.flip_flop(name) if name else None
        if ff is None or port != "Q":
            return None
        this = _control(ff, ff["parameters"])
        if this is None or (control is not None and this != control):
            return None
        control = this
        flops.append(name)
    return flops, control


def pack_inputs(net, slots):
    """Both input registers of each DSP whose A and B can take theirs (a port of constants
    takes the other's control). One side alone is left in the fabric: nextpnr-ecp5 times a
    MULT18X18D with one input register as if it had none, so the logic before the moved register
    would join the multiplier's path."""
    packed = 0
    for name, cell in list(net.cells.items()):
        if cell["type"] != "MULT18X18D" or not _unregistered(cell):
            continue
        sides = {side: _input_flip_flops(net, cell, side) for side in ("A", "B")}
        if any(found is None for found in sides.values()):
            continue
        controls = [control for _, control in sides.values() if control is not None]
        if not controls:
            continue
        # A port of constants takes a register on the other port's clock enable and reset: it
        # holds the constant whenever the other holds a value (both start from zero), and the
        # DSP is timed as registered (nextpnr-ecp5 times mixed input registers as none).
        sides = {side: (flops, control or controls[0]) for side, (flops, control) in sides.items()}
        trial = copy.deepcopy(slots[name])
        if any(trial.take(control) is None for _, control in sides.values()):
            continue
        for side, (flops, control) in sides.items():
            for i, ff in enumerate(flops):
                if ff is not None:
                    cell["connections"]["%s%d" % (side, i)] = [net.cells[ff]["connections"]["DI"][0]]
            _register_parameters(cell, "INPUT" + side, slots[name].take(control))
            packed += 1
    return packed


def pack_outputs(net, slots):
    packed = 0
    for name, cell in list(net.cells.items()):
        if cell["type"] != "MULT18X18D" or cell["parameters"].get("REG_OUTPUT_CLK", "NONE") != "NONE":
            continue
        flops, control = {}, None
        for i in range(PRODUCT_BITS):
            bit = cell["connections"]["P%d" % i][0]
            loads = net.loads.get(bit, [])
            if not loads:
                continue
            if len(loads) != 1 or bit in net.port_bits or loads[0][1] != "DI" or net.flip_flop(loads[0][0]) is None:
                control = None
                break
            ff = net.cells[loads[0][0]]
            this = _control(ff, ff["parameters"])
            if this is None or (control is not None and this != control):
                control = None
                break
            control = this
            flops[i] = loads[0][0]
        if control is None or not flops:
            continue
        slot = slots[name].take(control)
        if slot is None:
            continue
        for i, ff in flops.items():
            cell["connections"]["P%d" % i] = [net.cells[ff]["connections"]["Q"][0]]
            del net.cells[ff]
        _register_parameters(cell, "OUTPUT", slot)
        packed += 1
    return packed


def remove_unloaded_flip_flops(net, candidates):
    for name in candidates:
        cell = net.cells.get(name)
        if cell is None or cell["type"] != "TRELLIS_FF":
            continue
        q = cell["connections"]["Q"][0]
        if not net.loads.get(q) and q not in net.port_bits:
            del net.cells[name]


def pack_dsp_registers(netlist):
    """Packs the registers of every MULT18X18D in every module of a Yosys JSON netlist (a dict, in
    place); returns the counts packed."""
    totals = {"dsps": 0, "input_registers": 0, "output_registers": 0, "flip_flops_removed": 0}
    for module in netlist["modules"].values():
        net = Netlist(module)
        dsps = [n for n, c in net.cells.items() if c["type"] == "MULT18X18D"]
        if not dsps:
            continue
        slots = {n: ControlSlots(net.cells[n]) for n in dsps}
        input_flops = {net.driver[b][0] for n in dsps for p, bits in net.cells[n]["connections"].items()
                       if p[0] in "AB" and p[1:].isdigit() for b in bits if not isinstance(b, str) and b in net.driver}
        before = len(net.cells)
        totals["input_registers"] += pack_inputs(net, slots)
        net.index()
        remove_unloaded_flip_flops(net, input_flops)
        net.index()
        totals["output_registers"] += pack_outputs(net, slots)
        for name in dsps:
            if slots[name].used:
                slots[name].commit()
        totals["flip_flops_removed"] += before - len(net.cells)
        totals["dsps"] += len(dsps)
    return totals


def pack_netlist_file(source, target=None):
    """pack_dsp_registers on the Yosys JSON netlist at `source`, written to `target` (`source`
    when None) whole or not at all; returns the counts packed."""
    try:
        netlist = json.load(open(source))
    except (OSError, ValueError) as e:
        raise RuntimeError("cannot read the netlist %s: %s" % (source, e))
    totals = pack_dsp_registers(netlist)
    target = target or source
    partial = target + ".partial"
    with open(partial, "w") as f:
        json.dump(netlist, f)
    os.replace(partial, target)
    return totals


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: python3 -m flow.dsp_registers NETLIST.json [OUT.json]")
    try:
        print(json.dumps(pack_netlist_file(*sys.argv[1:])))
    except RuntimeError as e:
        sys.exit("flow.dsp_registers: %s" % e)
