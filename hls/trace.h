// The kernels' second instantiation: hls::Traced performs nothing; every operation appends a
// node to the current TraceGraph (operation, operands, result format). A kernel function called
// with Traced inputs thus records its datapath as a dataflow graph, which an RTL front end can
// lower (to XLS IR) and which evaluate_trace() can replay with hls::Fixed to prove the record
// is the computation, bit for bit.
//
// Kept small and total: data-dependent control is not representable, so it does not compile.
// A comparison of Traced values gives a TracedBool, which has no conversion to bool: `if (a < b)`
// or `a < b ? x : y` on traced data is a compile-time error; use hls::select. Table addresses are
// TracedIndex values, read through hls::Rom like plain addresses.
#pragma once

#include "hls/fixed.h"
#include "hls/numeric.h"

#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hls {

enum class TraceOp : uint8_t {
  Input,            // a kernel input, in `format`
  Literal,          // a constant: raw value `literal` in `shape`
  Add, Sub, Neg, Mul,
  Less,             // 1-bit result
  Select,           // operands: condition, if_true, if_false
  Quantize,         // to `format` (quantisation and overflow modes included)
  Sqrt,             // floor(sqrt(x)) in `format`
  Fraction,         // x - floor(x) in `format`
  LinearAddress,    // floor(x) saturated to `limit`; an index
  LogAddress,       // log2_address(x, aux[0] = mantissa bits, aux[1] = first exponent, aux[2] = octaves)
  IndexAdd,         // index + literal (aux[0])
  RomRead,          // operands: index; `rom` = node ids of the words, the last one read beyond the end
};

struct TraceNode {
  TraceOp op;
  std::vector<int> operands;
  Shape shape = {};         // the result's format (indices: width of the address, frac 0, unsigned)
  Format format = {};       // Input, Quantize, Sqrt, Fraction: the target format
  int64_t literal = 0;      // Literal: raw value
  uint32_t limit = 0;       // LinearAddress: one past the last address
  std::vector<int> aux = {};  // LogAddress, IndexAdd parameters
  std::vector<int> rom = {};  // RomRead: the words (node ids), then the beyond-the-end word
  std::string name = {};      // Input: the input's name
};

struct TraceGraph {
  std::vector<TraceNode> nodes;
  std::vector<std::pair<std::string, int>> outputs;  // named results, in order

  int add(TraceNode node) {
    nodes.push_back(std::move(node));
    return static_cast<int>(nodes.size()) - 1;
  }
  // The nodes the outputs depend on through operands (ROM words are read through `rom`).
  std::vector<bool> reachable() const {
    std::vector<bool> reached(nodes.size(), false);
    std::vector<int> stack;
    for (const auto& output : outputs) stack.push_back(output.second);
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      if (reached[id]) continue;
      reached[id] = true;
      for (int o : nodes[id].operands) stack.push_back(o);
    }
    return reached;
  }
  std::map<TraceOp, int> op_counts() const {
    std::map<TraceOp, int> counts;
    for (const TraceNode& n : nodes) ++counts[n.op];
    return counts;
  }
};

namespace trace_detail {
inline TraceGraph*& current() {
  thread_local TraceGraph* graph = nullptr;
  return graph;
}
inline TraceGraph& graph() {
  if (!current()) throw std::logic_error("a traced operation outside a TraceScope");
  return *current();
}
}  // namespace trace_detail

// Records into `graph` while alive.
class TraceScope {
 public:
  explicit TraceScope(TraceGraph& graph) : previous_(trace_detail::current()) { trace_detail::current() = &graph; }
  ~TraceScope() { trace_detail::current() = previous_; }
  TraceScope(const TraceScope&) = delete;
  TraceScope& operator=(const TraceScope&) = delete;

 private:
  TraceGraph* previous_;
};

class Traced {
 public:
  Traced() = default;  // unset: using it in an operation is an error
  Traced(int node, Shape shape) : node_(node), shape_(shape) {}
  static Traced input(const std::string& name, const Format& format) {
    TraceNode n{TraceOp::Input, {}, shape_of(format), format};
    n.name = name;
    return {trace_detail::graph().add(n), shape_of(format)};
  }
  int node() const {
    if (node_ < 0) throw std::logic_error("use of an unset traced value");
    return node_;
  }
  const Shape& shape() const { return shape_; }
  void output(const std::string& name) const { trace_detail::graph().outputs.push_back({name, node()}); }

 private:
  int node_ = -1;
  Shape shape_;
};

