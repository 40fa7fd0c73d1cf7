"""XLS on one unit: the IR checked against the C-simulation's vectors in the JIT, optimisation,
scheduling and pipelined Verilog (the function's valid-only pipeline behind ready/valid stream
ports, with its product modules), and the scheduled critical path."""
import re

import xls

from .synthesis import module_ports


def first_line(error):
    """XLS exceptions carry stack addresses after the first line."""
    return str(error).splitlines()[0] if str(error) else repr(error)


def check_ir(ir_text, name, vector_set, limit):
    """Runs the IR function on the first `limit` vectors of a unit's vector set (streams "in" and
    "out") with the JIT; returns (vectors, mismatches, first mismatch)."""
    package = xls.parse_ir_package(ir_text)
    jit = package.get_function(name).to_jit()
    inputs, outputs = vector_set.stream("in", limit), vector_set.stream("out", limit)
    mismatches, first = 0, None
    for row, want_row in zip(inputs.rows, outputs.rows):
        result = jit.run([xls.Value.make_ubits(p["width"], row[i]) for i, p in enumerate(inputs.fields)])
        for k, port in enumerate(outputs.fields):
            got, want = result.get_element(k).get_bits().to_uint64(), want_row[k]
            if got != want:
                mismatches += 1
                if first is None:
                    first = {"output": port["name"], "inputs": row, "got": got, "want": want}
    return len(inputs.rows), mismatches, first


def rom_to_block_ram(verilog):
    """XLS emits a literal array as `wire [W:0] r[N]; assign r[i] = V;`, which synthesis always
    maps to LUTs. As a `reg` array with constant initial contents, Yosys infers a block RAM
    wherever a register sits on its address or data (the Yosys rule for ROM inference)."""
    declarations = re.findall(r"^\s*wire (\[[^\]]+\]) (\w+)\s*\[([^\]]+)\];\s*$", verilog, re.M)
    for width, name, depth in declarations:
        assigns = re.findall(r"^\s*assign %s\[(\d+)\] = ([^;]+);\s*$" % re.escape(name), verilog, re.M)
        if not assigns:
            continue
        verilog = re.sub(r"^\s*assign %s\[\d+\] = [^;]+;\s*\n" % re.escape(name), "", verilog, flags=re.M)
        body = "\n".join("    %s[%s] = %s;" % (name, i, v) for i, v in assigns)
        verilog = re.sub(r"^(\s*)wire %s %s\s*\[%s\];" % (re.escape(width), name, re.escape(depth)),
                         r"\1reg %s %s [%s];\n\1initial begin\n%s\n\1end" % (width, name, depth, body.replace("\\", "\\\\")),
                         verilog, count=1, flags=re.M)
    return verilog


def free_running_data_registers(verilog):
    """XLS loads a stage's data registers only while the stage holds a valid item, or in reset
    (`assign en = pN_inputs_valid | rst;` and `r <= en ? d : r;`), so rst and each valid bit
    fan out to every data register of their stage: the sampler's 77 stages' 1,379 registers,
    its routed critical path (the reset through a valid bit into a register's enable). A unit
    here never stalls and its consumers take an output only with its valid bit (sss_top and the
    benches), so every data register loads every cycle instead: the valid bits and their reset
    are untouched, an item reaches the output in the same cycle with the same bits, and between
    items the data registers carry what is not valid. Each enable is used only by its stage's
    registers (checked: anything else makes this stop)."""
    for enable in re.findall(r"^\s*assign (\w+) = \w+ \| rst;\s*$", verilog, re.M):
        uses = len(re.findall(r"\b%s\b" % enable, verilog))
        load = r"^(\s*)(\w+) <= %s \? (.+) : \2;\s*$" % enable
        loads = len(re.findall(load, verilog, re.M))
        if uses != loads + 2:  # its declaration, its assignment and the loads
            raise RuntimeError("free_running_data_registers: %s has other uses than its stage's loads" % enable)
        verilog = re.sub(load, r"\1\2 <= \3;", verilog, flags=re.M)
        verilog = re.sub(r"^\s*(?:wire|assign) %s\b[^;]*;\s*\n" % enable, "", verilog, flags=re.M)
    return verilog


def stages_of(verilog):
    """The API returns only the Verilog; a pipeline names its stage registers pN_inputs_valid,
    so the stage count is 1 + the largest N (the measured latency comes from co-simulation)."""
    stages = [int(n) for n in re.findall(r"reg p(\d+)_inputs_valid", verilog)]
    return 1 + max(stages, default=0)


def product_modules(ir_text):
    """The Verilog modules of the IR's product functions (hls/xls_ir.h multiply): each a * b of
    the widths and signedness in its name and body; XLS instantiates them by name."""
    modules = []
    node_id = r"(?:,? id=\d+)?"  # the optimiser's IR numbers every node
    signature = r"^fn (\w+)\(a: bits\[(\d+)\]%s, b: bits\[(\d+)\]%s\) -> bits\[(\d+)\] \{\n" % (node_id, node_id)
    body = r"  ret p: bits\[\d+\] = ([su])mul\(a, b%s\)" % node_id
    for name, wa, wb, width, op in re.findall(signature + body, ir_text, re.M):
        product = "$signed(a) * $signed(b)" if op == "s" else "a * b"
        modules.append("module %s(\n  input wire [%d:0] a,\n  input wire [%d:0] b,\n  output wire [%d:0] p\n);\n"
                       "  assign p = %s;\nendmodule\n" % (name, int(wa) - 1, int(wb) - 1, int(width) - 1, product))
    return "\n".join(modules)


