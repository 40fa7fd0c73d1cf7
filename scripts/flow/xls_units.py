"""XLS on one unit: the IR checked against the C-simulation's vectors in the JIT, optimisation,
scheduling and pipelined Verilog with ready/valid streams, and the scheduled critical path."""
import re

import xls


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


def stages_of(verilog):
    """The API returns only the Verilog; a proc pipeline names its stage registers pN_inputs_valid,
    so the stage count is 1 + the largest N (the measured latency comes from co-simulation)."""
    stages = [int(n) for n in re.findall(r"reg p(\d+)_inputs_valid", verilog)]
    return 1 + max(stages, default=0)


def codegen_options(name, clock_ps, delay_model):
    # Ready/valid streaming ports <channel>, <channel>_vld, <channel>_rdy; a synchronous reset;
    # registered inputs and outputs for FPGA timing; one item per cycle or a scheduling error.
    return dict(generator="pipeline", delay_model=delay_model, clock_period_ps=clock_ps, module_name=name,
                flop_inputs=True, flop_outputs=True, reset="rst", streaming_channel_valid_suffix="_vld",
                streaming_channel_ready_suffix="_rdy", worst_case_throughput=1)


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
    stage's delay under the delay model), found by bisection to 1 %."""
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


