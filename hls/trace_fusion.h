// Chains of recorded operations that hls::TraceProgram runs as one loop over the lanes.
//
// TraceProgram evaluates a graph step by step, each step a loop over a batch of lanes that
// loads its operands from and stores its result to the L1 cache; over the accumulator's 25
// steps those loads and stores bound the time, not the arithmetic. A chain whose intermediate
// values are read by the chain alone can keep them in registers instead. Three chains are
// recognised, the three the accumulator's datapath is made of (hls/kernels/accumulator.h):
//   * SquaredDistance: (x0 - e0)^2 + (x1 - e1)^2 + (x2 - e2)^2, the squared distance |x_out - x_in|^2
//     (the paper's r^2) of three differences whose squares fit 32 x 32 -> 64-bit products;
//   * LaneChain: operations of one lane value and constants, each read by the next alone (the Rd
//     ROM's address: quantise, root, scale, quantise, linear address);
//   * MultiplyAccumulate: quantize(b + w * f), B += flux * Rd, with the word w optionally a ROM
//     read, up to three of them at one ROM address joined.
// Every operation keeps the semantics of hls/fixed.h exactly: the alignment shifts of the chain's
// nodes, and for the final quantisation the fast path of TraceProgram's Quantize with each lane
// that leaves the target's range handed to hls::quantize (which saturates or wraps and counts the
// event), before its result is stored, so that a sum carried in place stays correct.
#pragma once

#include "hls/trace.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace hls {

enum class Narrow : uint8_t { No, Unsigned, Signed };  // a product's operands as 32-bit integers, or all 64 bits

// The narrowest product that holds x * y exactly for operands of these shapes.
inline Narrow narrow_product(const Shape& x, const Shape& y) {
  const auto fits_int32 = [](const Shape& v) { return v.width <= (v.is_signed ? 32 : 31); };
  if (!x.is_signed && !y.is_signed && x.width <= 32 && y.width <= 32) return Narrow::Unsigned;
  if (fits_int32(x) && fits_int32(y)) return Narrow::Signed;
  return Narrow::No;
}

enum class FusedOp : uint8_t { None, SquaredDistance, MultiplyAccumulate, LaneChain };

// One quantize(b + w * f) of a MultiplyAccumulate.
struct AccumulatedChannel {
  int root = -1;       // the Quantize node: the channel's result
  int rom_read = -1;   // the RomRead node when w is a ROM word
  int b_shift = 0, product_shift = 0;  // aligning b and w * f to the sum
  Shape sum_shape;     // the shape of b + w * f, the quantised value
};

// A chain rooted at one node: the nodes it reads (its operand slots) and the parameters of its
// arithmetic, resolved from the nodes' shapes.
struct Fusion {
  FusedOp op = FusedOp::None;
  // SquaredDistance: x0, e0, x1, e1, x2, e2. MultiplyAccumulate of N channels: b_0..b_N-1, w (or
  // the ROM address all channels read), f_0..f_N-1.
  std::vector<int> operands;
  std::vector<int> absorbed;  // the nodes computed inside the chain, which get no step
  std::array<int, 6> shifts = {};      // SquaredDistance: left shifts aligning each operand of the differences
  std::array<int, 4> sum_shifts = {};  // SquaredDistance: ((sq0 << s0) + (sq1 << s1)) << s2 + (sq2 << s3)
  unsigned broadcastable = 0;  // the slots broadcast() may make one value for every lane (bit k: slot k)
  Narrow narrow = Narrow::No;
  // MultiplyAccumulate: the channels, in graph order; a chain of several (the r, g and b of
  // B += flux * Rd, reading three ROMs at one address) is rooted at the last one's Quantize.
  std::vector<AccumulatedChannel> channels;
  // LaneChain: the nodes, in order, each of one lane value (the previous node's, the first's
  // operand) and constants: quantisations, roots, products by a literal, linear addresses.
  std::vector<int> chain;
};

