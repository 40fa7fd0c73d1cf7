"""The whole-pipeline top level, module sss_top, generated from the pipeline schema.

The top is structural: it adds only what lies between the units - FIFOs that carry a record's
other fields past a unit (hls/rtl/sss_fifo.v), the ASL RAM (hls/rtl/sss_asl_ram.v), counters and
the frame's sequencing (hls/pipeline/schedule.h). Every arithmetic operation stays in the
XLS-generated units, so there is no second copy of any kernel here. Each unit input is wired from
the origin the schema gives it ("record.field" or "unit.output"), so a field added to a record
in the description reaches its RAM, FIFO and consumers without a change here.

  pass 1:  stl_in -> sampler -> compactor -> ASL RAM (write enable: the schema's
           asl_write_enable and room, as in hls/kernels/compactor.h: the first `capacity`
           survivors are kept, the rest counted)
  pass 2:  pixel_in -> groups of LANES x SLOTS pixels; the ASL is read entry by entry, each
           entry broadcast to every lane (a generate loop; the lanes run in lockstep under one
           credit counter); a lane is the schema's lane units in order, and the running sum
           loops back from the last one. The loop is SLOTS items long (SLOTS >= the lane's
           latency), so a lane interleaves SLOTS pixels and still takes one item a cycle; each
           pixel sums the entries in ASL order, as the C-simulation does. Then the shared
           output stage turns each pixel's sum into l_sss_out, in pixel order.

Frame protocol: set stl_count and pixel_count while rst is high and hold them through the frame;
stream stl_count records into stl_in, then pixel_count records into pixel_in (accepted once pass
1 is over); pixel_count records leave l_sss_out; `done` rises after the last. A new frame starts
with a reset (at least one cycle); the ports open in the second cycle after rst falls.

Each function below emits one block of the hardware, in the order of the data flow.
"""
import dataclasses
import os

RTL_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "hls", "rtl")
SUPPORT_MODULES = [os.path.join(RTL_DIR, name) for name in ("sss_fifo.v", "sss_asl_ram.v")]


def clog2(n):
    return max(1, (n - 1).bit_length())


def total(fields):
    return sum(f.width for f in fields)


def slices(bus, fields, key=lambda f: f.name):
    """{key(field): (Verilog slice of `bus`, width)} of a packed record, element 0 in the top bits."""
    out, hi = {}, total(fields) - 1
    for f in fields:
        out[key(f)] = ("%s[%d:%d]" % (bus, hi, hi - f.width + 1), f.width)
        hi -= f.width
    return out


def pack(inputs, sources, consumer):
    """The concatenation of `inputs` (fields with origins), each from sources[origin]; an unsigned
    field narrower than its consumer's port is zero-extended, a wider one is an error."""
    parts = []
    for f in inputs:
        if f.origin not in sources:
            raise ValueError("pipeline top: input '%s' of %s comes from %s, which is not available there"
                             % (f.name, consumer, f.origin))
        expression, width = sources[f.origin]
        if width > f.width:
            raise ValueError("pipeline top: %s is %d bits but %s.%s takes %d" % (f.origin, width, consumer, f.name, f.width))
        parts.append(expression if width == f.width else "{%d'b0, %s}" % (f.width - width, expression))
    return "{" + ", ".join(parts) + "}"


def origins_from(fields, owner):
    """The fields of `owner` (a record or unit) that `fields` take, by name, in first-use order."""
    names = []
    for f in fields:
        source, name = f.source
        if source == owner and name not in names:
            names.append(name)
    return names


def record_slice(record, names, bus):
    """A sub-record of `record` with only `names` (in the record's order), and its slices of `bus`
    keyed by origin "record.field"."""
    fields = [f for f in record.fields if f.name in names]
    return fields, slices(bus, fields, key=lambda f: record.name + "." + f.name)


