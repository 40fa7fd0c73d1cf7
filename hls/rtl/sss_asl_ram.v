// The Adaptive Sampling List: a simple dual-port RAM, written in pass 1 (one port), read in pass 2
// with a registered read (the other), so that synthesis maps it to block RAM.
module sss_asl_ram #(parameter WIDTH = 1, parameter DEPTH = 2048, parameter ADDRESS_BITS = 11) (
  input wire clk,
  input wire write, input wire [ADDRESS_BITS-1:0] write_address, input wire [WIDTH-1:0] write_data,
  input wire read, input wire [ADDRESS_BITS-1:0] read_address, output reg [WIDTH-1:0] read_data
);
  reg [WIDTH-1:0] words [0:DEPTH-1];
  always @(posedge clk) begin
    if (write) words[write_address] <= write_data;
    if (read) read_data <= words[read_address];
  end
endmodule
