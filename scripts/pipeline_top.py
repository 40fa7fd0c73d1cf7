"""The whole-pipeline top level (module sss_top), generated from the units' port lists.

The top is structural: it adds only what lies between the units - FIFOs that carry a record's
other fields past a unit, the ASL memory, counters and the frame's sequencing. Every arithmetic
operation stays in the XLS-generated units, so there is no second copy of any kernel here.

  pass 1:  stl_in -> sampler -> compactor -> ASL memory (write enable = keep and room, as in
           hls/kernels/compactor.h: the first `capacity` survivors are kept, the rest counted)
  pass 2:  pixel_in -> groups of LANES x SLOTS pixels; the ASL is read entry by entry, each
           entry broadcast to every lane; a lane is accumulator_distance -> rd_rom_address ->
           rd_rom_table -> accumulator_mac, and B of a pixel loops back from the MAC's output.
           The loop is SLOTS items long (SLOTS >= the lane's latency), so a lane interleaves
           SLOTS pixels and still takes one item a cycle; each pixel sums the entries in ASL
           order, as the C-simulation does. Then the shared accumulator_output stage scales each
           pixel's B into l_sss_out, in pixel order.

Frame protocol: after reset, hold stl_count and pixel_count; stream stl_count records into
stl_in, then pixel_count records into pixel_in (accepted once pass 1 is over); pixel_count
records leave l_sss_out; `done` rises after the last. A new frame starts with a reset.
"""
import json
import os
import subprocess


# Field lists, as in the units' vectors files: [(name, width)], element 0 in the top bits.
STL_FIELDS = ("x", "y", "z", "nx", "ny", "nz", "area")  # then the visibility words
PIXEL_FIELDS = ("x", "y", "z", "cos_phi")
LANE_CHAIN = ("accumulator_distance", "rd_rom_address", "rd_rom_table", "accumulator_mac")


def total(fields):
    return sum(w for _, w in fields)


def slices(bus, fields):
    """{name: Verilog slice of `bus`} for a packed record."""
    out, hi = {}, total(fields) - 1
    for name, width in fields:
        out[name] = "%s[%d:%d]" % (bus, hi, hi - width + 1)
        hi -= width
    return out


def fit(expression, have, want, what):
    """Zero-extends an unsigned field to the width its consumer declares; never narrows."""
    if have == want:
        return expression
    if have > want:
        raise ValueError("pipeline top: %s is %d bits but its consumer takes %d" % (what, have, want))
    return "{%d'b0, %s}" % (want - have, expression)


def pack(fields, sources, widths, unit):
    """The concatenation feeding `unit`'s input record from named sources."""
    parts = []
    for name, width in fields:
        if name not in sources:
            raise ValueError("pipeline top: no source for input '%s' of %s" % (name, unit))
        parts.append(fit(sources[name], widths[name], width, "%s.%s" % (unit, name)))
    return "{" + ", ".join(parts) + "}"


def clog2(n):
    return max(1, (n - 1).bit_length())


FIFO_MODULE = """// A first-in first-out buffer with a combinational head (small: LUT RAM).
module sss_fifo #(parameter WIDTH = 1, parameter LOG2_DEPTH = 4) (
  input wire clk, input wire rst,
  input wire push, input wire [WIDTH-1:0] push_data,
  input wire pop, output wire [WIDTH-1:0] head,
  output wire full, output wire empty
);
  reg [WIDTH-1:0] storage [0:(1 << LOG2_DEPTH) - 1];
  reg [LOG2_DEPTH:0] write_ptr, read_ptr;
  assign head = storage[read_ptr[LOG2_DEPTH-1:0]];
  assign empty = write_ptr == read_ptr;
  assign full = write_ptr == {~read_ptr[LOG2_DEPTH], read_ptr[LOG2_DEPTH-1:0]};
  always @(posedge clk) begin
    if (push) storage[write_ptr[LOG2_DEPTH-1:0]] <= push_data;
    if (rst) begin
      write_ptr <= 0;
      read_ptr <= 0;
    end else begin
      if (push) write_ptr <= write_ptr + 1'b1;
      if (pop) read_ptr <= read_ptr + 1'b1;
    end
  end
endmodule
"""
import json
import os
import subprocess



