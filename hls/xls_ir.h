// The RTL front end: lowers a TraceGraph (a kernel function recorded with hls::Traced) to an
// XLS IR function, node by node, with the bit-exact semantics of hls/fixed.h:
//   values are two's-complement bit vectors of their Shape's width; operands are aligned
//   (extended, then shifted left by the fraction difference) to the result's shape before an
//   add, sub, compare or select; a product is a call of a product function, one per signedness
//   and widths, around one smul/umul at the full product width (an unsigned operand of a signed
//   product is zero-extended by one bit), or, wider than the target's multiplier, a sum of
//   partial products that each fit it (a factor or piece of at most 4 bits: shifted adds instead);
//   quantize is an optional rounding add, an arithmetic/logical shift, then saturation (two
//   compares and selects) or wrap (a bit slice); sqrt is an unrolled digit-by-digit recurrence;
//   log addresses are a priority chain over the bits; ROM reads are array_index into a literal
//   array with a select for "beyond".
// Anything it cannot lower is a std::invalid_argument naming the node.
#pragma once

#include "hls/trace.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hls {

class XlsFunctionEmitter {
 public:
  // `multiplier_width`: the widest product the target's multiplier takes in one piece (18 for
  // the ECP5's MULT18X18D); wider products are lowered as partial products of at most that
  // width so that the scheduler can pipeline them. 0: every product as one smul/umul.
  explicit XlsFunctionEmitter(const TraceGraph& graph, int multiplier_width = 0)
      : graph_(graph), multiplier_width_(multiplier_width) {}

  // The IR text of package `package` with the function `name`, its top: parameters are the
  // graph's inputs in order of creation, the result a tuple of the outputs in order; before it,
  // the product functions it calls.
  std::string emit(const std::string& package, const std::string& name) {
    package_ = package;
    reachable_ = graph_.reachable();
    std::vector<std::string> params, param_types;
    for (std::size_t i = 0; i < graph_.nodes.size(); ++i) {
      const TraceNode& n = graph_.nodes[i];
      if (n.op != TraceOp::Input) continue;
      params.push_back("p_" + n.name);
      param_types.push_back(bits(n.shape.width));
    }
    names_.assign(graph_.nodes.size(), "");
    for (std::size_t i = 0; i < graph_.nodes.size(); ++i)
      if (reachable_[i]) lower(static_cast<int>(i));
    std::string type = "(", values;
    for (std::size_t k = 0; k < graph_.outputs.size(); ++k) {
      const int node = graph_.outputs[k].second;
      type += (k ? ", " : "") + bits(graph_.nodes[node].shape.width);
      values += (k ? ", " : "") + names_[node];
    }
    type += ")";
    std::string signature;
    for (std::size_t k = 0; k < params.size(); ++k) signature += (k ? ", " : "") + params[k] + ": " + param_types[k];
    std::ostringstream out;
    out << "package " << package << "\n\n";
    for (const auto& [product_name, function] : product_functions_) out << function << "\n";
    out << "top fn " << name << "(" << signature << ") -> " << type << " {\n" << body_.str();
    out << "  ret result: " << type << " = tuple(" << values << ")\n}\n";
    return out.str();
  }

 private:
  static std::string bits(int width) { return "bits[" + std::to_string(width) + "]"; }

  std::string fresh() {
    std::string name = "t";  // appended, not "t" + ...: GCC 12 warns falsely (-Wrestrict) on the latter
    return name += std::to_string(counter_++);
  }

  std::string line(int width, const std::string& expression) {
    const std::string name = fresh();
    body_ << "  " << name << ": " << bits(width) << " = " << expression << "\n";
    return name;
  }

  std::string literal(int width, int64_t value) {
    const uint64_t mask = width >= 64 ? ~uint64_t{0} : (uint64_t{1} << width) - 1;
    return line(width, "literal(value=" + std::to_string(static_cast<uint64_t>(value) & mask) + ")");
  }

  // x (shape `from`) as a `width`-bit vector with the same integer value.
  std::string extend(const std::string& x, const Shape& from, int width) {
    if (width == from.width) return x;
    if (width < from.width) return line(width, "bit_slice(" + x + ", start=0, width=" + std::to_string(width) + ")");
    return line(width, std::string(from.is_signed ? "sign_ext" : "zero_ext") + "(" + x +
                           ", new_bit_count=" + std::to_string(width) + ")");
  }