// The result of comparing traced values: a 1-bit signal, deliberately not convertible to bool.
class TracedBool {
 public:
  explicit TracedBool(int node) : node_(node) {}
  int node() const { return node_; }
  void output(const std::string& name) const { trace_detail::graph().outputs.push_back({name, node_}); }
  explicit operator bool() const = delete;  // data-dependent control cannot be recorded: use select

 private:
  int node_;
};

// A table address computed from traced data.
class TracedIndex {
 public:
  TracedIndex(int node, int width) : node_(node), width_(width) {}
  int node() const { return node_; }
  int width() const { return width_; }
  void output(const std::string& name) const { trace_detail::graph().outputs.push_back({name, node_}); }

 private:
  int node_;
  int width_;
};

namespace trace_detail {
inline Traced record(TraceOp op, std::vector<int> operands, Shape shape, const Format& format = {}) {
  return {graph().add({op, std::move(operands), shape, format}), shape};
}
}  // namespace trace_detail

// Bits of a table address that can also say "beyond": enough for 0 .. limit.
inline int address_width(uint32_t limit) {
  int width = 1;
  while ((uint64_t{1} << width) <= limit) ++width;
  return width;
}

inline Traced operator+(const Traced& a, const Traced& b) {
  return trace_detail::record(TraceOp::Add, {a.node(), b.node()}, sum_shape(a.shape(), b.shape()));
}
inline Traced operator-(const Traced& a, const Traced& b) {
  return trace_detail::record(TraceOp::Sub, {a.node(), b.node()}, difference_shape(a.shape(), b.shape()));
}
inline Traced operator-(const Traced& a) { return trace_detail::record(TraceOp::Neg, {a.node()}, negation_shape(a.shape())); }
inline Traced operator*(const Traced& a, const Traced& b) {
  return trace_detail::record(TraceOp::Mul, {a.node(), b.node()}, product_shape(a.shape(), b.shape()));
}
inline TracedBool operator<(const Traced& a, const Traced& b) {
  union_shape(a.shape(), b.shape());  // the comparator's width must be representable
  return TracedBool(trace_detail::graph().add({TraceOp::Less, {a.node(), b.node()}, {1, 0, false}}));
}
inline TracedBool operator>(const Traced& a, const Traced& b) { return b < a; }

inline Traced select(const TracedBool& condition, const Traced& if_true, const Traced& if_false) {
  return trace_detail::record(TraceOp::Select, {condition.node(), if_true.node(), if_false.node()},
                              union_shape(if_true.shape(), if_false.shape()));
}
// A condition known when the design is built (a property of the configuration): no hardware.
inline Traced select(bool condition, const Traced& if_true, const Traced& if_false) {
  const Shape shape = union_shape(if_true.shape(), if_false.shape());
  const Traced& chosen = condition ? if_true : if_false;
  // Re-expressed in the union format, exactly as Fixed's select does, so both agree bit for bit.
  Format exact;
  exact.width = shape.width, exact.frac = shape.frac, exact.is_signed = shape.is_signed;
  return trace_detail::record(TraceOp::Quantize, {chosen.node()}, shape, exact);
}
inline Traced max(const Traced& a, const Traced& b) { return select(a < b, b, a); }
inline Traced min(const Traced& a, const Traced& b) { return select(a < b, a, b); }

inline Traced quantize(const Traced& x, const Format& format) {
  return trace_detail::record(TraceOp::Quantize, {x.node()}, shape_of(format), format);
}
inline Traced sqrt(const Traced& x, const Format& format) {
  return trace_detail::record(TraceOp::Sqrt, {x.node()}, shape_of(format), format);
}
inline Traced fractional_part(const Traced& x, const Format& format) {
  return trace_detail::record(TraceOp::Fraction, {x.node()}, shape_of(format), format);
}

// A value already in fixed point (a word the host built for a ROM or register) as a constant.
inline Traced literal(const Fixed& value) {
  TraceNode n{TraceOp::Literal, {}, value.shape()};
  n.literal = value.raw();
  return {trace_detail::graph().add(n), value.shape()};
}

template <>
inline Traced constant<Traced>(double value, const Format& format) {
  Format uncounted = format;
  uncounted.counter = nullptr;
  return literal(fixed_from_double(value, uncounted));
}