def generate_top(units, lanes, slots, asl_depth, asl_capacity, fifo_log2_depth):
    """units: {name: {"inputs": [(n, w)], "outputs": [(n, w)]}} of the seven units.
    Returns the Verilog text of sss_top (the units' modules are separate files)."""
    if slots < 2 or slots & (slots - 1) or lanes < 1 or asl_capacity > asl_depth:
        raise ValueError("pipeline top: lanes %d, slots %d, ASL capacity %d of depth %d" % (lanes, slots, asl_capacity, asl_depth))
    ins = {n: u["inputs"] for n, u in units.items()}
    outs = {n: u["outputs"] for n, u in units.items()}
    sampler_in, compactor_in = ins["sampler"], ins["compactor"]
    visibility = [f for f in sampler_in if f[0].startswith("visibility")]
    stl = [(n, dict(sampler_in + compactor_in)[n]) for n in STL_FIELDS] + visibility
    pixel = [(n, dict(ins["accumulator_distance"] + ins["accumulator_output"])[n]) for n in PIXEL_FIELDS]
    position = [f for f in stl if f[0] in ("x", "y", "z")]
    flux = [f for f in outs["compactor"] if f[0].startswith("flux")]
    asl_word = position + flux
    b_fields = outs["accumulator_mac"]
    out_fields = outs["accumulator_output"]
    slot_bits, lane_bits = clog2(slots), clog2(lanes)
    group = lanes * slots
    asl_bits = clog2(asl_depth)
    v = []
    w = v.append
    w("// Generated by scripts/pipeline_top.py: the whole pipeline of %d lane(s) x %d slot(s), an ASL of"
      % (lanes, slots))
    w("// %d words (capacity %d). Structural only: the arithmetic is in the XLS-generated units." % (asl_depth, asl_capacity))
    w("module sss_top(")
    w("  input wire clk,")
    w("  input wire rst,")
    w("  input wire [31:0] stl_count,")
    w("  input wire [31:0] pixel_count,")
    w("  input wire [%d:0] stl_in," % (total(stl) - 1))
    w("  input wire stl_in_vld,")
    w("  output wire stl_in_rdy,")
    w("  input wire [%d:0] pixel_in," % (total(pixel) - 1))
    w("  input wire pixel_in_vld,")
    w("  output wire pixel_in_rdy,")
    w("  output wire [%d:0] l_sss_out," % (total(out_fields) - 1))
    w("  output wire l_sss_out_vld,")
    w("  input wire l_sss_out_rdy,")
    w("  output wire [31:0] asl_count,")
    w("  output wire [31:0] asl_overflow,")
    w("  output wire done")
    w(");")
    w("  localparam [2:0] PASS1 = 3'd0, LOAD = 3'd1, FETCH = 3'd2, ACCUMULATE = 3'd3, DRAIN = 3'd4, OUTPUT = 3'd5, FINISHED = 3'd6;")
    w("  localparam [31:0] ASL_CAPACITY = 32'd%d;" % asl_capacity)
    w("  localparam [%d:0] LAST_SLOT = %d'd%d;" % (slot_bits - 1, slot_bits, slots - 1))
    w("  localparam [31:0] GROUP = 32'd%d;" % group)
    w("  reg [2:0] state;")
    w("  reg [31:0] stl_accepted, stl_finished, kept, dropped, pixels_loaded, pixels_out, group_size, load_index, out_index;")
    w("  assign asl_count = kept;")
    w("  assign asl_overflow = dropped;")
    w("  assign done = state == FINISHED && pixels_out == pixel_count;")
    w("")

    def unit_wires(name, instance):
        w("  wire [%d:0] %s_in;" % (total(ins[name]) - 1, instance))
        w("  wire %s_in_vld, %s_in_rdy;" % (instance, instance))
        w("  wire [%d:0] %s_out;" % (total(outs[name]) - 1, instance))
        w("  wire %s_out_vld, %s_out_rdy;" % (instance, instance))
        w("  %s %s_unit(.clk(clk), .rst(rst), .%s_in(%s_in), .%s_in_vld(%s_in_vld), .%s_in_rdy(%s_in_rdy),"
          % (name, instance, name, instance, name, instance, name, instance))
        w("    .%s_out(%s_out), .%s_out_vld(%s_out_vld), .%s_out_rdy(%s_out_rdy));"
          % (name, instance, name, instance, name, instance))

    # ---- pass 1 --------------------------------------------------------------------------------
    w("  // Pass 1. FIFO `pending` carries each STL record's position and area past the sampler,")
    w("  // FIFO `kept_position` its position past the compactor, to the ASL write.")
    stl_f = slices("stl_in", stl)
    unit_wires("sampler", "sampler")
    w("  wire pending_full, pending_empty, position_full, position_empty;")
    pending = position + [f for f in stl if f[0] == "area"]
    w("  wire [%d:0] pending_head;" % (total(pending) - 1))
    w("  wire [%d:0] position_head;" % (total(position) - 1))
    w("  wire stl_more = state == PASS1 && stl_accepted != stl_count;")
    w("  assign sampler_in = %s;" % pack(sampler_in, stl_f, dict(stl), "sampler"))
    w("  assign sampler_in_vld = stl_more && stl_in_vld && !pending_full;")
    w("  assign stl_in_rdy = stl_more && sampler_in_rdy && !pending_full;")
    w("  wire stl_fire = stl_in_vld && stl_in_rdy;")
    w("  sss_fifo #(.WIDTH(%d), .LOG2_DEPTH(%d)) pending_fifo(.clk(clk), .rst(rst), .push(stl_fire)," % (total(pending), fifo_log2_depth))
    w("    .push_data({%s}), .pop(compactor_in_fire), .head(pending_head), .full(pending_full), .empty(pending_empty));"
      % ", ".join(stl_f[n] for n, _ in pending))
    unit_wires("compactor", "compactor")
    sources = dict(slices("pending_head", pending))
    sources.update(slices("sampler_out", outs["sampler"]))
    widths = dict(pending + outs["sampler"])
    w("  assign compactor_in = %s;" % pack(compactor_in, sources, widths, "compactor"))
    w("  assign compactor_in_vld = sampler_out_vld && !position_full;")
    w("  assign sampler_out_rdy = compactor_in_rdy && !position_full;")
    w("  wire compactor_in_fire = compactor_in_vld && compactor_in_rdy;")
    w("  sss_fifo #(.WIDTH(%d), .LOG2_DEPTH(%d)) position_fifo(.clk(clk), .rst(rst), .push(compactor_in_fire),"
      % (total(position), fifo_log2_depth))
    w("    .push_data(pending_head[%d:%d]), .pop(compactor_out_vld), .head(position_head), .full(position_full), .empty(position_empty));"
      % (total(pending) - 1, total(pending) - total(position)))
    w("  assign compactor_out_rdy = 1'b1;")
    cout = slices("compactor_out", outs["compactor"])
    w("  wire keep = %s;" % cout["keep"])
    w("  wire asl_write = compactor_out_vld && keep && kept < ASL_CAPACITY;")
    w("")
    # ---- the ASL memory ------------------------------------------------------------------------
    w("  // The ASL: a simple dual-port RAM (written in pass 1, read in pass 2; registered read).")
    w("  reg [%d:0] asl_memory [0:%d];" % (total(asl_word) - 1, asl_depth - 1))
    w("  reg [%d:0] entry;" % (total(asl_word) - 1))
    w("  reg [31:0] entry_index;")
    w("  wire entry_read;")
    w("  wire [31:0] entry_read_index;")
    w("  always @(posedge clk) begin")
    w("    if (asl_write) asl_memory[kept[%d:0]] <= {position_head, %s};" % (asl_bits - 1, ", ".join(cout[n] for n, _ in flux)))
    w("    if (entry_read) entry <= asl_memory[entry_read_index[%d:0]];" % (asl_bits - 1))
    w("  end")
    entry_f = slices("entry", asl_word)
    w("")
    # ---- pass 2: the lanes ---------------------------------------------------------------------
    w("  // Pass 2. Slot s of lane l holds pixel l * %d + s of the group; `slot` is the slot being issued." % slots)
    w("  reg [%d:0] slot;" % (slot_bits - 1))
    w("  // Each lane takes the item (its slot's pixel against the current entry) in its own cycle:")
    w("  // a valid never waits for a ready. The item advances once every lane has taken it.")
    w("  wire [%d:0] lane_fire;" % (lanes - 1))
    w("  reg [%d:0] lane_taken;" % (lanes - 1))
    w("  wire advance = state == ACCUMULATE && &(lane_taken | lane_fire);")
    w("  always @(posedge clk) lane_taken <= rst || advance ? %d'd0 : lane_taken | lane_fire;" % lanes)
    w("  wire [%d:0] lane_idle;" % (lanes - 1))
    w("  wire [%d:0] lane_b [0:%d];" % (total(b_fields) - 1, lanes - 1))
    # SLOTS is a power of two: an index within the group splits into lane (high bits) and slot.
    index_bits = clog2(group)
    for name in ("load", "out"):
        w("  wire [%d:0] %s_lane = %s_index[%d:%d];" % (lane_bits - 1, name, name, slot_bits + lane_bits - 1, slot_bits))
        w("  wire [%d:0] %s_slot = %s_index[%d:0];" % (slot_bits - 1, name, name, slot_bits - 1))
    w("  assign pixel_in_rdy = state == LOAD && load_index != GROUP && pixels_loaded != pixel_count;")
    w("  wire pixel_fire = pixel_in_vld && pixel_in_rdy;")
    w("  wire group_start = state == LOAD && (load_index == GROUP || pixels_loaded == pixel_count);")
    w("  reg [%d:0] cos_phi [0:%d];" % (dict(pixel)["cos_phi"] - 1, group - 1))
    w("  always @(posedge clk) if (pixel_fire) cos_phi[load_index[%d:0]] <= %s;"
      % (index_bits - 1, slices("pixel_in", pixel)["cos_phi"]))
    pixel_position = [f for f in pixel if f[0] in ("x", "y", "z")]
    for lane in range(lanes):
        p = "lane%d_" % lane
        w("")
        w("  // Lane %d." % lane)
        w("  reg [%d:0] %sposition [0:%d];" % (total(pixel_position) - 1, p, slots - 1))
        w("  always @(posedge clk) if (pixel_fire && load_lane == %d'd%d) %sposition[load_slot] <= pixel_in[%d:%d];"
          % (lane_bits, lane, p, total(pixel) - 1, total(pixel) - total(pixel_position)))
        w("  reg [%d:0] %scredit;" % (slot_bits, p))
        w("  assign lane_idle[%d] = %scredit == %d'd%d;" % (lane, p, slot_bits + 1, slots))
        for name in LANE_CHAIN:
            unit_wires(name, p + name)
        # distance: the pixel in this slot against the broadcast entry.
        w("  wire [%d:0] %sslot_position = %sposition[slot];" % (total(pixel_position) - 1, p, p))
        sources = dict(slices(p + "slot_position", pixel_position))
        sources.update({"ex": entry_f["x"], "ey": entry_f["y"], "ez": entry_f["z"]})
        widths = dict(pixel_position + [("e" + name, width) for name, width in position])
        w("  assign %saccumulator_distance_in = %s;" % (p, pack(ins["accumulator_distance"], sources, widths, "accumulator_distance")))
        w("  assign %saccumulator_distance_in_vld = state == ACCUMULATE && !lane_taken[%d] && %scredit != 0;" % (p, lane, p))
        w("  wire %sissue = %saccumulator_distance_in_vld && %saccumulator_distance_in_rdy;" % (p, p, p))
        w("  assign lane_fire[%d] = %sissue;" % (lane, p))
        # The units of the chain, output to input by field name.
        for upstream, downstream in zip(LANE_CHAIN[:2], LANE_CHAIN[1:3]):
            w("  assign %s%s_in = %s;" % (p, downstream, pack(ins[downstream], slices(p + upstream + "_out", outs[upstream]),
                                                             dict(outs[upstream]), downstream)))
            w("  assign %s%s_in_vld = %s%s_out_vld;" % (p, downstream, p, upstream))
            w("  assign %s%s_out_rdy = %s%s_in_rdy;" % (p, upstream, p, downstream))
        # The MAC: B of the slot (zero for the group's first entry), the entry's flux (carried in
        # a FIFO from the issue), and the Rd words.
        w("  wire %sflux_full, %sflux_empty;" % (p, p))
        w("  wire [%d:0] %sflux_head;" % (total(flux) - 1, p))
        w("  wire %smac_fire = %saccumulator_mac_in_vld && %saccumulator_mac_in_rdy;" % (p, p, p))
        w("  sss_fifo #(.WIDTH(%d), .LOG2_DEPTH(%d)) %sflux_fifo(.clk(clk), .rst(rst), .push(%sissue)," % (total(flux), slot_bits, p, p))
        w("    .push_data({%s}), .pop(%smac_fire), .head(%sflux_head), .full(%sflux_full), .empty(%sflux_empty));"
          % (", ".join(entry_f[n] for n, _ in flux), p, p, p, p))
        w("  reg [%d:0] %sb [0:%d];" % (total(b_fields) - 1, p, slots - 1))
        w("  reg [%d:0] %smac_slot, %sresult_slot;" % (slot_bits - 1, p, p))
        w("  reg %sfirst_entry;" % p)
        w("  wire [%d:0] %sb_in = %sfirst_entry ? %d'd0 : %sb[%smac_slot];" % (total(b_fields) - 1, p, p, total(b_fields), p, p))
        sources = dict(slices(p + "b_in", b_fields))
        sources.update(slices(p + "flux_head", flux))
        sources.update(slices(p + "rd_rom_table_out", outs["rd_rom_table"]))
        widths = dict(b_fields + flux + outs["rd_rom_table"])
        w("  assign %saccumulator_mac_in = %s;" % (p, pack(ins["accumulator_mac"], sources, widths, "accumulator_mac")))
        w("  assign %saccumulator_mac_in_vld = %srd_rom_table_out_vld;" % (p, p))
        w("  assign %srd_rom_table_out_rdy = %saccumulator_mac_in_rdy;" % (p, p))
        w("  assign %saccumulator_mac_out_rdy = 1'b1;" % p)
        w("  assign lane_b[%d] = %sb[out_slot];" % (lane, p))
        w("  always @(posedge clk) begin")
        w("    if (%saccumulator_mac_out_vld) %sb[%sresult_slot] <= %saccumulator_mac_out;" % (p, p, p, p))
        w("    if (rst || group_start) begin")
        w("      %scredit <= %d'd%d;" % (p, slot_bits + 1, slots))
        w("      %smac_slot <= 0;" % p)
        w("      %sresult_slot <= 0;" % p)
        w("      %sfirst_entry <= 1'b1;" % p)
        w("    end else begin")
        w("      %scredit <= %scredit - {%d'd0, %sissue} + {%d'd0, %saccumulator_mac_out_vld};" % (p, p, slot_bits, p, slot_bits, p))
        w("      if (%smac_fire) begin" % p)
        w("        %smac_slot <= %smac_slot == LAST_SLOT ? 0 : %smac_slot + 1'b1;" % (p, p, p))
        w("        if (%smac_slot == LAST_SLOT) %sfirst_entry <= 1'b0;" % (p, p))
        w("      end")
        w("      if (%saccumulator_mac_out_vld) %sresult_slot <= %sresult_slot == LAST_SLOT ? 0 : %sresult_slot + 1'b1;"
          % (p, p, p, p))
        w("    end")
        w("  end")
    # ---- the output stage ----------------------------------------------------------------------
    w("")
    w("  // The output stage, shared by the lanes: B and cos phi of each pixel in pixel order.")
    unit_wires("accumulator_output", "output")
    w("  wire [%d:0] out_b = kept == 0 ? %d'd0 : lane_b[out_lane];" % (total(b_fields) - 1, total(b_fields)))
    sources = dict(slices("out_b", b_fields))
    sources["cos_phi"] = "cos_phi[out_index[%d:0]]" % (index_bits - 1)
    widths = dict(b_fields + pixel)
    w("  assign output_in = %s;" % pack(ins["accumulator_output"], sources, widths, "accumulator_output"))
    w("  assign output_in_vld = state == OUTPUT && out_index != group_size;")
    w("  wire output_fire = output_in_vld && output_in_rdy;")
    w("  assign l_sss_out = output_out;")
    w("  assign l_sss_out_vld = output_out_vld;")
    w("  assign output_out_rdy = l_sss_out_rdy;")
    w("")
    # ---- sequencing ----------------------------------------------------------------------------
    w("  assign entry_read = (state == FETCH && kept != 0) || (advance && slot == LAST_SLOT && entry_index + 1 != kept);")
    w("  assign entry_read_index = state == FETCH ? 32'd0 : entry_index + 1;")
    w("  always @(posedge clk) begin")
    w("    if (rst) begin")
    w("      state <= PASS1;")
    w("      stl_accepted <= 0;")
    w("      stl_finished <= 0;")
    w("      kept <= 0;")
    w("      dropped <= 0;")
    w("      pixels_loaded <= 0;")
    w("      pixels_out <= 0;")
    w("      load_index <= 0;")
    w("      out_index <= 0;")
    w("      group_size <= 0;")
    w("      entry_index <= 0;")
    w("      slot <= 0;")
    w("    end else begin")
    w("      if (stl_fire) stl_accepted <= stl_accepted + 1;")
    w("      if (compactor_out_vld) stl_finished <= stl_finished + 1;")
    w("      if (asl_write) kept <= kept + 1;")
    w("      if (compactor_out_vld && keep && kept >= ASL_CAPACITY) dropped <= dropped + 1;")
    w("      if (l_sss_out_vld && l_sss_out_rdy) pixels_out <= pixels_out + 1;")
    w("      case (state)")
    w("        PASS1: if (stl_finished == stl_count) state <= LOAD;")
    w("        LOAD: begin")
    w("          if (pixel_fire) begin")
    w("            load_index <= load_index + 1;")
    w("            pixels_loaded <= pixels_loaded + 1;")
    w("          end")
    w("          if (group_start) begin")
    w("            group_size <= load_index;")
    w("            state <= load_index == 0 ? FINISHED : FETCH;")
    w("          end")
    w("        end")
    w("        FETCH: begin")
    w("          entry_index <= 0;")
    w("          slot <= 0;")
    w("          state <= kept == 0 ? OUTPUT : ACCUMULATE;")
    w("          out_index <= 0;")
    w("        end")
    w("        ACCUMULATE: if (advance) begin")
    w("          slot <= slot == LAST_SLOT ? 0 : slot + 1'b1;")
    w("          if (slot == LAST_SLOT) begin")
    w("            entry_index <= entry_index + 1;")
    w("            if (entry_index + 1 == kept) state <= DRAIN;")
    w("          end")
    w("        end")
    w("        DRAIN: if (&lane_idle) state <= OUTPUT;")
    w("        OUTPUT: begin")
    w("          if (output_fire) out_index <= out_index + 1;")
    w("          if (out_index == group_size) begin")
    w("            load_index <= 0;")
    w("            state <= pixels_loaded == pixel_count ? FINISHED : LOAD;")
    w("          end")
    w("        end")
    w("        default: ;")
    w("      endcase")
    w("    end")
    w("  end")
    w("endmodule")
    return "\n".join(v) + "\n", {"stl": stl, "pixel": pixel, "out": out_fields}