@dataclasses.dataclass
class Top:
    """The parameters of one sss_top and the text being written."""
    pipeline: object
    slots: int
    fifo_log2_depth: int
    output_fifo_log2_depth: int
    lines: list = dataclasses.field(default_factory=list)

    def w(self, text=""):
        self.lines.append(text)

    def unit(self, name, instance, reset, indent="  "):
        """Wires and the instance of one XLS-generated unit (ports <name>_in/_out with _vld/_rdy),
        reset from the copy `reset` (reset_copy)."""
        u = self.pipeline.unit(name)
        w = self.w
        w("%swire [%d:0] %s_in;" % (indent, total(u.inputs) - 1, instance))
        w("%swire %s_in_vld, %s_in_rdy;" % (indent, instance, instance))
        w("%swire [%d:0] %s_out;" % (indent, total(u.outputs) - 1, instance))
        w("%swire %s_out_vld, %s_out_rdy;" % (indent, instance, instance))
        w("%s%s %s_unit(.clk(clk), .rst(%s), .%s_in(%s_in), .%s_in_vld(%s_in_vld), .%s_in_rdy(%s_in_rdy),"
          % (indent, name, instance, reset, name, instance, name, instance, name, instance))
        w("%s  .%s_out(%s_out), .%s_out_vld(%s_out_vld), .%s_out_rdy(%s_out_rdy));"
          % (indent, name, instance, name, instance, name, instance))
        return slices(instance + "_out", u.outputs, key=lambda f: name + "." + f.name)

    def fifo_wires(self, name, width, indent="  "):
        self.w("%swire %s_full, %s_empty;" % (indent, name, name))
        self.w("%swire [%d:0] %s_head;" % (indent, width - 1, name))

    def fifo(self, name, width, push, data, pop, reset, indent="  ", log2_depth=None):
        """An sss_fifo reset from the copy `reset`; its wires come first (fifo_wires)."""
        self.w("%ssss_fifo #(.WIDTH(%d), .LOG2_DEPTH(%s)) %s_fifo(.clk(clk), .rst(%s), .push(%s), .push_data(%s),"
               % (indent, width, log2_depth or self.fifo_log2_depth, name, reset, push, data))
        self.w("%s  .pop(%s), .head(%s_head), .full(%s_full), .empty(%s_empty));" % (indent, pop, name, name, name))

    def copy_register(self, declaration, assignments, indent="  "):
        """Registers that repeat a signal near its consumers: `declaration` (e.g. "reg r;") and the
        nonblocking `assignments` ("r <= x;"). (* keep *) on the always block keeps each copy a
        flip-flop of its own: Yosys merges registers of equal inputs (opt_merge), which would
        put the fanout this copy splits back on one net."""
        self.w("%s%s" % (indent, declaration))
        self.w("%s(* keep *) always @(posedge clk) begin %s end" % (indent, " ".join(assignments)))

    def reset_copy(self, name, indent="  "):
        """A copy of rst for one region of the top (copy_register). Every copy is rst one cycle
        late, so the whole top sees one reset, a cycle after rst."""
        self.copy_register("reg %s;" % name, ["%s <= rst;" % name], indent)


def module_header(top):
    p, w = top.pipeline, top.w
    stl, pixel, l_sss = p.record("stl"), p.record("pixel"), p.record("l_sss")
    w("// Generated by scripts/flow/top.py from the pipeline schema (pipeline.json): the whole pipeline,")
    w("// LANES accumulator lanes of SLOTS interleaved pixels each and an ASL of ASL_DEPTH words.")
    w("// Structural only: the arithmetic is in the XLS-generated units.")
    w("module sss_top #(")
    w("  parameter LANES = %d," % p.top.lanes)
    w("  parameter SLOTS = %d," % top.slots)
    w("  parameter ASL_DEPTH = %d," % p.top.asl_depth)
    w("  parameter ASL_CAPACITY = %d" % p.top.asl_capacity)
    w(") (")
    w("  input wire clk,")
    w("  input wire rst,")
    w("  input wire [31:0] stl_count,")
    w("  input wire [31:0] pixel_count,")
    w("  input wire [%d:0] stl_in,  // %s" % (total(stl.fields) - 1, ", ".join(f.name for f in stl.fields)))
    w("  input wire stl_in_vld,")
    w("  output wire stl_in_rdy,")
    w("  input wire [%d:0] pixel_in,  // %s" % (total(pixel.fields) - 1, ", ".join(f.name for f in pixel.fields)))
    w("  input wire pixel_in_vld,")
    w("  output wire pixel_in_rdy,")
    w("  output wire [%d:0] l_sss_out,  // %s" % (total(l_sss.fields) - 1, ", ".join(f.name for f in l_sss.fields)))
    w("  output wire l_sss_out_vld,")
    w("  input wire l_sss_out_rdy,")
    w("  output wire [31:0] asl_count,")
    w("  output wire [31:0] asl_overflow,")
    w("  output wire done")
    w(");")
    w("  localparam SLOT_BITS = $clog2(SLOTS);")
    w("  localparam LANE_BITS = LANES > 1 ? $clog2(LANES) : 1;")
    w("  localparam [31:0] GROUP = LANES * SLOTS;")
    w("  localparam [31:0] SLOTS_WORD = SLOTS, LAST_SLOT_WORD = SLOTS - 1;")
    w("  localparam INDEX_BITS = $clog2(GROUP);  // of a pixel within a group")
    w("  localparam ASL_BITS = ASL_DEPTH > 1 ? $clog2(ASL_DEPTH) : 1;")
    w("  localparam [2:0] PASS1 = 3'd0, LOAD = 3'd1, FETCH = 3'd2, FETCH_AHEAD = 3'd7, ACCUMULATE = 3'd3, DRAIN = 3'd4, OUTPUT = 3'd5,")
    w("                   FINISHED = 3'd6;")
    w("  localparam [SLOT_BITS-1:0] LAST_SLOT = LAST_SLOT_WORD[SLOT_BITS-1:0];")
    w("  reg [2:0] state;")
    w("  reg [31:0] stl_accepted, stl_finished, kept, dropped, pixels_to_load, pixels_out, group_size, load_index, out_index;")
    w("  // rst reaches every unit's valid bits: one net across the part. Each region takes a copy of")
    w("  // its own (reset_copy), a cycle late. The ports take and give nothing while the copies are")
    w("  // set; what they exchange while rst is high, the copies then clear.")
    top.reset_copy("control_reset")
    w("`ifndef SYNTHESIS")
    w("  wire in_reset = rst || control_reset;  // the checks below wait for the copies")
    w("`endif")
    w("  assign asl_count = kept;")
    w("  assign asl_overflow = dropped;")
    w("  assign done = !control_reset && state == FINISHED && pixels_out == pixel_count;")
    w()