inline TracedIndex linear_address(const Traced& x, uint32_t limit) {
  const int width = address_width(limit);
  TraceNode n{TraceOp::LinearAddress, {x.node()}, {width, 0, false}};
  n.limit = limit;
  return {trace_detail::graph().add(n), width};
}
inline TracedIndex log2_address(const Traced& x, int mantissa_bits, int first_exponent, int octaves) {
  const int width = address_width(static_cast<uint32_t>(octaves) << mantissa_bits);
  TraceNode n{TraceOp::LogAddress, {x.node()}, {width, 0, false}};
  n.aux = {mantissa_bits, first_exponent, octaves};
  return {trace_detail::graph().add(n), width};
}
inline TracedIndex operator+(const TracedIndex& index, int offset) {
  TraceNode n{TraceOp::IndexAdd, {index.node()}, {index.width() + 1, 0, false}};
  n.aux = {offset};
  return {trace_detail::graph().add(n), index.width() + 1};
}

// Rom<T>::read with a traced address (found by argument-dependent lookup from hls/rom.h): the
// words, then the one read beyond them.
inline Traced rom_read(std::span<const Traced> words_then_beyond, const TracedIndex& address) {
  TraceNode n{TraceOp::RomRead, {address.node()}, words_then_beyond.back().shape()};
  for (const Traced& w : words_then_beyond) {
    n.rom.push_back(w.node());
    n.shape = union_shape(n.shape, w.shape());
  }
  return {trace_detail::graph().add(n), n.shape};
}
inline Rgb<Traced> rom_read(std::span<const Rgb<Traced>> words_then_beyond, const TracedIndex& address) {
  Rgb<Traced> value;
  for (int c = 0; c < 3; ++c) {
    std::vector<Traced> channel;
    for (const Rgb<Traced>& w : words_then_beyond) channel.push_back(w[c]);
    value[c] = rom_read(channel, address);
  }
  return value;
}

// Replays a graph with hls::Fixed: `inputs` gives each Input node's value by name. Returns the
// outputs in order. Every node applies the very Fixed operation its op names.
std::vector<Fixed> evaluate_trace(const TraceGraph& graph, const std::map<std::string, Fixed>& inputs);

}  // namespace hls

namespace hls {

inline std::vector<Fixed> evaluate_trace(const TraceGraph& graph, const std::map<std::string, Fixed>& inputs) {
  std::vector<Fixed> value(graph.nodes.size());
  auto exact = [](const Fixed& x, const Shape& shape) {  // x re-expressed in a wider format
    Format f;
    f.width = shape.width, f.frac = shape.frac, f.is_signed = shape.is_signed;
    return quantize(x, f);
  };
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const TraceNode& n = graph.nodes[i];
    auto in = [&](int k) -> const Fixed& { return value[n.operands[k]]; };
    switch (n.op) {
      case TraceOp::Input: {
        const auto it = inputs.find(n.name);
        if (it == inputs.end()) throw std::invalid_argument("evaluate_trace: no value for input '" + n.name + "'");
        if (it->second.width() != n.shape.width || it->second.frac() != n.shape.frac)
          throw std::invalid_argument("evaluate_trace: input '" + n.name + "' has the wrong format");
        value[i] = it->second;
        break;
      }
      case TraceOp::Literal: value[i] = Fixed(n.literal, n.shape); break;
      case TraceOp::Add: value[i] = in(0) + in(1); break;
      case TraceOp::Sub: value[i] = in(0) - in(1); break;
      case TraceOp::Neg: value[i] = -in(0); break;
      case TraceOp::Mul: value[i] = in(0) * in(1); break;
      case TraceOp::Less: value[i] = Fixed(in(0) < in(1) ? 1 : 0, n.shape); break;
      case TraceOp::Select: value[i] = select(in(0).raw() != 0, in(1), in(2)); break;
      case TraceOp::Quantize: value[i] = quantize(in(0), n.format); break;
      case TraceOp::Sqrt: value[i] = sqrt(in(0), n.format); break;
      case TraceOp::Fraction: value[i] = fractional_part(in(0), n.format); break;
      case TraceOp::LinearAddress: value[i] = Fixed(linear_address(in(0), n.limit), n.shape); break;
      case TraceOp::LogAddress: value[i] = Fixed(log2_address(in(0), n.aux[0], n.aux[1], n.aux[2]), n.shape); break;
      case TraceOp::IndexAdd: value[i] = Fixed(in(0).raw() + n.aux[0], n.shape); break;
      case TraceOp::RomRead: {
        const std::size_t words = n.rom.size() - 1;
        const uint64_t address = static_cast<uint64_t>(in(0).raw());
        value[i] = exact(value[n.rom[address < words ? address : words]], n.shape);
        break;
      }
    }
  }
  std::vector<Fixed> outputs;
  for (const auto& [name, node] : graph.outputs) outputs.push_back(value[node]);
  return outputs;
}

}  // namespace hls
