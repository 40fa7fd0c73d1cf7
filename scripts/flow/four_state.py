"""The 4-state check of reset with Icarus Verilog (Debian iverilog): Verilator simulates two
states, so an unreset register or an X on a control line would pass its co-simulation. Here a
unit or the whole top is held in reset for four cycles with every data input X, every valid low
and every ready high; after reset, for 32 cycles, no valid, ready or done output may be X or Z."""
import os
import subprocess

from .synthesis import module_ports

RESET_CYCLES, WATCHED_CYCLES = 4, 32
CONTROL_SUFFIXES = ("_vld", "_rdy")


def is_control(name):
    return name.endswith(CONTROL_SUFFIXES) or name == "done"


def testbench(name, ports, parameters):
    """The bench of module `name` with `ports` ((direction, name, width)) at `parameters`."""
    lines = ["`timescale 1ns/1ps", "module four_state_tb;", "  reg clk = 0, rst = 1;", "  always #5 clk = ~clk;"]
    watched = []
    for direction, port, width in ports:
        if port in ("clk", "rst"):
            continue
        bits = "[%d:0] " % (width - 1) if width > 1 else ""
        if direction == "input":
            # A valid starts low and a ready high; a count is a small frame; data is unknown.
            value = "0" if port.endswith("_vld") else "1" if port.endswith("_rdy") else "4" if port.endswith("_count") else "'x"
            lines.append("  reg %s%s = %s;" % (bits, port, value))
        else:
            lines.append("  wire %s%s;" % (bits, port))
            if is_control(port):
                watched.append(port)
    overrides = "#(%s) " % ", ".join(".%s(%d)" % kv for kv in sorted(parameters.items())) if parameters else ""
    lines.append("  %s %sdut(%s);" % (name, overrides, ", ".join(".%s(%s)" % (p, p) for _, p, _ in ports)))
    lines += ["  integer cycle, errors = 0;", "  initial begin",
              "    repeat (%d) @(posedge clk);" % RESET_CYCLES, "    #1 rst = 0;",
              "    for (cycle = 0; cycle < %d; cycle = cycle + 1) begin" % WATCHED_CYCLES, "      @(negedge clk);"]
    for port in watched:
        lines.append('      if ((^%s) === 1\'bx) begin $display("X or Z on %s, cycle %%0d after reset", cycle); errors = errors + 1; end'
                     % (port, port))
    lines += ["    end", '    $display("four_state: %0d errors", errors);', "    $finish;", "  end", "endmodule"]
    return "\n".join(lines) + "\n", watched


def check(name, verilog_paths, work, parameters=None):
    """Runs the bench of module `name` (the first of `verilog_paths`; the rest are the modules it
    instantiates); returns {"clean", "watched", "errors", "messages"}."""
    os.makedirs(work, exist_ok=True)
    ports = module_ports(open(verilog_paths[0]).read())
    bench, watched = testbench(name, ports, parameters or {})
    bench_path = os.path.join(work, "four_state_tb.v")
    open(bench_path, "w").write(bench)
    binary = os.path.join(work, "four_state_tb.vvp")
    build = subprocess.run(["iverilog", "-g2012", "-s", "four_state_tb", "-o", binary, bench_path] + list(verilog_paths),
                           capture_output=True, text=True)
    if build.returncode != 0:
        raise RuntimeError("iverilog of %s failed: %s" % (name, (build.stderr or build.stdout)[-1500:]))
    run = subprocess.run(["vvp", "-n", binary], capture_output=True, text=True)
    messages = [l for l in run.stdout.splitlines() if l.startswith("X or Z")]
    finished = any(l.startswith("four_state:") for l in run.stdout.splitlines())
    if not finished:
        raise RuntimeError("the 4-state bench of %s did not finish: %s" % (name, (run.stderr or run.stdout)[-1500:]))
    return {"clean": not messages, "watched": watched, "reset_cycles": RESET_CYCLES, "watched_cycles": WATCHED_CYCLES,
            "errors": len(messages), "messages": messages[:10]}