def pass1(top):
    """stl_in -> sampler -> compactor -> the ASL write. FIFO `pending` carries the STL fields the
    compactor and the ASL take past the sampler, FIFO `carried` those the ASL takes past the
    compactor. Returns the ASL word's fields and its packed expression, and the write enable.
    Pass 1 has no back-pressure past its input: the compactor always takes the sampler's output and
    the ASL the compactor's, so `pending` holds at most the sampler's latency plus one item and
    `carried` the compactor's, and the FIFOs are deeper than that (xls_flow.py: the deepest pass-1
    unit's stages plus 4; sss_fifo stops a simulation that pushes into a full one). So no "full"
    flag gates the units: it would reach every stage enable of the sampler from the FIFOs'
    pointers, the routed top's longest path (20 ns of routing at 8 lanes and three lights)."""
    p, w = top.pipeline, top.w
    stl, asl = p.record("stl"), p.record("asl")
    sampler, compactor = [u.name for u in p.units_of("pass1")]
    w("  // Pass 1.")
    pending_fields, pending = record_slice(stl, origins_from(p.unit(compactor).inputs + asl.fields, "stl"), "pending_head")
    carried_fields, carried = record_slice(stl, origins_from(asl.fields, "stl"), "carried_head")
    top.fifo_wires("pending", total(pending_fields))
    top.fifo_wires("carried", total(carried_fields))
    w("  wire compactor_in_fire;")
    top.reset_copy("sampler_reset")
    top.reset_copy("compactor_reset")
    sources = dict(slices("stl_in", stl.fields, key=lambda f: "stl." + f.name))
    top.unit(sampler, sampler, "sampler_reset")
    w("  // \"An STL record is still to come\" (PASS1, stl_accepted != stl_count) from a register: its")
    w("  // 32-bit comparator reached every input enable of the sampler (the routed 12-lane top's")
    w("  // critical path, docs/realtime.md). Set as the reset's copies fall, cleared on the last record.")
    w("  reg stl_more;")
    w("  wire stl_fire;")
    w("  always @(posedge clk)")
    w("    stl_more <= !rst && (control_reset ? stl_count != 0 : stl_more && !(stl_fire && stl_accepted + 1 == stl_count));")
    w("`ifndef SYNTHESIS")
    w("  always @(posedge clk)")
    w("    if (!in_reset && stl_more != (state == PASS1 && stl_accepted != stl_count))")
    w("      $fatal(1, \"sss_top: stl_more left its counter\");")
    w("`endif")
    w("  assign %s_in = %s;" % (sampler, pack(p.unit(sampler).inputs, sources, sampler)))
    w("  assign %s_in_vld = stl_more && stl_in_vld;" % sampler)
    w("  assign stl_in_rdy = stl_more && %s_in_rdy;" % sampler)
    w("  assign stl_fire = stl_in_vld && stl_in_rdy;")
    top.fifo("pending", total(pending_fields), "stl_fire", pack([dataclasses.replace(f, origin="stl." + f.name) for f in pending_fields],
                                                                  sources, "pending FIFO"), "%s_out_vld" % sampler, "sampler_reset")
    w("  assign %s_out_rdy = 1'b1;" % sampler)
    w("  // The compactor takes the sampler's output and its pending record through two registers,")
    w("  // two cycles later: the pending FIFO's RAM and the compactor's input registers (in its")
    w("  // MULT18X18D) lie apart (11.3 ns at 12 lanes), and Yosys takes the first register into a")
    w("  // block RAM's read port, whose output has no register of its own (5.6 ns clock to data, then")
    w("  // 7 ns to the compactor: the routed 12-lane top's critical path, docs/realtime.md); the")
    w("  // second is a fabric register the placer can put between them.")
    w("  reg read_vld, handover_vld;")
    w("  reg [%d:0] read_out, handover_out;" % (total(p.unit(sampler).outputs) - 1))
    w("  reg [%d:0] read_pending, handover_pending;" % (total(pending_fields) - 1))
    w("  always @(posedge clk) begin")
    w("    read_vld <= %s_out_vld && !compactor_reset;" % sampler)
    w("    read_out <= %s_out;" % sampler)
    w("    read_pending <= pending_head;")
    w("    handover_vld <= read_vld && !compactor_reset;")
    w("    handover_out <= read_out;")
    w("    handover_pending <= read_pending;")
    w("  end")
    compactor_outputs = top.unit(compactor, compactor, "compactor_reset")
    _, pending = record_slice(stl, [f.name for f in pending_fields], "handover_pending")
    sources = dict(pending, **slices("handover_out", p.unit(sampler).outputs, key=lambda f: sampler + "." + f.name))
    w("  assign %s_in = %s;" % (compactor, pack(p.unit(compactor).inputs, sources, compactor)))
    w("  assign %s_in_vld = handover_vld;" % compactor)
    w("  assign compactor_in_fire = %s_in_vld && %s_in_rdy;" % (compactor, compactor))
    top.fifo("carried", total(carried_fields), "compactor_in_fire",
             pack([dataclasses.replace(f, origin="stl." + f.name) for f in carried_fields], pending, "carried FIFO"),
             "%s_out_vld" % compactor, "compactor_reset")
    w("  assign %s_out_rdy = 1'b1;" % compactor)
    sources = dict(carried, **compactor_outputs)
    if p.asl_write_enable not in sources:
        raise ValueError("pipeline top: the ASL write enable %s is no output of pass 1" % p.asl_write_enable)
    w("  wire keep = %s;" % sources[p.asl_write_enable][0])
    w("  wire asl_write = %s_out_vld && keep && kept < ASL_CAPACITY;" % compactor)
    w("  wire [%d:0] asl_word = %s;" % (total(asl.fields) - 1, pack(asl.fields, sources, "the ASL word")))
    w()
    return "%s_out_vld" % compactor


