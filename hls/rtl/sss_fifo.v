// A first-in first-out buffer with a combinational head (small: LUT RAM). Used by sss_top to carry
// a record's other fields past a unit, and in each lane to carry an ASL entry's fields to the MAC.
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
`ifndef SYNTHESIS
  // Where the top relies on a FIFO's depth rather than its full flag (pass 1), an overflow is a
  // design error: stop the simulation rather than lose an item. Checked once the FIFO has been
  // reset: sss_top resets it from a copy of rst a cycle late, and from random initial values its
  // pointers and pushes are arbitrary until then.
  reg was_reset = 1'b0;
  always @(posedge clk) if (rst) was_reset <= 1'b1;
  always @(posedge clk)
    if (was_reset && !rst && push && full && !pop) $fatal(1, "sss_fifo %m: push into a full FIFO");
`endif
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