def read_stream(golden_dir, manifest, name):
    stream = manifest["streams"][name]
    with open(os.path.join(golden_dir, stream["file"])) as f:
        return [line.split() for line in f if line.strip()]


def write_frame_file(golden_dir, ports, path):
    """The frame of a `render --mode fixed --dump-vectors` dump, in top_tb's format: STL records
    with their visibility words, pixel records, and the C-simulation's L_sss."""
    manifest = json.load(open(os.path.join(golden_dir, "manifest.json")))
    stl, visibility = read_stream(golden_dir, manifest, "sampler_in"), read_stream(golden_dir, manifest, "sampler_visibility")
    pixels, expected = read_stream(golden_dir, manifest, "accumulator_in"), read_stream(golden_dir, manifest, "accumulator_out")
    words = len([f for f in ports["stl"] if f[0].startswith("visibility")])
    if len(visibility) != words * len(stl):
        raise ValueError("%s: %d visibility words for %d STL records of %d words each" % (golden_dir, len(visibility), len(stl), words))
    for label, fields in (("stl", ports["stl"][:len(STL_FIELDS)]), ("pixel", ports["pixel"]), ("out", ports["out"])):
        stream = {"stl": "sampler_in", "pixel": "accumulator_in", "out": "accumulator_out"}[label]
        dumped = [(f["name"], f.get("width")) for f in manifest["streams"][stream]["fields"]]
        if manifest["streams"][stream]["records"] and dumped != list(fields):
            raise ValueError("%s: stream %s has fields %s, the top expects %s" % (golden_dir, stream, dumped, list(fields)))
    with open(path, "w") as f:
        for label in ("stl", "pixel", "out"):
            f.write(label + " " + " ".join(str(w) for _, w in ports[label]) + "\n")
        f.write("counts %d %d %d\n" % (len(stl), len(pixels), manifest["notes"]["asl_count"]))
        for i, row in enumerate(stl):
            f.write(" ".join(row + [v[0] for v in visibility[i * words:(i + 1) * words]]) + "\n")
        for row in pixels + expected:
            f.write(" ".join(row) + "\n")
    return {"stl": len(stl), "pixels": len(pixels), "asl_count": manifest["notes"]["asl_count"],
            "asl_overflow": manifest["notes"]["asl_overflow"]}