def asl_ram(top):
    """The ASL RAM and `entry`, the register of the entry being issued that every lane takes a
    copy of."""
    asl, w = top.pipeline.record("asl"), top.w
    width = total(asl.fields)
    w("  // The ASL: written in pass 1, read in pass 2 (registered read: block RAM), an entry ahead:")
    w("  // the RAM's output holds the next entry while `entry` holds the one being issued, so that")
    w("  // the lanes take it from a register (from the RAM's output through its multiplexer of")
    w("  // blocks it was 12.9 ns at 12 lanes). FETCH reads entry 0, FETCH_AHEAD takes it and reads")
    w("  // entry 1; each take of the next entry reads the one after it.")
    w("  wire [%d:0] asl_read_data;" % (width - 1))
    w("  reg [%d:0] entry;" % (width - 1))
    w("  reg [31:0] entry_index;")
    w("  reg [ASL_BITS-1:0] read_index;  // the next entry to read")
    w("  wire entry_read, entry_take;")
    w("  always @(posedge clk) if (entry_take) entry <= asl_read_data;")
    w("  sss_asl_ram #(.WIDTH(%d), .DEPTH(ASL_DEPTH), .ADDRESS_BITS(ASL_BITS)) asl_ram(.clk(clk)," % width)
    w("    .write(asl_write), .write_address(kept[ASL_BITS-1:0]), .write_data(asl_word),")
    w("    .read(entry_read), .read_address(read_index), .read_data(asl_read_data));")
    w()


