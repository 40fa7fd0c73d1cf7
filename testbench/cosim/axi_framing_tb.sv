// The AXI4-Stream wrapper's framing check (scripts/flow/axi_stream.py): framing_error rises when an
// input's tlast comes before or after the record the frame's count makes the last, stays low when
// it comes on that record, and a reset clears it. The frame co-simulation (top_tb.cpp
// -DTB_AXI_STREAM) only ever drives a right tlast, so this is where a wrong one is tried.
// Built with verilator --binary --timing and the tdata widths as -GSTL_BITS=.. -GPIXEL_BITS=..
// -GL_SSS_BITS=.. (check_axi_stream.sh); prints "axi_framing_tb: passed" or stops with an error.
module axi_framing_tb #(parameter STL_BITS = 8, PIXEL_BITS = 8, L_SSS_BITS = 8);
  reg aclk = 1'b0, aresetn = 1'b0;
  always #5 aclk <= !aclk;
  reg [31:0] stl_count = 32'd3, pixel_count = 32'd2;
  reg [STL_BITS-1:0] stl_tdata = '0;
  reg [PIXEL_BITS-1:0] pixel_tdata = '0;
  reg stl_tvalid = 1'b0, stl_tlast = 1'b0, pixel_tvalid = 1'b0, pixel_tlast = 1'b0;
  wire stl_tready, pixel_tready, l_sss_tvalid, l_sss_tlast, done, framing_error;
  wire [L_SSS_BITS-1:0] l_sss_tdata;
  wire [31:0] asl_count, asl_overflow;
  sss_top_axis dut(.aclk(aclk), .aresetn(aresetn), .stl_count(stl_count), .pixel_count(pixel_count),
    .s_axis_stl_tdata(stl_tdata), .s_axis_stl_tvalid(stl_tvalid), .s_axis_stl_tready(stl_tready), .s_axis_stl_tlast(stl_tlast),
    .s_axis_pixel_tdata(pixel_tdata), .s_axis_pixel_tvalid(pixel_tvalid), .s_axis_pixel_tready(pixel_tready),
    .s_axis_pixel_tlast(pixel_tlast), .m_axis_l_sss_tdata(l_sss_tdata), .m_axis_l_sss_tvalid(l_sss_tvalid),
    .m_axis_l_sss_tready(1'b1), .m_axis_l_sss_tlast(l_sss_tlast), .asl_count(asl_count), .asl_overflow(asl_overflow),
    .done(done), .framing_error(framing_error));

  // Inputs change at the falling edge; a ready seen then is the one the next rising edge takes.
  task automatic reset_frame();
    @(negedge aclk);
    aresetn = 1'b0;
    repeat (3) @(negedge aclk);
    aresetn = 1'b1;
  endtask
  task automatic send_stl(input bit last);
    int waited;
    waited = 0;
    @(negedge aclk);
    stl_tvalid = 1'b1;
    stl_tlast = last;
    #1;
    while (!stl_tready) begin
      waited = waited + 1;
      if (waited > 1000) $fatal(1, "axi_framing_tb: s_axis_stl_tready stayed low");
      @(negedge aclk);
      #1;
    end
    @(negedge aclk);
    stl_tvalid = 1'b0;
  endtask
  task automatic send_pixel(input bit last);
    int waited;
    waited = 0;
    @(negedge aclk);
    pixel_tvalid = 1'b1;
    pixel_tlast = last;
    #1;
    while (!pixel_tready) begin
      waited = waited + 1;
      if (waited > 1000) $fatal(1, "axi_framing_tb: s_axis_pixel_tready stayed low");
      @(negedge aclk);
      #1;
    end
    @(negedge aclk);
    pixel_tvalid = 1'b0;
  endtask
  task automatic expect_error(input bit expected, input string what);
    @(negedge aclk);
    if (framing_error !== expected) $fatal(1, "axi_framing_tb: %s: framing_error is %b", what, framing_error);
  endtask

  initial begin
    reset_frame();
    send_stl(1'b1);  // the first of 3 with tlast: early
    expect_error(1'b1, "tlast on STL record 1 of 3");
    reset_frame();
    expect_error(1'b0, "after a reset");
    send_stl(1'b0);
    send_stl(1'b0);
    send_stl(1'b1);  // tlast on the last of 3
    expect_error(1'b0, "tlast on STL record 3 of 3");
    send_pixel(1'b0);
    send_pixel(1'b1);  // tlast on the last of 2
    expect_error(1'b0, "tlast on pixel 2 of 2");
    reset_frame();
    repeat (3) send_stl(1'b0);  // no tlast on the last STL record: late
    expect_error(1'b1, "no tlast on STL record 3 of 3");
    reset_frame();
    send_stl(1'b0);
    send_stl(1'b0);
    send_stl(1'b1);
    send_pixel(1'b1);  // the first of 2 with tlast: early
    expect_error(1'b1, "tlast on pixel 1 of 2");
    $display("axi_framing_tb: passed");
    $finish;
  end
endmodule