  // x re-expressed in shape `to` (to.frac >= from.frac and enough integer bits: exact).
  std::string align(const std::string& x, const Shape& from, const Shape& to) {
    std::string y = extend(x, from, to.width);
    const int shift = to.frac - from.frac;
    if (shift < 0) throw std::invalid_argument("xls front end: alignment would drop fraction bits");
    if (shift > 0) y = line(to.width, "shll(" + y + ", " + literal(8, shift) + ")");
    return y;
  }

  std::string operand(const TraceNode& n, int k, const Shape& to) {
    const int id = n.operands[k];
    return align(names_[id], graph_.nodes[id].shape, to);
  }

  // The integer y (`width` bits, signed when `is_signed`) into format `to` by the overflow rule.
  std::string overflow(const std::string& y, int width, bool is_signed, const Format& to) {
    const int compare_width = std::max(width, to.width + 1) + 1;
    const std::string yc = extend(y, {width, 0, is_signed}, compare_width);
    if (to.overflow == Overflow::Wrap) return extend(yc, {compare_width, 0, true}, to.width);
    const std::string hi = line(1, "sgt(" + yc + ", " + literal(compare_width, to.max_raw()) + ")");
    const std::string lo = line(1, "slt(" + yc + ", " + literal(compare_width, to.min_raw()) + ")");
    const std::string inside = extend(yc, {compare_width, 0, true}, to.width);
    const std::string low_or_inside = line(to.width, "sel(" + lo + ", cases=[" + inside + ", " + literal(to.width, to.min_raw()) + "])");
    return line(to.width, "sel(" + hi + ", cases=[" + low_or_inside + ", " + literal(to.width, to.max_raw()) + "])");
  }

  std::string quantize(const std::string& x, const Shape& from, const Format& to) {
    const int shift = from.frac - to.frac;
    std::string y;
    int width;
    if (shift > 0) {
      width = std::max(from.width, shift) + 1;  // room for the rounding half
      y = extend(x, from, width);
      if (to.quantization == Quantization::RoundHalfUp)
        y = line(width, "add(" + y + ", " + literal(width, int64_t{1} << (shift - 1)) + ")");
      y = line(width, std::string(from.is_signed ? "shra(" : "shrl(") + y + ", " + literal(8, shift) + ")");
    } else {
      width = from.width - shift;
      y = extend(x, from, width);
      if (shift < 0) y = line(width, "shll(" + y + ", " + literal(8, -shift) + ")");
    }
    return overflow(y, width, from.is_signed, to);
  }

  std::string square_root(const TraceNode& n) {
    const TraceNode& in = graph_.nodes[n.operands[0]];
    const std::string x = names_[n.operands[0]];
    const int shift = 2 * n.format.frac - in.shape.frac;
    if (shift > 60) throw std::invalid_argument("xls front end: sqrt needs a radicand shift above 60");
    // The radicand raw * 2^shift, with x <= 0 giving 0.
    const int width = std::max(in.shape.width + std::max(shift, 0), 2) + 1;
    std::string radicand = extend(x, in.shape, width);
    if (shift > 0) radicand = line(width, "shll(" + radicand + ", " + literal(8, shift) + ")");
    if (shift < 0) radicand = line(width, "shra(" + radicand + ", " + literal(8, -shift) + ")");
    const std::string positive = line(1, "sgt(" + extend(x, in.shape, in.shape.width + 1) + ", " + literal(in.shape.width + 1, 0) + ")");
    radicand = line(width, "sel(" + positive + ", cases=[" + literal(width, 0) + ", " + radicand + "])");
    // Digit by digit, two radicand bits per step, from the top pair down.
    const int pairs = (width + 1) / 2, wide = 2 * pairs + 2;
    std::string rem = literal(wide, 0), root = literal(wide, 0);
    const std::string r = extend(radicand, {width, 0, false}, 2 * pairs);
    for (int k = pairs - 1; k >= 0; --k) {
      const std::string two = extend(line(2, "bit_slice(" + r + ", start=" + std::to_string(2 * k) + ", width=2)"), {2, 0, false}, wide);
      rem = line(wide, "or(" + line(wide, "shll(" + rem + ", " + literal(8, 2) + ")") + ", " + two + ")");
      const std::string trial = line(wide, "or(" + line(wide, "shll(" + root + ", " + literal(8, 2) + ")") + ", " + literal(wide, 1) + ")");
      const std::string fits = line(1, "uge(" + rem + ", " + trial + ")");
      rem = line(wide, "sel(" + fits + ", cases=[" + rem + ", " + line(wide, "sub(" + rem + ", " + trial + ")") + "])");
      const std::string doubled = line(wide, "shll(" + root + ", " + literal(8, 1) + ")");
      root = line(wide, "sel(" + fits + ", cases=[" + doubled + ", " + line(wide, "or(" + doubled + ", " + literal(wide, 1) + ")") + "])");
    }
    return overflow(root, wide, false, n.format);
  }