// A ROM word re-expressed in the read's (union) shape: exact.
inline int64_t rom_word(const TraceGraph& graph, const TraceNode& read, int word) {
  const TraceNode& n = graph.nodes[word];
  if (n.op != TraceOp::Literal) throw std::invalid_argument("trace program: a ROM word is not a constant");
  return n.literal << (read.shape.frac - n.shape.frac);
}

namespace fusion_detail {

// Each node's readers (a node reading a value twice counts once); an output counts as a reader.
inline std::vector<int> reader_counts(const TraceGraph& graph, const std::vector<bool>& reachable) {
  std::vector<int> readers(graph.nodes.size(), 0);
  for (std::size_t id = 0; id < graph.nodes.size(); ++id) {
    if (!reachable[id]) continue;
    const std::vector<int>& operands = graph.nodes[id].operands;
    for (std::size_t k = 0; k < operands.size(); ++k)
      if (std::find(operands.begin(), operands.begin() + k, operands[k]) == operands.begin() + k) ++readers[operands[k]];
  }
  for (const auto& output : graph.outputs) ++readers[output.second];
  return readers;
}

}  // namespace fusion_detail

namespace fusion_detail {

// Whether every word of the ROM read `read` fits 32 bits signed (TraceProgram keeps a chain's
// words as rows of 32-bit integers, the channels of one address side by side).
inline bool rom_fits_int32(const TraceGraph& graph, int read) {
  const TraceNode& n = graph.nodes[read];
  for (int word : n.rom) {
    const int64_t w = rom_word(graph, n, word);
    if (w < INT32_MIN || w > INT32_MAX) return false;
  }
  return true;
}

}  // namespace fusion_detail

// Joins up to three single-channel MultiplyAccumulate chains that read ROMs at one address with
// products of one width into one chain at the last of them, so that the address is read once
// for all. A channel joins only if no node reads its result (it is an output only): its
// value is computed later than its own node.
inline void merge_channels(const TraceGraph& graph, const std::vector<bool>& reachable, std::vector<Fusion>& fusions) {
  std::vector<bool> read_by_node(graph.nodes.size(), false);
  for (std::size_t id = 0; id < graph.nodes.size(); ++id)
    if (reachable[id])
      for (int operand : graph.nodes[id].operands) read_by_node[operand] = true;
  auto rom_size = [&](const Fusion& f) { return graph.nodes[f.channels[0].rom_read].rom.size(); };
  std::vector<std::size_t> open;  // the chain being joined: its members' roots
  auto close = [&] {
    if (open.size() > 1) {
      Fusion joined;
      joined.op = FusedOp::MultiplyAccumulate;
      joined.narrow = fusions[open[0]].narrow;
      const std::size_t n = open.size();
      joined.operands.assign(2 * n + 1, -1);
      joined.operands[n] = fusions[open[0]].operands[1];
      for (std::size_t k = 0; k < n; ++k) {
        Fusion& member = fusions[open[k]];
        joined.operands[k] = member.operands[0];
        joined.operands[n + 1 + k] = member.operands[2];
        joined.broadcastable |= 1u << (n + 1 + k);
        joined.channels.push_back(member.channels[0]);
        joined.absorbed.insert(joined.absorbed.end(), member.absorbed.begin(), member.absorbed.end());
        if (k + 1 < n) joined.absorbed.push_back(static_cast<int>(open[k]));
        member = Fusion{};
      }
      fusions[open.back()] = joined;
    }
    open.clear();
  };
  for (std::size_t root = 0; root < graph.nodes.size(); ++root) {
    const Fusion& f = fusions[root];
    if (f.op != FusedOp::MultiplyAccumulate || f.channels[0].rom_read < 0) continue;
    const bool joins = !open.empty() && f.operands[1] == fusions[open[0]].operands[1] && f.narrow == fusions[open[0]].narrow &&
                       rom_size(f) == rom_size(fusions[open[0]]);
    if (!joins) close();
    if (!fusion_detail::rom_fits_int32(graph, f.channels[0].rom_read)) continue;
    if (open.size() == 3) close();
    if (!open.empty() && read_by_node[open.back()]) close();
    open.push_back(root);
  }
  close();
}

