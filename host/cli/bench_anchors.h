// The anchors of `sss bench`: what this machine does with float mode's pass-2 work when it is
// written as plain loops rather than through the kernels - the same pixels, ASL entries, Rd table
// words and operations (distance, square root, table address, three multiply-adds per pair),
// on the same threads. Float mode is judged against them, measured in the same run.
#pragma once

#include "host/scene/frame.h"

#include <nlohmann/json.hpp>

namespace sss {

// Times (best of `repeats`) of float pass 2 through the kernel on SIMD registers and a pixel at a
// time, of a plain scalar loop over array-of-structures records, and of a plain
// structure-of-arrays loop the compiler vectorises itself; the pairs each evaluates; and whether
// each anchor's sums, through the kernel's output stage, have float mode's bits (the anchors do
// the same work). The scene must use the table's radius mapping without interpolation.
nlohmann::json measure_pass2_anchors(const PreparedFrame& frame, int repeats);

}  // namespace sss