  std::string log_address(const TraceNode& n) {
    const TraceNode& in = graph_.nodes[n.operands[0]];
    const std::string x = names_[n.operands[0]];
    const int mantissa_bits = n.aux[0], first = n.aux[1], octaves = n.aux[2];
    const int w = n.shape.width;
    const uint32_t limit = static_cast<uint32_t>(octaves) << mantissa_bits;
    std::string result = literal(w, 0);
    const int top = in.shape.is_signed ? in.shape.width - 2 : in.shape.width - 1;
    for (int p = 0; p <= top; ++p) {
      const int exponent = p - in.shape.frac;
      std::string address;
      if (exponent < first) {
        address = literal(w, 0);
      } else if (exponent >= first + octaves) {
        address = literal(w, limit);
      } else {
        const int64_t base = static_cast<int64_t>(exponent - first) << mantissa_bits;
        std::string mantissa;
        if (mantissa_bits == 0) {
          mantissa = literal(w, 0);
        } else if (p >= mantissa_bits) {
          mantissa = extend(line(mantissa_bits, "bit_slice(" + x + ", start=" + std::to_string(p - mantissa_bits) +
                                                    ", width=" + std::to_string(mantissa_bits) + ")"),
                            {mantissa_bits, 0, false}, w);
        } else if (p == 0) {
          mantissa = literal(w, 0);
        } else {
          const std::string low = extend(line(p, "bit_slice(" + x + ", start=0, width=" + std::to_string(p) + ")"), {p, 0, false}, w);
          mantissa = line(w, "shll(" + low + ", " + literal(8, mantissa_bits - p) + ")");
        }
        address = line(w, "or(" + literal(w, base) + ", " + mantissa + ")");
      }
      const std::string set = line(1, "bit_slice(" + x + ", start=" + std::to_string(p) + ", width=1)");
      result = line(w, "sel(" + set + ", cases=[" + result + ", " + address + "])");
    }
    if (in.shape.is_signed) {
      const std::string positive = line(1, "sgt(" + x + ", " + literal(in.shape.width, 0) + ")");
      result = line(w, "sel(" + positive + ", cases=[" + literal(w, 0) + ", " + result + "])");
    }
    return result;
  }

  std::string linear_address(const TraceNode& n) {
    const TraceNode& in = graph_.nodes[n.operands[0]];
    const std::string x = names_[n.operands[0]];
    const int w = n.shape.width;
    std::string integer;
    int width;
    if (in.shape.frac > 0) {
      width = in.shape.width;
      integer = line(width, std::string(in.shape.is_signed ? "shra(" : "shrl(") + x + ", " + literal(8, std::min(in.shape.frac, 255)) + ")");
    } else {
      width = in.shape.width - in.shape.frac;
      integer = extend(x, in.shape, width);
      if (in.shape.frac < 0) integer = line(width, "shll(" + integer + ", " + literal(8, -in.shape.frac) + ")");
    }
    const int compare_width = std::max(width, w) + 2;
    const std::string c = extend(integer, {width, 0, in.shape.is_signed}, compare_width);
    const std::string beyond = line(1, "or(" + line(1, "slt(" + c + ", " + literal(compare_width, 0) + ")") + ", " +
                                          line(1, "sge(" + c + ", " + literal(compare_width, n.limit) + ")") + ")");
    return line(w, "sel(" + beyond + ", cases=[" + extend(c, {compare_width, 0, true}, w) + ", " + literal(w, n.limit) + "])");
  }

