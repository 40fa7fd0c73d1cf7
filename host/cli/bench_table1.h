// The paper's Table 1 in its own layout (`sss bench --table1`): the bunny at 512x512 without
// the subsurface term, with it, with it but without the Rd table, and with 2 and 3 lights, beside
// the paper's figures (seed paper, Table 1: Java, one thread, Core 2 Quad Q9650). Each row is a
// whole frame from the mesh file on (load, BVH, primary rays, pass 1, pass 2, shading), so that it
// is timed like the paper's, with the frame's peak resident memory and, where the hardware has
// the row's configuration, the modelled hardware frame time.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sss {

struct Table1Options {
  std::string bunny_mesh;                // the Stanford bunny (the paper's 35,947 vertices)
  std::vector<std::string> more_meshes;  // a further row each, fitted into the bunny's box
  int width = 512, height = 512;
  std::string profile = "default";  // the precision profile whose lanes the hardware model uses
  double clock_mhz = 0.0;           // the hardware model's clock
};

struct Table1 {
  nlohmann::json json;
  std::string markdown;
};

Table1 run_table1(const Table1Options& options);

}  // namespace sss