// The lane value a node of a LaneChain reads (-1 if the node cannot be one): Quantize and Sqrt
// where TraceProgram's fast path takes them (a shift of at most 62 bits; a root of a radicand
// below 2^44, taken through single precision; `fast` says whether the shapes allow it), a
// product by a literal in 32 x 32 bits, and a linear address with a plain right shift.
template <class FastPath>
int lane_operand(const TraceGraph& graph, int id, FastPath fast) {
  const TraceNode& n = graph.nodes[id];
  switch (n.op) {
    case TraceOp::Quantize:
    case TraceOp::Sqrt: return fast(n) ? n.operands[0] : -1;
    case TraceOp::Mul: {
      const int literal = graph.nodes[n.operands[1]].op == TraceOp::Literal ? 1 : graph.nodes[n.operands[0]].op == TraceOp::Literal ? 0 : -1;
      if (literal < 0 || n.operands[0] == n.operands[1]) return -1;
      const int lane = n.operands[1 - literal];
      return narrow_product(graph.nodes[lane].shape, graph.nodes[n.operands[literal]].shape) == Narrow::No ? -1 : lane;
    }
    case TraceOp::LinearAddress: {
      const int frac = graph.nodes[n.operands[0]].shape.frac;
      return frac >= 0 && frac < 63 ? n.operands[0] : -1;
    }
    default: return -1;
  }
}

// Chains of two or more LaneChain nodes, each read by the next alone, none taken by another chain.
// `taken`: the nodes of the chains found before.
template <class FastPath>
void find_lane_chains(const TraceGraph& graph, const std::vector<bool>& reachable, const std::vector<int>& readers,
                      const std::vector<bool>& taken, std::vector<Fusion>& fusions, FastPath fast) {
  std::vector<std::vector<int>> chain_ending_at(graph.nodes.size());
  for (std::size_t id = 0; id < graph.nodes.size(); ++id) {
    if (!reachable[id] || taken[id]) continue;
    const int lane = lane_operand(graph, static_cast<int>(id), fast);
    if (lane < 0) continue;
    if (readers[lane] == 1 && !chain_ending_at[lane].empty()) chain_ending_at[id] = std::move(chain_ending_at[lane]);
    chain_ending_at[id].push_back(static_cast<int>(id));
  }
  for (std::size_t id = 0; id < graph.nodes.size(); ++id) {
    std::vector<int>& chain = chain_ending_at[id];
    if (chain.size() < 2) continue;
    Fusion& f = fusions[id];
    f.op = FusedOp::LaneChain;
    f.operands = {lane_operand(graph, chain[0], fast)};
    if (graph.nodes[chain[0]].op == TraceOp::Mul) f.broadcastable = 1u;  // as the product alone allows
    f.absorbed.assign(chain.begin(), chain.end() - 1);
    f.chain = std::move(chain);
  }
}