  std::string rom_lines(const TraceNode& n, const std::string& values, uint64_t beyond, std::size_t words) {
    const std::string table = fresh();
    body_ << "  " << table << ": " << bits(n.shape.width) << "[" << words << "] = literal(value=[" << values << "])\n";
    const std::string index = names_[n.operands[0]];
    const int index_width = graph_.nodes[n.operands[0]].shape.width;
    // The array index only as wide as the array needs (the "beyond" value is the select's job).
    int address_bits = 1;
    while ((std::size_t{1} << address_bits) < words) ++address_bits;
    const std::string address = extend(index, {index_width, 0, false}, std::min(address_bits, index_width));
    const std::string word = line(n.shape.width, "array_index(" + table + ", indices=[" + address + "])");
    const std::string inside = line(1, "ult(" + extend(index, {index_width, 0, false}, index_width + 1) + ", " +
                                           literal(index_width + 1, static_cast<int64_t>(words)) + ")");
    return line(n.shape.width, "sel(" + inside + ", cases=[" + literal(n.shape.width, static_cast<int64_t>(beyond)) + ", " + word + "])");
  }

  void lower(int id) {
    const TraceNode& n = graph_.nodes[id];
    const Shape& s = n.shape;
    switch (n.op) {
      case TraceOp::Input: names_[id] = "p_" + n.name; return;
      case TraceOp::Literal: names_[id] = literal(s.width, n.literal); return;
      case TraceOp::Add: names_[id] = line(s.width, "add(" + operand(n, 0, s) + ", " + operand(n, 1, s) + ")"); return;
      case TraceOp::Sub: names_[id] = line(s.width, "sub(" + operand(n, 0, s) + ", " + operand(n, 1, s) + ")"); return;
      case TraceOp::Neg: names_[id] = line(s.width, "neg(" + operand(n, 0, s) + ")"); return;
      case TraceOp::Mul: {
        auto factor = [&](int k) {
          const TraceNode& f = graph_.nodes[n.operands[k]];
          if (s.is_signed && !f.shape.is_signed) return extend(names_[n.operands[k]], f.shape, f.shape.width + 1);
          return names_[n.operands[k]];
        };
        auto factor_shape = [&](int k) {
          const Shape& f = graph_.nodes[n.operands[k]].shape;
          return s.is_signed && !f.is_signed ? Shape{f.width + 1, 0, true} : Shape{f.width, 0, f.is_signed};
        };
        names_[id] = product(factor(0), factor_shape(0), factor(1), factor_shape(1), s.width);
        return;
      }
      case TraceOp::Less: {
        const Shape u = union_shape(graph_.nodes[n.operands[0]].shape, graph_.nodes[n.operands[1]].shape);
        names_[id] = line(1, std::string(u.is_signed ? "slt(" : "ult(") + operand(n, 0, u) + ", " + operand(n, 1, u) + ")");
        return;
      }
      case TraceOp::Select:
        names_[id] = line(s.width, "sel(" + names_[n.operands[0]] + ", cases=[" + operand(n, 2, s) + ", " + operand(n, 1, s) + "])");
        return;
      case TraceOp::Quantize: names_[id] = quantize(names_[n.operands[0]], graph_.nodes[n.operands[0]].shape, n.format); return;
      case TraceOp::Sqrt: names_[id] = square_root(n); return;
      case TraceOp::Fraction: {
        const TraceNode& in = graph_.nodes[n.operands[0]];
        if (in.shape.frac <= 0) {
          names_[id] = literal(s.width, 0);
          return;
        }
        const std::string low = extend(extend(names_[n.operands[0]], in.shape, std::max(in.shape.width, in.shape.frac)),
                                       {std::max(in.shape.width, in.shape.frac), 0, in.shape.is_signed}, in.shape.frac);
        const Shape fraction{in.shape.frac + 1, in.shape.frac, false};
        names_[id] = quantize(extend(low, {in.shape.frac, 0, false}, in.shape.frac + 1), fraction, n.format);
        return;
      }
      case TraceOp::LinearAddress: names_[id] = linear_address(n); return;
      case TraceOp::LogAddress: names_[id] = log_address(n); return;
      case TraceOp::IndexAdd: {
        const TraceNode& in = graph_.nodes[n.operands[0]];
        names_[id] = line(s.width, "add(" + extend(names_[n.operands[0]], in.shape, s.width) + ", " + literal(s.width, n.aux[0]) + ")");
        return;
      }
      case TraceOp::RomRead: {
        const std::size_t words = n.rom.size() - 1;
        std::string values;
        for (std::size_t k = 0; k < words; ++k) values += (k ? ", " : "") + std::to_string(rom_word(n, id, n.rom[k]));
        names_[id] = rom_lines(n, values, rom_word(n, id, n.rom.back()), words);
        return;
      }
    }
    throw std::invalid_argument("xls front end: node " + std::to_string(id) + " has an operation it cannot lower");
  }