def group_indexing(top):
    """Pass 2's group: the load and output indices split into lane and slot (SLOTS is a power of
    two), the buffer of the pixel fields the output stage takes, and the registered pixel the
    lanes' slot buffers are written from (its slices are returned)."""
    p, w = top.pipeline, top.w
    pixel = p.record("pixel")
    w("  // Pass 2. Slot s of lane l holds pixel l * SLOTS + s of the group; `slot` is the slot being issued.")
    w("  reg [SLOT_BITS-1:0] slot;")
    w("  // The lanes run in lockstep: they are copies of one chain of free-running units, so none of")
    w("  // them stalls, each takes the item (its slot's pixel against the current entry) in the cycle")
    w("  // it is offered and returns its sum the same number of cycles later. One credit counter (slots")
    w("  // whose sum is not in flight) therefore stands for every lane, here beside the ASL RAM: the")
    w("  // item advances on it alone, with no AND over the lanes' own counters across the part (the")
    w("  // routed top's critical path, docs/realtime.md). Each lane takes the item from registers of")
    w("  // its own a cycle later (lanes), and lane 0's result returns the credit through a register:")
    w("  // no net crosses the part between two registers with logic on it. The simulation checks the")
    w("  // lockstep.")
    w("  reg [SLOT_BITS:0] credit;")
    w("  // on_last_entry: entry_index + 1 == kept, kept in a register (set in FETCH, updated as the entries")
    w("  // advance), so that the RAM's read enable and the state do not wait for a 32-bit comparator.")
    w("  reg on_last_entry;")
    w("  // advance (ACCUMULATE, and a credit) from a register, as it fans out to every lane and to the")
    w("  // sequencer: set from the next state and the next credit (credit - advance + result_returned).")
    w("  reg advance;")
    w("  wire lanes_idle = credit == SLOTS_WORD[SLOT_BITS:0];")
    w("  wire [LANES-1:0] lane_issue, lane_ready, lane_result;  // each lane's first valid and ready, and last valid")
    w("  reg result_returned;")
    w("  always @(posedge clk) result_returned <= lane_result[0];")
    w("  wire [%d:0] lane_sum [0:LANES-1];" % (total(p.record("sum").fields) - 1))
    for name in ("load", "out"):
        w("  wire [LANE_BITS-1:0] %s_lane = %s_index[SLOT_BITS+LANE_BITS-1:SLOT_BITS];" % (name, name))
        w("  wire [SLOT_BITS-1:0] %s_slot = %s_index[SLOT_BITS-1:0];" % (name, name))
    w("  // \"The group is full\" (load_index == GROUP) and \"every pixel is loaded\" (pixels_to_load ==")
    w("  // 0) from registers: their 32-bit comparators reached every lane's slot write and the group")
    w("  // RAM through pixel_fire (the 12-lane top's critical path, docs/realtime.md). pixels_to_load")
    w("  // counts down from pixel_count (held from reset on) on pixel_fire, so that its flag compares")
    w("  // registers with constants, without an adder in front (14.1 ns at 12 lanes).")
    w("  reg group_full, all_pixels_loaded;")
    w("  assign pixel_in_rdy = !control_reset && state == LOAD && !group_full && !all_pixels_loaded;")
    w("  wire pixel_fire = pixel_in_vld && pixel_in_rdy;")
    w("  wire group_start = state == LOAD && (group_full || all_pixels_loaded);")
    w("  always @(posedge clk) all_pixels_loaded <= control_reset ? pixel_count == 0 : pixel_fire ? pixels_to_load == 1 : pixels_to_load == 0;")
    w("`ifndef SYNTHESIS")
    w("  always @(posedge clk)")
    w("    if (!in_reset && (group_full != (load_index == GROUP) || all_pixels_loaded != (pixels_to_load == 0)))")
    w("      $fatal(1, \"sss_top: a load flag left its counter (group_full %b, all_pixels_loaded %b)\", group_full, all_pixels_loaded);")
    w("`endif")
    w("  // The lanes restart a cycle after group_start, in FETCH, where none of them issues (each lane")
    w("  // from its own copy, a cycle later still: before its first item, in ACCUMULATE's first")
    w("  // cycle): from a register, not from the group counters' comparators.")
    w("  reg lanes_restart;")
    w("  always @(posedge clk) lanes_restart <= control_reset || group_start;")
    w("  always @(posedge clk)")
    w("    if (control_reset || lanes_restart) credit <= SLOTS_WORD[SLOT_BITS:0];")
    w("    else credit <= credit - {{SLOT_BITS{1'b0}}, advance} + {{SLOT_BITS{1'b0}}, result_returned};")
    w("  // FETCH_AHEAD goes on to ACCUMULATE unless the ASL is empty, with every credit back (since")
    w("  // lanes_restart in FETCH); ACCUMULATE goes on until the last slot of the last entry is issued.")
    w("  wire accumulate_next = state == FETCH_AHEAD ? kept != 0 : state == ACCUMULATE && !(advance && slot == LAST_SLOT && on_last_entry);")
    w("  wire credit_next_zero = !result_returned && credit == {{SLOT_BITS{1'b0}}, advance};")
    w("  always @(posedge clk) advance <= !control_reset && accumulate_next && !credit_next_zero;")
    w("`ifndef SYNTHESIS")
    w("  always @(posedge clk)")
    w("    if (!in_reset && advance != (state == ACCUMULATE && credit != 0)) $fatal(1, \"sss_top: advance left the state and the credit\");")
    w("  always @(posedge clk)")
    w("    if (!in_reset && ((lane_issue & ~lane_ready) != 0 || lane_result != {LANES{lane_result[0]}}))")
    w("      $fatal(1, \"sss_top: the lanes left lockstep (issue %b, ready %b, result %b)\", lane_issue, lane_ready, lane_result);")
    w("`endif")
    pixel_slices = slices("pixel_in", pixel.fields, key=lambda f: "pixel." + f.name)
    output = p.units_of("output")[0]
    fields, _ = record_slice(pixel, origins_from(output.inputs, "pixel"), "")
    w("  reg [%d:0] group_pixels [0:GROUP-1];  // %s, for the output stage" % (total(fields) - 1, ", ".join(f.name for f in fields)))
    w("  always @(posedge clk) if (pixel_fire) group_pixels[load_index[INDEX_BITS-1:0]] <= %s;"
      % pack([dataclasses.replace(f, origin="pixel." + f.name) for f in fields], pixel_slices, "the group's pixels"))
    w("  // The lanes' slot buffers are written from registers, here a cycle after the pixel is taken")
    w("  // and in each lane a cycle later (lanes): the write enable fans out to every lane, and from")
    w("  // pixel_in_rdy's comparators it was the routed top's critical path (docs/realtime.md). The last")
    w("  // pixel is in its slot two cycles after it is taken; the lanes first read their slots five")
    w("  // cycles after (group_start, FETCH, FETCH_AHEAD, ACCUMULATE's first advance, a lane's copy).")
    w("  reg lane_pixel_write;")
    w("  reg [LANE_BITS-1:0] lane_pixel_lane;")
    w("  reg [SLOT_BITS-1:0] lane_pixel_slot;")
    w("  reg [%d:0] lane_pixel_in;" % (total(pixel.fields) - 1))
    w("  always @(posedge clk) begin")
    w("    lane_pixel_write <= pixel_fire && !control_reset;")
    w("    lane_pixel_lane <= load_lane;")
    w("    lane_pixel_slot <= load_slot;")
    w("    lane_pixel_in <= pixel_in;")
    w("  end")
    w()
    return slices("lane_pixel_in", pixel.fields, key=lambda f: "pixel." + f.name)