TOP_TESTBENCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "testbench", "cosim", "top_tb.cpp")


def build_bench(verilog_paths, work):
    """Verilator model of sss_top and its units, with top_tb.cpp; returns the binary."""
    os.makedirs(work, exist_ok=True)
    build = subprocess.run(["verilator", "--cc", "--exe", "--build", "-j", "2", "-O3", "-Wall", "-Wno-UNUSEDSIGNAL",
                            "--top-module", "sss_top", "--Mdir", os.path.join(work, "obj"), "-o", "top_tb",
                            "-CFLAGS", "-O1"] + [os.path.abspath(p) for p in verilog_paths] + [os.path.abspath(TOP_TESTBENCH)],
                           capture_output=True, text=True)
    if build.returncode != 0:
        raise RuntimeError("verilator build of sss_top failed: %s" % (build.stderr or build.stdout)[-2000:])
    return os.path.join(work, "obj", "top_tb")


def run_bench(binary, frame_file, p_valid, p_ready, seed, reset_cycle, output="-"):
    run = subprocess.run([binary, frame_file, str(p_valid), str(p_ready), str(seed), str(reset_cycle), output],
                         capture_output=True, text=True)
    try:
        result = json.loads(run.stdout.strip().splitlines()[-1])
    except (IndexError, ValueError):
        raise RuntimeError("top co-simulation printed no result: %s" % run.stderr[-1000:])
    result["messages"] = run.stderr.strip().splitlines()[:10]
    return result
