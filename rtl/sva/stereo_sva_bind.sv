// SPDX-License-Identifier: Apache-2.0
// Attaches the checkers of rtl/sva/ to every instance of their stages. Only the Verilated
// regression builds compile rtl/sva/ (sim/verilator/CMakeLists.txt, GLASSES_RTL_SVA_SOURCES);
// yosys (scripts/synth.sh), iverilog (scripts/lint-rtl.sh) and the speed build never see it.
bind stereo_top stereo_top_sva #(.D(D)) u_top_sva (
  .clk_i, .rst_ni, .in_valid_i, .in_ready_o, .in_left_i, .in_right_i, .in_sof_i, .in_eol_i,
  .out_valid_o, .out_ready_i, .out_data_o, .out_sof_o, .out_eol_o, .cfg_q, .run_q, .input_step,
  .start, .take, .set_trunc, .push, .pos_m, .fifo_sof(u_output.sof_i), .fifo_eol(u_output.eol_i)
);

bind stereo_output stereo_output_sva u_output_sva (
  .clk_i, .rst_ni, .clr_i, .push_i, .word_i, .sof_i, .eol_i, .room_o, .valid_o, .ready_i, .data_o,
  .sof_o, .eol_o, .cnt_q
);

// The stages have no reset port: the checkers take stereo_top's (they disarm until a frame start).
bind stereo_census stereo_pos_sva u_pos_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i, .clr_i, .cfg_i, .pos_o
);
// The folded stages' token streams (one token per tick; F = 1: the positions per step).
bind stereo_costs stereo_tok_sva #(.F(F)) u_pos_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i, .clr_i, .cfg_i(stereo_top.cfg_q), .pos_o, .grp_o
);
bind stereo_aggregate stereo_tok_sva #(.F(F)) u_pos_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i, .clr_i, .cfg_i, .pos_o, .grp_o
);
// select's outputs advance per pixel (px: the tick of the pixel's last group).
bind stereo_select stereo_pos_sva u_pos_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i(px), .clr_i(px_clr), .cfg_i, .pos_o
);
bind stereo_subpixel stereo_pos_sva u_pos_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i, .clr_i, .cfg_i, .pos_o
);
bind stereo_median stereo_pos_sva u_pos_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i, .clr_i, .cfg_i, .pos_o
);

bind stereo_select stereo_select_sva #(.D(D), .F(F)) u_select_sva (
  .clk_i, .rst_ni(stereo_top.rst_ni), .en_i, .px, .sum_i, .pos_i, .grp_i, .ch_v, .ch_d, .dstar_l,
  .rec
);