def lanes(top, pixel_slices):
    """LANES copies of the lane: its slots' pixel fields, its units chained by origin, a FIFO that
    carries the entry's fields to the units after the first, and the slots' running sums."""
    p, w = top.pipeline, top.w
    pixel, asl, sum_record = p.record("pixel"), p.record("asl"), p.record("sum")
    chain = p.units_of("lane")
    first, last = chain[0], chain[-1]
    if any(f.source[0] != last.name for f in sum_record.fields):
        raise ValueError("pipeline top: the running sum must come from the lane's last unit, %s" % last.name)
    i = "    "
    lane_pixel_fields, _ = record_slice(pixel, origins_from(sum((list(u.inputs) for u in chain), []), "pixel"), "")
    later_asl_fields, _ = record_slice(asl, origins_from(sum((list(u.inputs) for u in chain[1:]), []), "asl"), "")
    for u in chain[1:]:
        if origins_from(u.inputs, "pixel"):
            raise ValueError("pipeline top: lane unit %s takes pixel fields; only the lane's first unit can" % u.name)
    pixel_width, entry_width = total(lane_pixel_fields), total(asl.fields)
    w("  genvar lane;")
    w("  generate for (lane = 0; lane < LANES; lane = lane + 1) begin : lanes")
    w("%s// This lane's copies of what every lane takes: its reset and restart, the pixel written into" % i)
    w("%s// a slot, and the item issued (the entry, the slot and its valid), each a cycle late." % i)
    w("%slocalparam [31:0] LANE_WORD = lane;" % i)
    top.reset_copy("lane_reset", indent=i)
    top.copy_register("reg lane_restart;", ["lane_restart <= lanes_restart;"], indent=i)
    top.copy_register("reg slot_write; reg [SLOT_BITS-1:0] slot_write_index; reg [%d:0] slot_write_pixel;" % (pixel_width - 1),
                      ["slot_write <= lane_pixel_write && lane_pixel_lane == LANE_WORD[LANE_BITS-1:0];",
                       "slot_write_index <= lane_pixel_slot;",
                       "slot_write_pixel <= %s;" % pack([dataclasses.replace(f, origin="pixel." + f.name) for f in lane_pixel_fields],
                                                        pixel_slices, "a lane's pixels")], indent=i)
    top.copy_register("reg issue; reg [SLOT_BITS-1:0] issue_index; reg [%d:0] issue_entry;" % (entry_width - 1),
                      ["issue <= advance;", "issue_index <= slot;", "issue_entry <= entry;"], indent=i)
    w("%sreg [%d:0] pixels [0:SLOTS-1];  // %s of each slot's pixel" % (i, pixel_width - 1, ", ".join(f.name for f in lane_pixel_fields)))
    w("%salways @(posedge clk) if (slot_write) pixels[slot_write_index] <= slot_write_pixel;" % i)
    sources = {}
    for u in chain:
        sources.update(top.unit(u.name, u.name, "lane_reset", indent=i))
    w("%swire [%d:0] slot_pixel = pixels[issue_index];" % (i, pixel_width - 1))
    lane_entry = slices("issue_entry", asl.fields, key=lambda f: "asl." + f.name)
    first_sources = dict(lane_entry, **slices("slot_pixel", lane_pixel_fields, key=lambda f: "pixel." + f.name))
    w("%sassign %s_in = %s;" % (i, first.name, pack(first.inputs, first_sources, first.name)))
    w("%sassign %s_in_vld = issue;" % (i, first.name))
    w("%sassign lane_issue[lane] = issue;" % i)
    w("%sassign lane_ready[lane] = %s_in_rdy;" % (i, first.name))
    w("%sassign lane_result[lane] = %s_out_vld;" % (i, last.name))
    w("%swire last_fire = %s_in_vld && %s_in_rdy;" % (i, last.name, last.name))
    later = dict(sources)
    if later_asl_fields:
        top.fifo_wires("entry", total(later_asl_fields), indent=i)
        top.fifo("entry", total(later_asl_fields), "issue",
                 pack([dataclasses.replace(f, origin="asl." + f.name) for f in later_asl_fields], lane_entry, "a lane's entry FIFO"),
                 "last_fire", "lane_reset", indent=i, log2_depth="SLOT_BITS")
        later.update(slices("entry_head", later_asl_fields, key=lambda f: "asl." + f.name))
    w("%sreg [%d:0] sums [0:SLOTS-1];" % (i, total(sum_record.fields) - 1))
    w("%sreg [SLOT_BITS-1:0] issue_slot, result_slot;" % i)
    w("%sreg first_entry;" % i)
    w("%swire [%d:0] sum_in = first_entry ? %d'd0 : sums[issue_slot];" % (i, total(sum_record.fields) - 1, total(sum_record.fields)))
    later.update(slices("sum_in", sum_record.fields, key=lambda f: "sum." + f.name))
    for upstream, downstream in zip(chain[:-1], chain[1:]):
        w("%sassign %s_in = %s;" % (i, downstream.name, pack(downstream.inputs, later, downstream.name)))
        w("%sassign %s_in_vld = %s_out_vld;" % (i, downstream.name, upstream.name))
        w("%sassign %s_out_rdy = %s_in_rdy;" % (i, upstream.name, downstream.name))
    w("%sassign %s_out_rdy = 1'b1;" % (i, last.name))
    w("%s// The output stage reads the sums through this lane's copy of the slot, into a register." % i)
    top.copy_register("reg [SLOT_BITS-1:0] read_slot;", ["read_slot <= out_slot;"], indent=i)
    w("%sreg [%d:0] read_sum;" % (i, total(sum_record.fields) - 1))
    w("%sassign lane_sum[lane] = read_sum;" % i)
    w("%salways @(posedge clk) begin" % i)
    w("%s  read_sum <= sums[read_slot];" % i)
    w("%s  if (%s_out_vld) sums[result_slot] <= %s_out;" % (i, last.name, last.name))
    w("%s  if (lane_reset || lane_restart) begin" % i)
    w("%s    issue_slot <= 0;" % i)
    w("%s    result_slot <= 0;" % i)
    w("%s    first_entry <= 1'b1;" % i)
    w("%s  end else begin" % i)
    w("%s    if (last_fire) begin" % i)
    w("%s      issue_slot <= issue_slot == LAST_SLOT ? 0 : issue_slot + 1'b1;" % i)
    w("%s      if (issue_slot == LAST_SLOT) first_entry <= 1'b0;" % i)
    w("%s    end" % i)
    w("%s    if (%s_out_vld) result_slot <= result_slot == LAST_SLOT ? 0 : result_slot + 1'b1;" % (i, last.name))
    w("%s  end" % i)
    w("%send" % i)
    w("  end endgenerate")
    w()