  // a * b as `width` bits (a and b `wa` and `wb` bits wide, both signed for a signed product), as
  // a call of the product function of that shape: through the XLS FFI, in Verilog an instance of
  // the module <package>_<s|u>mul_<wa>x<wb>_<width> (a * b; the flow writes it from the function's
  // name and body: scripts/flow/xls_units.py product_modules). Its delay is the flow's to set, a
  // whole clock period, so that the scheduler gives every product a stage of its own: on an FPGA
  // the multiplier block then has a pipeline register on each side to take in as its own, and the
  // adds after it are not timed through it.
  std::string multiply(bool is_signed, const std::string& a, int wa, const std::string& b, int wb, int width) {
    const char* op = is_signed ? "smul" : "umul";
    const std::string function = package_ + "_" + op + "_" + std::to_string(wa) + "x" + std::to_string(wb) + "_" + std::to_string(width);
    if (!product_functions_.count(function))
      product_functions_[function] = "#[ffi_proto(\"\"\"code_template: \"" + function + " {fn} (.a({a}), .b({b}), .p({return}))\"\n\"\"\")]\n"
                                     "fn " + function + "(a: " + bits(wa) + ", b: " + bits(wb) + ") -> " + bits(width) + " {\n"
                                     "  ret p: " + bits(width) + " = " + op + "(a, b)\n}\n";
    return line(width, "invoke(" + a + ", " + b + ", to_apply=" + function + ")");
  }

  // A piece of a factor: bits [offset, offset + width) of it, signed only for the top piece of
  // a signed factor (x = sum of piece * 2^offset, exactly).
  struct Piece {
    std::string name;
    int width;
    bool is_signed;
    int offset;
  };

  std::vector<Piece> pieces(const std::string& x, const Shape& shape) {
    const int limit = multiplier_width_;
    if (shape.width <= limit) return {{x, shape.width, shape.is_signed, 0}};
    // Unsigned pieces below a signed top one are a bit narrower, so that each still fits the
    // multiplier once zero-extended into a signed product.
    const int lower = shape.is_signed ? limit - 1 : limit;
    std::vector<Piece> out;
    int offset = 0;
    auto slice = [&](int start, int width) {
      return line(width, "bit_slice(" + x + ", start=" + std::to_string(start) + ", width=" + std::to_string(width) + ")");
    };
    while (shape.width - offset > limit) {
      out.push_back({slice(offset, lower), lower, false, offset});
      offset += lower;
    }
    out.push_back({slice(offset, shape.width - offset), shape.width - offset, shape.is_signed, offset});
    return out;
  }