def codegen_options(name, clock_ps, delay_model):
    """A unit is its function's pipeline, a valid bit beside the data and no ready: sss_top takes
    every output of every unit (scripts/flow/top.py), so no stall signal has to run back through
    the stages (a deep unit's stall chain to every stage's enable was its routed critical path).
    A synchronous reset, registered inputs and outputs for FPGA timing, and a product's call
    (the FFI) taking a whole clock period (hls/xls_ir.h multiply)."""
    return dict(generator="pipeline", delay_model=delay_model, clock_period_ps=clock_ps, top=name,
                module_name=name + "_pipeline", input_valid_signal="in_vld", output_valid_signal="out_vld",
                flop_inputs=True, flop_outputs=True, reset="rst", ffi_fallback_delay_ps=clock_ps)


def stream_wrapper(name, pipeline_verilog):
    """Module `name` with ready/valid stream ports <name>_in and <name>_out (what sss_top and the
    benches connect) around the pipeline <name>_pipeline: the input record split into the
    function's parameters (its first field in the top bits, as a tuple packs), ready always high;
    a simulation stops where an output is not taken, which the unit cannot hold."""
    ports = module_ports(pipeline_verilog)
    parameters = [(port, width) for direction, port, width in ports
                  if direction == "input" and port not in ("clk", "rst", "in_vld")]
    out_width = next(width for _, port, width in ports if port == "out")
    in_width = sum(w for _, w in parameters)
    connections, top = [], in_width
    for port, width in parameters:
        connections.append(".%s(%s_in[%d:%d])" % (port, name, top - 1, top - width))
        top -= width
    return "\n".join([
        "module %s(" % name,
        "  input wire clk,",
        "  input wire rst,",
        "  input wire [%d:0] %s_in," % (in_width - 1, name),
        "  input wire %s_in_vld," % name,
        "  input wire %s_out_rdy," % name,
        "  output wire %s_in_rdy," % name,
        "  output wire [%d:0] %s_out," % (out_width - 1, name),
        "  output wire %s_out_vld" % name,
        ");",
        "  assign %s_in_rdy = 1'b1;" % name,
        "  %s_pipeline pipeline(.clk(clk), .rst(rst), .in_vld(%s_in_vld), %s, .out_vld(%s_out_vld), .out(%s_out));"
        % (name, name, ", ".join(connections), name, name),
        "`ifndef SYNTHESIS",
        "  always @(posedge clk)",
        "    if (!rst && %s_out_vld && !%s_out_rdy) $fatal(1, \"%s: an output was not taken (the unit cannot stall)\");"
        % (name, name, name),
        "`endif",
        "endmodule", ""])


def unit_verilog(ir_opt, name, clock_ps, delay_model):
    """The unit's Verilog file: module `name` (stream_wrapper), then the pipeline and its product
    modules (named for the unit, not the file: Verilator's -Wall would say so); the ROMs as block
    RAM."""
    pipeline = rom_to_block_ram(free_running_data_registers(codegen(ir_opt, name, clock_ps, delay_model)))
    return (stream_wrapper(name, pipeline) + "\n/* verilator lint_off DECLFILENAME */\n" + pipeline + "\n" +
            product_modules(ir_opt) + "/* verilator lint_on DECLFILENAME */\n")


def codegen(ir_opt, name, clock_ps, delay_model):
    options = codegen_options(name, clock_ps, delay_model)
    try:
        return xls.parse_ir_package(ir_opt).schedule_and_codegen(**options).get_verilog_text()
    except Exception as error:  # the clock cannot be met: report the feasible period
        try:
            xls.parse_ir_package(ir_opt).schedule_and_codegen(**dict(options, minimize_clock_on_failure=True))
        except Exception as detail:
            raise RuntimeError("%s: scheduling at %d ps failed: %s" % (name, clock_ps, first_line(detail)))
        raise RuntimeError("%s: scheduling at %d ps failed: %s" % (name, clock_ps, first_line(error)))


def critical_path_ps(ir_opt, name, stages, clock_ps, delay_model):
    """The scheduled critical path: the API returns no schedule, so this is the shortest clock
    period at which XLS still schedules the unit in the same number of stages (the longest
    stage's delay under the delay model, a product's call a whole period), found by bisection
    to 1 %."""
    def schedules(period):
        try:
            xls.parse_ir_package(ir_opt).schedule_and_codegen(**dict(codegen_options(name, period, delay_model),
                                                                     pipeline_stages=stages))
            return True
        except Exception:
            return False
    if not schedules(clock_ps):
        return None  # the stage count read from the Verilog is not the scheduler's
    low, high = 1, clock_ps
    while high - low > max(2, high // 100):
        middle = (low + high) // 2
        low, high = (low, middle) if schedules(middle) else (middle, high)
    return high


JIT_VECTORS = 5000  # the IR check runs this many vectors per unit in the JIT; co-simulation runs them all