# The cycles from a pixel's issue in OUTPUT to the output stage's input: a lane's copy of the slot,
# the lane's registered read of its sum, the registered lane multiplexer. hls/pipeline/schedule.h
# counts them (phase last_output), and the output FIFO holds them (scripts/xls_flow.py).
OUTPUT_READ_CYCLES = 3


def output_stage(top):
    """The output stage, shared by the lanes: each pixel's sum and pixel fields, in pixel order.
    A pixel is issued in OUTPUT (out_index) and reaches the stage OUTPUT_READ_CYCLES later: the
    12-lane top's critical path ran from out_index through a lane's sum RAM and the multiplexer of
    the lanes to the stage (1.4 ns of logic, 14.7 of routing, docs/realtime.md)."""
    p, w = top.pipeline, top.w
    output, pixel, sum_record = p.units_of("output")[0], p.record("pixel"), p.record("sum")
    w("  // The output stage, shared by the lanes: the sum and pixel fields of each pixel in pixel order.")
    top.reset_copy("output_reset")
    produced = top.unit(output.name, "output", "output_reset")
    width = total(sum_record.fields)
    fields, _ = record_slice(pixel, origins_from(output.inputs, "pixel"), "")
    pixel_width = total(fields)
    # The output stage runs free (it cannot stall: scripts/flow/xls_units.py codegen_options), and
    # l_sss_out may: its results go into a FIFO, and a pixel is issued only with a credit, one for
    # each place in the FIFO that no pixel already on its way or held there takes.
    depth_bits = top.output_fifo_log2_depth
    w("  // Credits: the output FIFO's places not owed to a pixel on its way to it or held in it.")
    w("  reg [%d:0] output_credit;" % depth_bits)
    w("  wire output_pop = l_sss_out_vld && l_sss_out_rdy;")
    w("  wire output_issue = state == OUTPUT && out_index != group_size && output_credit != 0;")
    w("  always @(posedge clk)")
    w("    if (control_reset) output_credit <= %d'd%d;" % (depth_bits + 1, 1 << depth_bits))
    w("    else output_credit <= output_credit - {%d'd0, output_issue} + {%d'd0, output_pop};" % (depth_bits, depth_bits))
    w("  // kept is final once pass 1 is over, cycles before any OUTPUT: its comparison with zero comes")
    w("  // from a register, not from a 32-bit comparator in front of the lanes' multiplexer.")
    w("  reg asl_empty;")
    w("  always @(posedge clk) asl_empty <= kept == 0;")
    w("  // Issued (cycle 0), each lane's read_slot (1), its read_sum (2), the multiplexed sum (3). The")
    w("  // group's sums and pixels stay until the next group's LOAD, after the last pixel is issued.")
    w("  reg [%d:1] read_valid;" % OUTPUT_READ_CYCLES)
    w("  reg [LANE_BITS-1:0] read_lane [1:2];")
    w("  reg [%d:0] read_pixel [1:%d];" % (pixel_width - 1, OUTPUT_READ_CYCLES))
    w("  reg [%d:0] out_sum;" % (width - 1))
    w("  always @(posedge clk) begin")
    w("    read_valid <= output_reset ? %d'd0 : {read_valid[%d:1], output_issue};" % (OUTPUT_READ_CYCLES, OUTPUT_READ_CYCLES - 1))
    w("    read_lane[1] <= out_lane;")
    w("    read_lane[2] <= read_lane[1];")
    w("    read_pixel[1] <= group_pixels[out_index[INDEX_BITS-1:0]];")
    w("    read_pixel[2] <= read_pixel[1];")
    w("    read_pixel[3] <= read_pixel[2];")
    w("    out_sum <= asl_empty ? %d'd0 : lane_sum[read_lane[2]];" % width)
    w("  end")
    w("  wire [%d:0] out_pixel = read_pixel[%d];" % (pixel_width - 1, OUTPUT_READ_CYCLES))
    sources = dict(slices("out_sum", sum_record.fields, key=lambda f: "sum." + f.name))
    sources.update(slices("out_pixel", fields, key=lambda f: "pixel." + f.name))
    w("  assign output_in = %s;" % pack(output.inputs, sources, output.name))
    w("  assign output_in_vld = read_valid[%d];" % OUTPUT_READ_CYCLES)
    w("`ifndef SYNTHESIS")
    w("  always @(posedge clk)")
    w("    if (!in_reset && output_in_vld && !output_in_rdy) $fatal(1, \"sss_top: the output stage did not take a pixel\");")
    w("`endif")
    l_sss = p.record("l_sss")
    if [f.origin for f in l_sss.fields] != ["%s.%s" % (output.name, f.name) for f in output.outputs]:
        raise ValueError("pipeline top: l_sss must be the outputs of %s in order" % output.name)
    top.fifo_wires("output_results", total(output.outputs))
    top.fifo("output_results", total(output.outputs), "output_out_vld", "output_out", "output_pop", "output_reset",
             log2_depth=depth_bits)
    w("  assign output_out_rdy = 1'b1;")
    w("  assign l_sss_out = output_results_head;")
    w("  assign l_sss_out_vld = !control_reset && !output_results_empty;")
    w()
    return produced