// The fusion rooted at each node (op None where no chain ends there). A chain is taken only where
// each absorbed node is read by the chain alone and is not an output, and not where it would
// absorb a node of a chain taken before it (the chains are tried in the graph's order; lane
// chains last). `fast(node)`: whether TraceProgram's fast path takes a Quantize or Sqrt node.
template <class FastPath>
std::vector<Fusion> find_fusions(const TraceGraph& graph, const std::vector<bool>& reachable, FastPath fast) {
  const std::vector<int> readers = fusion_detail::reader_counts(graph, reachable);
  const auto& nodes = graph.nodes;
  auto inner = [&](int id, TraceOp op) {  // a value the chain alone reads, computed by `op`
    return nodes[id].op == op && readers[id] == 1;
  };
  auto aligned = [&](int operand, int to_frac) { return to_frac - nodes[operand].shape.frac; };
  std::vector<Fusion> fusions(nodes.size());
  std::vector<bool> taken(nodes.size(), false);  // a root or an absorbed node of a chain already taken
  auto take = [&](std::size_t root, const Fusion& f) {
    for (int id : f.absorbed)
      if (taken[id]) return;
    for (int id : f.absorbed) taken[id] = true;
    taken[root] = true;
    fusions[root] = f;
  };
  for (std::size_t root = 0; root < nodes.size(); ++root) {
    if (!reachable[root]) continue;
    const TraceNode& n = nodes[root];
    Fusion f;
    // (x - e)^2 terms: a product of one difference with itself.
    auto square = [&](int id, int slot) {
      if (!inner(id, TraceOp::Mul) || nodes[id].operands[0] != nodes[id].operands[1]) return false;
      const int d = nodes[id].operands[0];
      if (!inner(d, TraceOp::Sub)) return false;
      const Narrow narrow = narrow_product(nodes[d].shape, nodes[d].shape);
      if (narrow == Narrow::No || (f.narrow != Narrow::No && narrow != f.narrow)) return false;
      f.narrow = narrow;
      for (int k = 0; k < 2; ++k) {
        const int operand = nodes[d].operands[k];
        f.operands.push_back(operand);
        f.shifts[2 * slot + k] = aligned(operand, nodes[d].shape.frac);
      }
      f.absorbed.insert(f.absorbed.end(), {id, d});
      f.broadcastable |= 3u << (2 * slot);
      return true;
    };
    if (n.op == TraceOp::Add) {
      // Add(Add(sq0, sq1), sq2), the inner sum either operand of the outer one.
      const int outer_inner = inner(n.operands[0], TraceOp::Add) ? 0 : 1;
      const int sum = n.operands[outer_inner], last = n.operands[1 - outer_inner];
      if (inner(sum, TraceOp::Add) && square(nodes[sum].operands[0], 0) && square(nodes[sum].operands[1], 1) && square(last, 2)) {
        f.op = FusedOp::SquaredDistance;
        f.absorbed.push_back(sum);
        const TraceNode& s = nodes[sum];
        f.sum_shifts = {aligned(s.operands[0], s.shape.frac), aligned(s.operands[1], s.shape.frac), aligned(sum, n.shape.frac),
                        aligned(last, n.shape.frac)};
        take(root, f);
      }
      continue;
    }
    // quantize(b + w * f) with the quantisation a rounding right shift (TraceProgram's fast Quantize).
    if (n.op != TraceOp::Quantize) continue;
    const int sum = n.operands[0];
    const int shift = nodes[sum].shape.frac - n.format.frac;
    if (!inner(sum, TraceOp::Add) || shift <= 0 || shift >= 63) continue;
    const TraceNode& s = nodes[sum];
    const int product_slot = inner(s.operands[1], TraceOp::Mul) ? 1 : inner(s.operands[0], TraceOp::Mul) ? 0 : -1;
    if (product_slot < 0) continue;
    const int product = s.operands[product_slot], b = s.operands[1 - product_slot];
    const TraceNode& m = nodes[product];
    f.narrow = narrow_product(nodes[m.operands[0]].shape, nodes[m.operands[1]].shape);
    if (f.narrow == Narrow::No) continue;
    f.op = FusedOp::MultiplyAccumulate;
    int w = m.operands[0], factor = m.operands[1];
    if (nodes[factor].op == TraceOp::RomRead && nodes[w].op != TraceOp::RomRead) std::swap(w, factor);  // a product is symmetric
    AccumulatedChannel channel{static_cast<int>(root), -1, aligned(b, s.shape.frac), aligned(product, s.shape.frac), s.shape};
    f.absorbed = {sum, product};
    f.broadcastable = 4u;
    if (inner(w, TraceOp::RomRead)) {
      channel.rom_read = w;
      f.absorbed.push_back(w);
      f.operands = {b, nodes[w].operands[0], factor};
    } else {
      f.operands = {b, w, factor};
      f.broadcastable |= 2u;
    }
    f.channels = {channel};
    take(root, f);
  }
  merge_channels(graph, reachable, fusions);  // joins chains already taken: `taken` stays right
  find_lane_chains(graph, reachable, readers, taken, fusions, fast);
  return fusions;
}

}  // namespace hls