  // One partial product, `width` bits. A piece of at most kThinPiece bits multiplies as a sum of
  // shifted copies of the other (LUTs), not a multiplier of its own.
  static constexpr int kThinPiece = 4;
  std::string partial(const Piece& a, const Piece& b, int width) {
    const bool is_signed = a.is_signed || b.is_signed;
    auto operand = [&](const Piece& p, int to) { return extend(p.name, {p.width, 0, p.is_signed}, to); };
    if (std::min(a.width, b.width) > kThinPiece) {
      const int wa = a.width + (is_signed && !a.is_signed), wb = b.width + (is_signed && !b.is_signed);
      const std::string full = multiply(is_signed, operand(a, wa), wa, operand(b, wb), wb, wa + wb);
      return extend(full, {wa + wb, 0, is_signed}, width);
    }
    const Piece& thin = a.width <= b.width ? a : b;
    const Piece& wide = a.width <= b.width ? b : a;
    const std::string other = operand(wide, width);
    std::string sum = literal(width, 0);
    for (int bit = 0; bit < thin.width; ++bit) {
      const std::string set = line(1, "bit_slice(" + thin.name + ", start=" + std::to_string(bit) + ", width=1)");
      const std::string shifted = bit ? line(width, "shll(" + other + ", " + literal(8, bit) + ")") : other;
      const std::string term = line(width, "sel(" + set + ", cases=[" + literal(width, 0) + ", " + shifted + "])");
      // The top bit of a signed piece weighs -2^(width - 1).
      const bool negative = thin.is_signed && bit == thin.width - 1;
      sum = line(width, std::string(negative ? "sub(" : "add(") + sum + ", " + term + ")");
    }
    return sum;
  }

  // a * b (factors of shapes `as`, `bs`: integers, both signed for a signed product) modulo
  // 2^width, as one smul/umul or, for factors wider than the multiplier, as the sum of the
  // pieces' partial products (exact modulo 2^width, as the product itself is).
  std::string product(const std::string& a, const Shape& as, const std::string& b, const Shape& bs, int width) {
    const bool is_signed = as.is_signed || bs.is_signed;
    if (multiplier_width_ <= 0 || (as.width <= multiplier_width_ && bs.width <= multiplier_width_)) {
      // A thin factor's product as its shifted adds, which the scheduler spreads over stages like
      // any others (as a product's call it would be one stage of LUT adders).
      if (std::min(as.width, bs.width) <= kThinPiece) return partial({a, as.width, as.is_signed, 0}, {b, bs.width, bs.is_signed, 0}, width);
      return multiply(is_signed, a, as.width, b, bs.width, width);
    }
    std::vector<std::string> terms;
    for (const Piece& pa : pieces(a, as))
      for (const Piece& pb : pieces(b, bs)) {
        const int shift = pa.offset + pb.offset;
        if (shift >= width) continue;
        std::string term = partial(pa, pb, width);
        if (shift > 0) term = line(width, "shll(" + term + ", " + literal(8, shift) + ")");
        terms.push_back(term);
      }
    // A balanced tree of adds, so that the scheduler can spread it over stages.
    while (terms.size() > 1) {
      std::vector<std::string> next;
      for (std::size_t k = 0; k + 1 < terms.size(); k += 2) next.push_back(line(width, "add(" + terms[k] + ", " + terms[k + 1] + ")"));
      if (terms.size() % 2) next.push_back(terms.back());
      terms = std::move(next);
    }
    return terms[0];
  }

  uint64_t rom_word(const TraceNode& n, int id, int node) const {
    const TraceNode& word = graph_.nodes[node];
    if (word.op != TraceOp::Literal)
      throw std::invalid_argument("xls front end: ROM word " + std::to_string(node) + " of node " + std::to_string(id) +
                                  " is not a constant");
    const int64_t aligned = word.literal << (n.shape.frac - word.shape.frac);
    const uint64_t mask = n.shape.width >= 64 ? ~uint64_t{0} : (uint64_t{1} << n.shape.width) - 1;
    return static_cast<uint64_t>(aligned) & mask;
  }

  const TraceGraph& graph_;
  int multiplier_width_ = 0;
  std::string package_;
  std::map<std::string, std::string> product_functions_;  // by name: each product function's IR
  std::vector<bool> reachable_;
  std::vector<std::string> names_;
  std::ostringstream body_;
  int counter_ = 0;
};

// The function (see XlsFunctionEmitter::emit); products wider than `multiplier_width` as partial
// products (see XlsFunctionEmitter).
inline std::string emit_xls_function(const TraceGraph& graph, const std::string& package, const std::string& name,
                                     int multiplier_width = 0) {
  return XlsFunctionEmitter(graph, multiplier_width).emit(package, name);
}

}  // namespace hls