def sequencer(top, pass1_done):
    """The frame's states (hls/pipeline/schedule.h top_phases: PASS1, then per group LOAD,
    FETCH, FETCH_AHEAD, ACCUMULATE, DRAIN, OUTPUT)."""
    w = top.w
    w("  // Sequencing.")
    w("  assign entry_take = state == FETCH_AHEAD || (advance && slot == LAST_SLOT && !on_last_entry);")
    w("  assign entry_read = state == FETCH || entry_take;")
    w("  always @(posedge clk) begin")
    w("    if (control_reset) begin")
    w("      state <= PASS1;")
    w("      pixels_to_load <= pixel_count;")
    for counter in ("stl_accepted", "stl_finished", "kept", "dropped", "pixels_out", "load_index", "out_index",
                    "group_size", "entry_index", "read_index", "slot", "on_last_entry", "group_full"):
        w("      %s <= 0;" % counter)
    w("    end else begin")
    w("      if (stl_fire) stl_accepted <= stl_accepted + 1;")
    w("      if (%s) stl_finished <= stl_finished + 1;" % pass1_done)
    w("      if (asl_write) kept <= kept + 1;")
    w("      if (entry_read) read_index <= read_index + 1'b1;")
    w("      if (%s && keep && kept >= ASL_CAPACITY) dropped <= dropped + 1;" % pass1_done)
    w("      if (l_sss_out_vld && l_sss_out_rdy) pixels_out <= pixels_out + 1;")
    w("      case (state)")
    w("        PASS1: if (stl_finished == stl_count) state <= LOAD;")
    w("        LOAD: begin")
    w("          if (pixel_fire) begin")
    w("            load_index <= load_index + 1;")
    w("            group_full <= load_index + 1 == GROUP;")
    w("            pixels_to_load <= pixels_to_load - 1;")
    w("          end")
    w("          if (group_start) begin")
    w("            group_size <= load_index;")
    w("            read_index <= 0;")
    w("            state <= load_index == 0 ? FINISHED : FETCH;")
    w("          end")
    w("        end")
    w("        FETCH: begin")
    w("          entry_index <= 0;")
    w("          on_last_entry <= kept == 1;")
    w("          slot <= 0;")
    w("          out_index <= 0;")
    w("          state <= FETCH_AHEAD;")
    w("        end")
    w("        FETCH_AHEAD: state <= kept == 0 ? OUTPUT : ACCUMULATE;")
    w("        ACCUMULATE: if (advance) begin")
    w("          slot <= slot == LAST_SLOT ? 0 : slot + 1'b1;")
    w("          if (slot == LAST_SLOT) begin")
    w("            entry_index <= entry_index + 1;")
    w("            on_last_entry <= entry_index + 2 == kept;")
    w("            if (on_last_entry) state <= DRAIN;")
    w("          end")
    w("        end")
    w("        DRAIN: if (lanes_idle) state <= OUTPUT;")
    w("        OUTPUT: begin")
    w("          if (output_issue) out_index <= out_index + 1;")
    w("          if (out_index == group_size) begin")
    w("            load_index <= 0;")
    w("            group_full <= 0;")
    w("            state <= all_pixels_loaded ? FINISHED : LOAD;")
    w("          end")
    w("        end")
    w("        default: ;")
    w("      endcase")
    w("    end")
    w("  end")
    w("endmodule")


def generate_top(pipeline, slots, fifo_log2_depth, output_fifo_log2_depth):
    """The Verilog text of sss_top (the units' modules and hls/rtl are separate files); the
    pass-1 FIFOs 2^fifo_log2_depth deep, the output FIFO 2^output_fifo_log2_depth (at least the
    output stage's latency, for one pixel a cycle)."""
    if slots < 2 or slots & (slots - 1) or pipeline.top.lanes < 1 or pipeline.top.asl_capacity > pipeline.top.asl_depth:
        raise ValueError("pipeline top: lanes %d, slots %d, ASL capacity %d of depth %d"
                         % (pipeline.top.lanes, slots, pipeline.top.asl_capacity, pipeline.top.asl_depth))
    top = Top(pipeline, slots, fifo_log2_depth, output_fifo_log2_depth)
    module_header(top)
    pass1_done = pass1(top)
    asl_ram(top)
    pixel_slices = group_indexing(top)
    lanes(top, pixel_slices)
    output_stage(top)
    sequencer(top, pass1_done)
    return "\n".join(top.lines) + "\n"
