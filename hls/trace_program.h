// A recorded kernel (hls/trace.h) compiled for fast bit-exact C-simulation over many lanes.
//
// hls::Fixed carries its format in every value, so each operation recomputes its result's shape
// and checks its width: in the accumulator's inner loop that bookkeeping costs several times the
// arithmetic. In a TraceGraph every node's shape is already known, so TraceProgram resolves
// shapes, alignment shifts and target formats once per node, keeps only the raw integers, and
// evaluates the graph node by node, each node a loop over a batch of lanes (as the hardware's
// lanes take one broadcast ASL entry against P pixels), a chain of nodes whose intermediate
// values nothing else reads as one loop that keeps them in registers (hls/trace_fusion.h). The semantics stay those of
// hls/fixed.h: additions, products, comparisons and selects are the alignment shifts its rules
// define; quantisation and the square root take the common case of its rules resolved per node
// (the same shift, rounding and range, fixed.h's own floor_sqrt) and hand any lane that leaves
// the range to the hls::Fixed function, which saturates or wraps and counts the event; the
// other operations (addresses, fractions) call the hls::Fixed function on every lane. Outputs
// equal evaluate_trace()'s bit for bit and count the same saturation events.
#pragma once

#include "hls/trace.h"
#include "hls/trace_fusion.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <immintrin.h>

// GCC makes one resolver of an inline function's clones for the whole program; clang emits one
// per translation unit, which the linker refuses, so there the build's -march alone is used.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define HLS_AVX512_CLONE __attribute__((target_clones("arch=x86-64-v4", "default")))
#else
#define HLS_AVX512_CLONE
#endif

namespace hls {

class TraceProgram {
 public:
  // The values of every evaluated node over the lanes (one set per thread), and the constants.
  using Registers = std::vector<int64_t>;

  TraceProgram(const TraceGraph& graph, int lanes) : lanes_(lanes) {
    const std::vector<bool> reachable = graph.reachable();
    // Chains run as one step (hls/trace_fusion.h): each node reads what it reads itself, a
    // chain's root what the chain reads, and the nodes inside a chain get no step.
    const std::vector<Fusion> fusions = find_fusions(graph, reachable, [&](const TraceNode& n) {
      Step probe{n.op, -1, {}, {}, graph.nodes[n.operands[0]].shape, n.format, 0, {}, {}};
      resolve_fast_path(probe);
      return probe.fast && (n.op == TraceOp::Quantize || probe.radicand_bits <= 44);
    });
    std::vector<bool> absorbed(graph.nodes.size(), false);
    std::vector<std::vector<int>> reads(graph.nodes.size());
    for (std::size_t id = 0; id < graph.nodes.size(); ++id) {
      for (int inside : fusions[id].absorbed) absorbed[inside] = true;
      reads[id] = fusions[id].op == FusedOp::None ? graph.nodes[id].operands : fusions[id].operands;
    }
    // Registers are reused: a step's value is dropped after the last step that reads it, so that
    // the values live at once over a batch of lanes stay in the L1 cache. Inputs, constants and
    // outputs keep theirs (inputs and outputs are read between runs).
    std::vector<std::size_t> last_read(graph.nodes.size(), 0);
    std::vector<bool> kept(graph.nodes.size(), false);
    for (std::size_t id = 0; id < graph.nodes.size(); ++id) {
      if (!reachable[id] || absorbed[id]) continue;
      for (int operand : reads[id]) last_read[operand] = id;
      kept[id] = graph.nodes[id].op == TraceOp::Input || graph.nodes[id].op == TraceOp::Literal;
    }
    for (const auto& output : graph.outputs) kept[output.second] = true;
    std::vector<int> register_of(graph.nodes.size(), -1), free_registers;
    auto allocate = [&](std::size_t id) {
      if (!kept[id] && !free_registers.empty()) {
        register_of[id] = free_registers.back();
        free_registers.pop_back();
      } else {
        register_of[id] = registers_++ * lanes_;
      }
      return register_of[id];
    };
    auto release_operands = [&](std::size_t id) {  // after the step's result is allocated: no step runs in place
      const std::vector<int>& operands = reads[id];
      for (std::size_t k = 0; k < operands.size(); ++k) {
        const int operand = operands[k];
        const bool first_mention = std::find(operands.begin(), operands.begin() + k, operand) == operands.begin() + k;
        if (!kept[operand] && last_read[operand] == id && first_mention) free_registers.push_back(register_of[operand]);
      }
    };
    std::vector<std::pair<int, int64_t>> literals;  // register, raw
    for (std::size_t id = 0; id < graph.nodes.size(); ++id) {
      const TraceNode& n = graph.nodes[id];
      if (n.op == TraceOp::Input) {
        inputs_.push_back({n.name, n.shape, allocate(id)});
        continue;
      }
      if (!reachable[id] || absorbed[id]) continue;
      if (n.op == TraceOp::Literal) {
        literals.push_back({allocate(id), n.literal});
        continue;
      }
      if (fusions[id].op != FusedOp::None) {
        Step step = fused_step(graph, n, fusions[id]);
        for (std::size_t k = 0; k < reads[id].size(); ++k) step.operands[k] = register_of[reads[id][k]];
        if (step.fused == FusedOp::MultiplyAccumulate) {
          for (std::size_t c = 0; c < step.channels.size(); ++c) step.channels[c].result = allocate(fusions[id].channels[c].root);
          step.result = step.channels.back().result;
        } else {
          step.result = allocate(id);
        }
        release_operands(id);
        steps_.push_back(std::move(step));
        continue;
      }
      Step step{n.op, -1, {}, {}, graph.nodes[n.operands[0]].shape, n.format, n.limit, n.aux, {}};
      // Add, Sub and Select align their operands to the result's fraction bits, Less to the finer one's.
      const int aligned_frac = n.op == TraceOp::Less ? std::max(graph.nodes[n.operands[0]].shape.frac,
                                                                graph.nodes[n.operands[1]].shape.frac)
                                                     : n.shape.frac;
      step.operand_count = static_cast<int>(n.operands.size());
      for (std::size_t k = 0; k < n.operands.size(); ++k) {
        step.operands[k] = register_of[n.operands[k]];
        step.shifts[k] = aligned_frac - graph.nodes[n.operands[k]].shape.frac;
      }
      if (n.op == TraceOp::RomRead)
        for (int word : n.rom) step.rom.push_back(rom_word(graph, n, word));
      if (n.op == TraceOp::Quantize || n.op == TraceOp::Sqrt) resolve_fast_path(step);
      if (n.op == TraceOp::Mul) step.narrow = narrow_product(graph.nodes[n.operands[0]].shape, graph.nodes[n.operands[1]].shape);
      step.result = allocate(id);
      release_operands(id);
      steps_.push_back(std::move(step));
    }
    initial_.assign(static_cast<std::size_t>(registers_) * lanes_, 0);
    for (const auto& [offset, raw] : literals) std::fill_n(initial_.begin() + offset, lanes_, raw);
    for (const auto& [name, node] : graph.outputs) outputs_.push_back({name, graph.nodes[node].shape, register_of[node]});
  }

  int lanes() const { return lanes_; }
  // The steps a run takes, each a loop over the lanes (a chain of nodes is one step).
  std::size_t steps() const { return steps_.size(); }
  Registers registers() const { return initial_; }

  // The input named `name`: its index for input(), and its shape (the raw values' format).
  int input_index(const std::string& name) const {
    for (std::size_t k = 0; k < inputs_.size(); ++k)
      if (inputs_[k].name == name) return static_cast<int>(k);
    throw std::invalid_argument("trace program: no input '" + name + "'");
  }
  const Shape& input_shape(int index) const { return inputs_[index].shape; }
  // The lanes of an input, to fill before run(), and of an output (in graph order) after it.
  int64_t* input(Registers& r, int index) const { return r.data() + inputs_[index].offset; }
  const int64_t* output(const Registers& r, int index) const { return r.data() + outputs_[index].offset; }
  const Shape& output_shape(int index) const { return outputs_[index].shape; }

  // Makes the output with index `output` be computed into the lanes of input `input`, for a value
  // carried from one run to the next (the accumulator's running sum B): no copy between runs.
  // Allowed when both have one shape and no step reads the input once the output is computed.
  void carry(int output, int input) {
    const int from = outputs_[output].offset, to = inputs_[input].offset;
    const std::string what = "trace program: output '" + outputs_[output].name + "' cannot carry input '" + inputs_[input].name + "': ";
    if (outputs_[output].shape != inputs_[input].shape) throw std::invalid_argument(what + "their shapes differ");
    std::size_t producer = steps_.size();
    for (std::size_t k = 0; k < steps_.size(); ++k) {
      if (steps_[k].result == from) producer = k;
      for (const Channel& channel : steps_[k].channels)
        if (channel.result == from) producer = k;
    }
    if (producer == steps_.size()) throw std::invalid_argument(what + "no step computes the output");
    // A chain reads each lane before it stores that lane's result: its own read of the input is
    // safe in place (the Quantize and Sqrt steps read their operand again after storing).
    for (std::size_t k = producer + (steps_[producer].fused == FusedOp::None ? 0 : 1); k < steps_.size(); ++k)
      for (int j = 0; j < steps_[k].operand_count; ++j)
        if (steps_[k].operands[j] == to) throw std::invalid_argument(what + "the input is read after the output is computed");
    if (steps_[producer].result == from) steps_[producer].result = to;
    for (Channel& channel : steps_[producer].channels)
      if (channel.result == from) channel.result = to;
    for (std::size_t k = producer + 1; k < steps_.size(); ++k)
      for (int j = 0; j < steps_[k].operand_count; ++j)
        if (steps_[k].operands[j] == from) steps_[k].operands[j] = to;
    for (Port& port : outputs_)
      if (port.offset == from) port.offset = to;
  }

  // Makes input `input` one value for every lane, read from its first lane (input(r, input)[0]):
  // an ASL entry's fields, broadcast to the lanes as in the hardware, without filling a batch of
  // lanes with copies each run. Allowed when only subtractions and products read it (also inside
  // a chain), and not both of their operands.
  void broadcast(int input) {
    const int offset = inputs_[input].offset;
    const std::string what = "trace program: input '" + inputs_[input].name + "' cannot be broadcast: ";
    std::vector<unsigned> masks(steps_.size(), 0);
    for (std::size_t i = 0; i < steps_.size(); ++i) {
      const Step& step = steps_[i];
      for (int k = 0; k < step.operand_count; ++k)
        if (step.operands[k] == offset) masks[i] |= 1u << k;
      if (masks[i] == 0) continue;
      const unsigned allowed = step.fused != FusedOp::None ? step.broadcastable
                               : step.op == TraceOp::Sub || step.op == TraceOp::Mul ? 3u : 0u;
      if ((masks[i] & ~allowed) != 0) throw std::invalid_argument(what + "an operation other than - and * reads it");
      if (!broadcast_operands_allowed(step, step.broadcast | masks[i]))
        throw std::invalid_argument(what + "both operands of an operation are broadcast");
    }
    for (std::size_t i = 0; i < steps_.size(); ++i) steps_[i].broadcast |= masks[i];
  }

  // Evaluates the graph on lanes [0, active). With GCC compiled twice, chosen when the program
  // starts: for AVX-512 (8 lanes of int64, a 64-bit multiply, 64-bit conversions: about 10 %
  // faster on the bunny) and for the build's own -march (HLS_AVX512_CLONE).
  HLS_AVX512_CLONE void run(Registers& r, int active) const {
    int64_t* base = r.data();
    for (const Step& s : steps_) {
      int64_t* out = base + s.result;
      const int64_t* a = base + s.operands[0];
      const int64_t* b = base + s.operands[1];
      const int64_t* c = base + s.operands[2];
      const int sa = s.shifts[0], sb = s.shifts[1], sc = s.shifts[2];
      const Shape& shape = s.operand_shape;
      if (s.fused == FusedOp::SquaredDistance) {
        run_squared_distance(s, base, out, active);
        continue;
      }
      if (s.fused == FusedOp::MultiplyAccumulate) {
        run_multiply_accumulate(s, base, active);
        continue;
      }
      if (s.fused == FusedOp::LaneChain) {
        run_lane_chain(s, a, out, active);
        continue;
      }
      switch (s.op) {
        case TraceOp::Input:
        case TraceOp::Literal: break;
        case TraceOp::Add: for (int i = 0; i < active; ++i) out[i] = (a[i] << sa) + (b[i] << sb); break;
        case TraceOp::Sub:
          if (s.broadcast == 2u) {
            const int64_t subtrahend = b[0] << sb;
            for (int i = 0; i < active; ++i) out[i] = (a[i] << sa) - subtrahend;
          } else if (s.broadcast == 1u) {
            const int64_t minuend = a[0] << sa;
            for (int i = 0; i < active; ++i) out[i] = minuend - (b[i] << sb);
          } else {
            for (int i = 0; i < active; ++i) out[i] = (a[i] << sa) - (b[i] << sb);
          }
          break;
        case TraceOp::Neg: for (int i = 0; i < active; ++i) out[i] = -a[i]; break;
        case TraceOp::Mul: run_mul(s, a, b, out, active); break;
        case TraceOp::Less: for (int i = 0; i < active; ++i) out[i] = (a[i] << sa) < (b[i] << sb); break;
        case TraceOp::Select: for (int i = 0; i < active; ++i) out[i] = a[i] != 0 ? b[i] << sb : c[i] << sc; break;
        case TraceOp::Quantize:
        case TraceOp::Sqrt: run_rounding(s, a, out, active); break;
        case TraceOp::Fraction:
          for (int i = 0; i < active; ++i) out[i] = fractional_part(Fixed(a[i], shape), s.format).raw();
          break;
        case TraceOp::LinearAddress:
          if (shape.frac >= 0 && shape.frac < 63) {  // linear_address(Fixed) of hls/fixed.h, its shift resolved
            const int64_t limit = s.limit;
            const int frac = shape.frac;
            for (int i = 0; i < active; ++i) out[i] = a[i] < 0 ? limit : std::min(a[i] >> frac, limit);
          } else {
            for (int i = 0; i < active; ++i) out[i] = linear_address(Fixed(a[i], shape), s.limit);
          }
          break;
        case TraceOp::LogAddress:
          for (int i = 0; i < active; ++i) out[i] = log2_address(Fixed(a[i], shape), s.aux[0], s.aux[1], s.aux[2]);
          break;
        case TraceOp::IndexAdd: for (int i = 0; i < active; ++i) out[i] = a[i] + s.aux[0]; break;
        case TraceOp::RomRead: run_read(s, base, a, active); break;
      }
    }
  }

 private:
  // A channel of a MultiplyAccumulate step: its result's register, the alignment of b and of the
  // product to the sum, and the sum's quantisation as Quantize's fast path (a right shift).
  struct Channel {
    int result = -1;
    int b_shift = 0, product_shift = 0, shift = 0;
    int64_t half = 0, lo = 0, hi = 0;
    Shape sum_shape;
    Format format;
  };
  struct Step {
    TraceOp op;
    int result;                   // register offsets
    std::array<int, 7> operands;  // the first operand_count are read; the others are 0
    std::array<int, 6> shifts;    // left shifts aligning each operand
    Shape operand_shape;          // the first operand's (for the operations run through hls::Fixed)
    Format format;
    uint32_t limit;
    std::vector<int> aux;
    std::vector<int64_t> rom;     // RomRead: the words in the result's shape, then "beyond"
    // Quantize and Sqrt: when every operand value allows it (`fast`), the operation as one
    // shift (left when positive for Sqrt, right for Quantize), a rounding `half` and the
    // target's range; a value outside the range takes the hls::Fixed function, which saturates
    // or wraps and counts the event.
    bool fast = false;
    int radicand_bits = 64;       // Sqrt, fast path: every radicand (after the shift) is below 2^radicand_bits
    int shift = 0;
    int64_t half = 0, lo = 0, hi = 0;
    Narrow narrow = Narrow::No;   // Mul: both operands at most 32 bits wide (as int32 or uint32)
    int operand_count = 0;
    unsigned broadcast = 0;       // the operands that are one value for all lanes (bit k: operand k; broadcast())
    // A chain run as one step (hls/trace_fusion.h): its operation, which operands may be
    // broadcast, the shifts of its sums (SquaredDistance), and (MultiplyAccumulate) its channels
    // with their words: `rom` for one channel, `rows` for several.
    FusedOp fused = FusedOp::None;
    unsigned broadcastable = 0;
    std::array<int, 4> sum_shifts = {};
    std::vector<Channel> channels = {};  // MultiplyAccumulate
    bool channels_agree = false;  // MultiplyAccumulate: every channel's quantisation and alignment the first's
    std::vector<Step> chain = {};   // LaneChain: its operations, each with its parameters above; `constant` a product's literal
    int64_t constant = 0;
    std::vector<int32_t> rows = {};  // MultiplyAccumulate of several channels: their ROM words, four an address (the last unused)
  };

  // The step of a chain rooted at node `root` (its operands' registers filled in by the caller).
  static Step fused_step(const TraceGraph& graph, const TraceNode& root, const Fusion& f) {
    Step step{root.op, -1, {}, f.shifts, Shape{}, root.format, 0, {}, {}};
    step.fused = f.op;
    step.operand_count = static_cast<int>(f.operands.size());
    step.broadcastable = f.broadcastable;
    step.narrow = f.narrow;
    step.sum_shifts = f.sum_shifts;
    for (int id : f.chain) {
      const TraceNode& n = graph.nodes[id];
      const int lane = lane_operand(graph, id, [](const TraceNode&) { return true; });
      Step op{n.op, -1, {}, {}, graph.nodes[lane].shape, n.format, n.limit, {}, {}};
      if (n.op == TraceOp::Quantize || n.op == TraceOp::Sqrt) resolve_fast_path(op);
      if (n.op == TraceOp::Mul) {
        const int literal = n.operands[0] == lane ? n.operands[1] : n.operands[0];
        op.constant = graph.nodes[literal].literal;
        op.narrow = narrow_product(graph.nodes[lane].shape, graph.nodes[literal].shape);
      }
      step.chain.push_back(std::move(op));
    }
    for (const AccumulatedChannel& c : f.channels) {
      Step quantize{TraceOp::Quantize, -1, {}, {}, c.sum_shape, graph.nodes[c.root].format, 0, {}, {}};
      resolve_fast_path(quantize);  // find_fusions took the sum's quantisation only as a right shift
      step.channels.push_back({-1, c.b_shift, c.product_shift, quantize.shift, quantize.half, quantize.lo, quantize.hi, c.sum_shape,
                               quantize.format});
    }
    step.channels_agree = std::all_of(step.channels.begin(), step.channels.end(), [&](const Channel& ch) {
      const Channel& first = step.channels.front();
      return ch.b_shift == first.b_shift && ch.product_shift == first.product_shift && ch.shift == first.shift &&
             ch.half == first.half && ch.lo == first.lo && ch.hi == first.hi && ch.sum_shape.is_signed == first.sum_shape.is_signed;
    });
    if (f.channels.size() == 1 && f.channels[0].rom_read >= 0) {
      const TraceNode& read = graph.nodes[f.channels[0].rom_read];
      for (int word : read.rom) step.rom.push_back(rom_word(graph, read, word));
    } else if (f.channels.size() > 1) {
      const std::size_t words = graph.nodes[f.channels[0].rom_read].rom.size();
      step.rows.assign(4 * words, 0);
      for (std::size_t c = 0; c < f.channels.size(); ++c) {
        const TraceNode& read = graph.nodes[f.channels[c].rom_read];
        for (std::size_t a = 0; a < words; ++a) step.rows[4 * a + c] = static_cast<int32_t>(rom_word(graph, read, read.rom[a]));
      }
    }
    return step;
  }

  // Whether `mask` leaves at least one operand of each subtraction and product a lane value.
  static bool broadcast_operands_allowed(const Step& step, unsigned mask) {
    if (step.fused == FusedOp::MultiplyAccumulate) return (mask & 6u) != 6u;
    for (unsigned pair = 3u; pair < 64u; pair <<= 2)
      if ((mask & pair) == pair) return false;
    return true;
  }

  // A product as the step's `narrow` reads its operands: their low 32 bits (signed or unsigned)
  // into 64, or all 64 bits.
  template <Narrow N>
  [[gnu::always_inline]] static int64_t product(int64_t a, int64_t b) {
    if constexpr (N == Narrow::Unsigned) return static_cast<int64_t>(uint64_t{static_cast<uint32_t>(a)} * static_cast<uint32_t>(b));
    else if constexpr (N == Narrow::Signed) return int64_t{static_cast<int32_t>(a)} * static_cast<int32_t>(b);
    else return a * b;
  }

  // Lane by lane; for narrow operands the vector instruction that does just that where the build
  // has it (GCC does not find it).
  template <Narrow N>
  [[gnu::always_inline]] static void run_product(const int64_t* a, const int64_t* b, int64_t* out, int active) {
    int i = 0;
#if defined(__AVX2__)
    if constexpr (N != Narrow::No)
      for (; i + 4 <= active; i += 4) {
        const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + i));
        const __m256i y = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + i));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), N == Narrow::Unsigned ? _mm256_mul_epu32(x, y) : _mm256_mul_epi32(x, y));
      }
#endif
    for (; i < active; ++i) out[i] = product<N>(a[i], b[i]);
  }
  // The lanes of `a` times one factor for all of them.
  template <Narrow N>
  [[gnu::always_inline]] static void run_product_by(const int64_t* a, int64_t factor, int64_t* out, int active) {
    for (int i = 0; i < active; ++i) out[i] = product<N>(a[i], factor);
  }
  // The step's product, by its width and whether an operand is broadcast (a product is symmetric:
  // the broadcast factor goes second).
  [[gnu::always_inline]] static void run_mul(const Step& s, const int64_t* a, const int64_t* b, int64_t* out, int active) {
    auto run = [&]<Narrow N>() {
      if (s.broadcast == 1u) run_product_by<N>(b, a[0], out, active);
      else if (s.broadcast == 2u) run_product_by<N>(a, b[0], out, active);
      else run_product<N>(a, b, out, active);
    };
    if (s.narrow == Narrow::Unsigned) run.template operator()<Narrow::Unsigned>();
    else if (s.narrow == Narrow::Signed) run.template operator()<Narrow::Signed>();
    else run.template operator()<Narrow::No>();
  }

  // A chain's operand k at lane i (lane 0 for a broadcast operand).
  [[gnu::always_inline]] static int64_t operand_at(const Step& s, const int64_t* base, int k, int i) {
    return base[s.operands[k] + ((s.broadcast >> k) & 1u ? 0 : i)];
  }

#if defined(__AVX2__)
  [[gnu::always_inline]] static __m256i load4(const int64_t* p) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)); }
  [[gnu::always_inline]] static __m128i shift_count(int shift) { return _mm_cvtsi32_si128(shift); }
  [[gnu::always_inline]] static __m256i shift_left4(__m256i x, __m128i count) { return _mm256_sll_epi64(x, count); }
  // An arithmetic right shift (AVX2 has none for 64 bits): a logical one of the value with its
  // sign's bits flipped, flipped back.
  [[gnu::always_inline]] static __m256i shift_right_signed4(__m256i x, __m128i count) {
    const __m256i sign = _mm256_cmpgt_epi64(_mm256_setzero_si256(), x);
    return _mm256_xor_si256(_mm256_srl_epi64(_mm256_xor_si256(x, sign), count), sign);
  }
  template <Narrow N>
  [[gnu::always_inline]] static __m256i product4(__m256i x, __m256i y) {
    return N == Narrow::Unsigned ? _mm256_mul_epu32(x, y) : _mm256_mul_epi32(x, y);
  }
#endif

  // SquaredDistance: sum_k (x_k - e_k)^2 with the nodes' alignment shifts; four lanes at a time
  // where the e_k are broadcast (the accumulator's ASL entry), any operands lane by lane.
  template <Narrow N>
  [[gnu::always_inline]] static void run_squared_distance(const Step& s, const int64_t* base, int64_t* out, int active) {
    const std::array<int, 6>& sh = s.shifts;
    const std::array<int, 4>& ss = s.sum_shifts;
    int i = 0;
#if defined(__AVX2__)
    if (s.broadcast == 0b101010u) {
      const int64_t* x0 = base + s.operands[0];
      const int64_t* x1 = base + s.operands[2];
      const int64_t* x2 = base + s.operands[4];
      const __m128i c0 = shift_count(sh[0]), c1 = shift_count(sh[2]), c2 = shift_count(sh[4]), t0 = shift_count(ss[0]),
                    t1 = shift_count(ss[1]), t2 = shift_count(ss[2]), t3 = shift_count(ss[3]);
      const __m256i e0 = _mm256_set1_epi64x(base[s.operands[1]] << sh[1]), e1 = _mm256_set1_epi64x(base[s.operands[3]] << sh[3]),
                    e2 = _mm256_set1_epi64x(base[s.operands[5]] << sh[5]);
      for (; i + 4 <= active; i += 4) {
        const __m256i d0 = _mm256_sub_epi64(shift_left4(load4(x0 + i), c0), e0);
        const __m256i d1 = _mm256_sub_epi64(shift_left4(load4(x1 + i), c1), e1);
        const __m256i d2 = _mm256_sub_epi64(shift_left4(load4(x2 + i), c2), e2);
        const __m256i pair = _mm256_add_epi64(shift_left4(product4<N>(d0, d0), t0), shift_left4(product4<N>(d1, d1), t1));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i),
                            _mm256_add_epi64(shift_left4(pair, t2), shift_left4(product4<N>(d2, d2), t3)));
      }
    }
#endif
    for (; i < active; ++i) {
      auto square = [&](int k) {
        const int64_t d = (operand_at(s, base, 2 * k, i) << sh[2 * k]) - (operand_at(s, base, 2 * k + 1, i) << sh[2 * k + 1]);
        return product<N>(d, d);
      };
      out[i] = (((square(0) << ss[0]) + (square(1) << ss[1])) << ss[2]) + (square(2) << ss[3]);
    }
  }
  static void run_squared_distance(const Step& s, const int64_t* base, int64_t* out, int active) {
    if (s.narrow == Narrow::Unsigned) run_squared_distance<Narrow::Unsigned>(s, base, out, active);
    else run_squared_distance<Narrow::Signed>(s, base, out, active);  // find_fusions takes no wider square
  }

  // MultiplyAccumulate: for each of N channels quantize(b_c + w_c * f_c), w_c a lane value (one
  // channel) or channel c's ROM word at a lane's address (one address for all); the quantisation
  // as Quantize's fast path, and each lane it leaves out of range through hls::quantize before
  // that lane is stored (a sum may be carried in place, its result in b_c's register).
  // How the channels' quantisations differ: not at all (the usual r, g and b of one format: one
  // set of constants, so that they stay in registers; the sum signed or not), or each its own.
  enum class Channels { SameSigned, SameUnsigned, Each };
  template <Narrow P, int N, Channels K>
  [[gnu::always_inline]] static void run_multiply_accumulate(const Step& s, int64_t* base, int active) {
    const bool from_rom = !s.rom.empty() || N > 1;
    const uint64_t beyond = N > 1 ? s.rows.size() / 4 - 1 : from_rom ? s.rom.size() - 1 : 0;
    auto address = [&](int i) { return std::min(static_cast<uint64_t>(base[s.operands[N] + i]), beyond); };
    auto word_at = [&](int c, int i) -> int64_t {
      if constexpr (N > 1) return s.rows[4 * address(i) + c];
      return from_rom ? s.rom[address(i)] : operand_at(s, base, N, i);
    };
    auto sum_at = [&](int c, int i) {
      const Channel& ch = s.channels[c];
      return (operand_at(s, base, c, i) << ch.b_shift) + (product<P>(word_at(c, i), operand_at(s, base, N + 1 + c, i)) << ch.product_shift);
    };
    auto quantized = [&](int c, int i) {
      const Channel& ch = s.channels[c];
      const int64_t sum = sum_at(c, i);
      const int64_t v = (sum + ch.half) >> ch.shift;
      return v < ch.lo || v > ch.hi ? quantize(Fixed(sum, ch.sum_shape), ch.format).raw() : v;
    };
    int i = 0;
#if defined(__AVX2__)
    if (s.broadcast == ((1u << N) - 1) << (N + 1)) {
      const int64_t* w = base + s.operands[N];
      __m256i factor[N], rounding[N], low[N], high[N], above[N];
      __m128i count[N], count_b[N], count_p[N];
      bool is_signed[N];
      const int64_t* sums[N];
      int64_t* results[N];
      for (int c = 0; c < N; ++c) {
        sums[c] = base + s.operands[c], results[c] = base + s.channels[c].result;
        const Channel& ch = s.channels[c];
        factor[c] = _mm256_set1_epi64x(base[s.operands[N + 1 + c]]);
        rounding[c] = _mm256_set1_epi64x(ch.half), low[c] = _mm256_set1_epi64x(ch.lo), high[c] = _mm256_set1_epi64x(ch.hi);
        above[c] = _mm256_set1_epi64x(~ch.hi);  // unsigned: v > hi exactly when v has a bit above hi's (hi + 1 a power of two)
        count[c] = shift_count(ch.shift), count_b[c] = shift_count(ch.b_shift), count_p[c] = shift_count(ch.product_shift);
        is_signed[c] = ch.sum_shape.is_signed;
      }
      for (; i + 4 <= active; i += 4) {
        __m256i x[N];
        if constexpr (N == 1) {
          auto word = [&](int lane) { return s.rom[address(lane)]; };
          x[0] = from_rom ? _mm256_set_epi64x(word(i + 3), word(i + 2), word(i + 1), word(i)) : load4(w + i);
        } else {
          // Four addresses' rows (the channels' words side by side), transposed to a vector a channel.
          auto row = [&](int lane) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(s.rows.data() + 4 * address(lane))); };
          const __m128i r0 = row(i), r1 = row(i + 1), r2 = row(i + 2), r3 = row(i + 3);
          const __m128i low01 = _mm_unpacklo_epi32(r0, r1), low23 = _mm_unpacklo_epi32(r2, r3);
          x[0] = _mm256_cvtepi32_epi64(_mm_unpacklo_epi64(low01, low23));
          x[1] = _mm256_cvtepi32_epi64(_mm_unpackhi_epi64(low01, low23));
          if constexpr (N > 2) x[2] = _mm256_cvtepi32_epi64(_mm_unpacklo_epi64(_mm_unpackhi_epi32(r0, r1), _mm_unpackhi_epi32(r2, r3)));
        }
#pragma GCC unroll 3
        for (int c = 0; c < N; ++c) {
          const int q = K == Channels::Each ? c : 0;  // the channel whose constants apply
          const __m256i sum = _mm256_add_epi64(
              _mm256_add_epi64(shift_left4(load4(sums[c] + i), count_b[q]), shift_left4(product4<P>(x[c], factor[c]), count_p[q])),
              rounding[q]);
          __m256i v, outside;
          if (K == Channels::SameSigned || (K == Channels::Each && is_signed[c])) {
            v = shift_right_signed4(sum, count[q]);
            outside = _mm256_or_si256(_mm256_cmpgt_epi64(v, high[q]), _mm256_cmpgt_epi64(low[q], v));
          } else {
            v = _mm256_srl_epi64(sum, count[q]);
            outside = _mm256_and_si256(v, above[q]);
          }
          if (!_mm256_testz_si256(outside, outside)) [[unlikely]] {
            alignas(32) int64_t lanes[4];
            for (int k = 0; k < 4; ++k) lanes[k] = quantized(c, i + k);
            v = _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes));
          }
          _mm256_storeu_si256(reinterpret_cast<__m256i*>(results[c] + i), v);
        }
      }
    }
#endif
    for (; i < active; ++i) {
      int64_t v[N];
      for (int c = 0; c < N; ++c) v[c] = quantized(c, i);  // every channel's operands read before any result is stored
      for (int c = 0; c < N; ++c) base[s.channels[c].result + i] = v[c];
    }
  }
  template <Narrow P, Channels K>
  static void run_multiply_accumulate(const Step& s, int64_t* base, int active) {
    switch (s.channels.size()) {
      case 1: return run_multiply_accumulate<P, 1, K>(s, base, active);
      case 2: return run_multiply_accumulate<P, 2, K>(s, base, active);
      default: return run_multiply_accumulate<P, 3, K>(s, base, active);  // find_fusions joins at most three
    }
  }
  template <Narrow P>
  static void run_multiply_accumulate(const Step& s, int64_t* base, int active) {
    if (!s.channels_agree) run_multiply_accumulate<P, Channels::Each>(s, base, active);
    else if (s.channels.front().sum_shape.is_signed) run_multiply_accumulate<P, Channels::SameSigned>(s, base, active);
    else run_multiply_accumulate<P, Channels::SameUnsigned>(s, base, active);
  }
  static void run_multiply_accumulate(const Step& s, int64_t* base, int active) {
    if (s.narrow == Narrow::Unsigned) run_multiply_accumulate<Narrow::Unsigned>(s, base, active);
    else run_multiply_accumulate<Narrow::Signed>(s, base, active);  // find_fusions takes no wider product
  }

  // A LaneChain operation on one lane, as its own step computes it.
  static int64_t lane_operation(const Step& op, int64_t x) {
    switch (op.op) {
      case TraceOp::Mul:
        return op.narrow == Narrow::Unsigned ? product<Narrow::Unsigned>(x, op.constant) : product<Narrow::Signed>(x, op.constant);
      case TraceOp::LinearAddress: return x < 0 ? op.limit : std::min<int64_t>(x >> op.operand_shape.frac, op.limit);
      default: {  // Quantize, Sqrt: the fast path, and hls::Fixed's function outside the target's range
        int64_t v;
        if (op.op == TraceOp::Quantize) {
          v = op.shift > 0 ? (x + op.half) >> op.shift : x << -op.shift;
        } else {
          const uint64_t radicand = x > 0 ? static_cast<uint64_t>(x) : 0;
          v = static_cast<int64_t>(fixed_detail::floor_sqrt(op.shift > 0 ? radicand << op.shift : radicand >> -op.shift));
        }
        return v >= op.lo && v <= op.hi ? v : through_fixed(op, x);
      }
    }
  }

  // LaneChain: the operations one after the other on 32 lanes held in registers (eight vectors of
  // four: more roots in flight than with four, 5 % less of fixed mode on Zen 3 though some spill),
  // each operation's fast path as its own step's (the root through single precision, as
  // run_rounding's 44-bit path); a strip where an operation leaves its range takes
  // lane_operation() on that operation's inputs. The last lanes go through lane_operation().
  static void run_lane_chain(const Step& s, const int64_t* in, int64_t* out, int active) {
    if (s.broadcast != 0) {  // one value for every lane (each lane still counts its events)
      for (int lane = 0; lane < active; ++lane) {
        int64_t x = in[0];
        for (const Step& op : s.chain) x = lane_operation(op, x);
        out[lane] = x;
      }
      return;
    }
    int i = 0;
#if defined(__AVX2__)
    constexpr int kVectors = 8, kStrip = 4 * kVectors;
    const __m256i zero = _mm256_setzero_si256();
    for (; i + kStrip <= active; i += kStrip) {
      __m256i v[kVectors];
#pragma GCC unroll 8
      for (int k = 0; k < kVectors; ++k) v[k] = load4(in + i + 4 * k);
      for (const Step& op : s.chain) {
        const __m256i lo = _mm256_set1_epi64x(op.lo), hi = _mm256_set1_epi64x(op.hi);
        __m256i x[kVectors], outside = zero;
#pragma GCC unroll 8
        for (int k = 0; k < kVectors; ++k) x[k] = v[k];
        switch (op.op) {
          case TraceOp::Mul: {
            const __m256i c = _mm256_set1_epi64x(op.constant);
#pragma GCC unroll 8
            for (int k = 0; k < kVectors; ++k) v[k] = op.narrow == Narrow::Unsigned ? _mm256_mul_epu32(v[k], c) : _mm256_mul_epi32(v[k], c);
            break;
          }
          case TraceOp::LinearAddress: {
            const __m128i frac = shift_count(op.operand_shape.frac);
            const __m256i limit = _mm256_set1_epi64x(op.limit);
#pragma GCC unroll 8
            for (int k = 0; k < kVectors; ++k) {
              const __m256i shifted = _mm256_srl_epi64(v[k], frac);
              const __m256i beyond = _mm256_or_si256(_mm256_cmpgt_epi64(zero, v[k]), _mm256_cmpgt_epi64(shifted, limit));
              v[k] = _mm256_blendv_epi8(shifted, limit, beyond);
            }
            break;
          }
          case TraceOp::Quantize: {
            const __m256i half = _mm256_set1_epi64x(op.half), above = _mm256_set1_epi64x(~op.hi);
            const __m128i count = shift_count(std::abs(op.shift));
            if (op.shift > 0 && !op.operand_shape.is_signed) {
              // Non-negative values: a logical shift, and v > hi exactly when v has a bit above
              // hi's (hi + 1 is a power of two), as run_rounding.
#pragma GCC unroll 8
              for (int k = 0; k < kVectors; ++k) {
                v[k] = _mm256_srl_epi64(_mm256_add_epi64(v[k], half), count);
                outside = _mm256_or_si256(outside, _mm256_and_si256(v[k], above));
              }
              break;
            }
#pragma GCC unroll 8
            for (int k = 0; k < kVectors; ++k) {
              if (op.shift <= 0) {
                v[k] = _mm256_sll_epi64(v[k], count);
              } else {
                v[k] = shift_right_signed4(_mm256_add_epi64(v[k], half), count);
              }
              outside = _mm256_or_si256(outside, _mm256_or_si256(_mm256_cmpgt_epi64(v[k], hi), _mm256_cmpgt_epi64(lo, v[k])));
            }
            break;
          }
          default: {  // Sqrt of a radicand below 2^44 (find_lane_chains takes no other)
            const __m128i left = shift_count(std::max(op.shift, 0)), right = shift_count(std::max(-op.shift, 0));
            const __m256i low_bits = _mm256_set1_epi64x((int64_t{1} << 22) - 1), one = _mm256_set1_epi64x(1);
            const __m256i gather_even = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
            const __m256 two_22 = _mm256_set1_ps(4194304.0f), one_half = _mm256_set1_ps(0.5f);
            // Each lane's radicand in two 22-bit halves, each exact as a float; their sum is the
            // radicand rounded once, as the int64 -> float conversion of run_rounding.
            auto to_floats = [&](__m256i a, __m256i b) {  // eight lanes below 2^31, as floats
              const __m128i pa = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(a, gather_even));
              const __m128i pb = _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(b, gather_even));
              return _mm256_cvtepi32_ps(_mm256_inserti128_si256(_mm256_castsi128_si256(pa), pb, 1));
            };
            __m256i radicand[kVectors];
#pragma GCC unroll 8
            for (int k = 0; k < kVectors; ++k) {
              const __m256i positive = _mm256_andnot_si256(_mm256_cmpgt_epi64(zero, v[k]), v[k]);
              radicand[k] = _mm256_srl_epi64(_mm256_sll_epi64(positive, left), right);
            }
#pragma GCC unroll 4
            for (int k = 0; k < kVectors; k += 2) {
              const __m256 high = to_floats(_mm256_srli_epi64(radicand[k], 22), _mm256_srli_epi64(radicand[k + 1], 22));
              const __m256 low = to_floats(_mm256_and_si256(radicand[k], low_bits), _mm256_and_si256(radicand[k + 1], low_bits));
              const __m256 f = _mm256_add_ps(_mm256_mul_ps(high, two_22), low);
              const __m256i root = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_sqrt_ps(f), one_half));
#pragma GCC unroll 2
              for (int j = 0; j < 2; ++j) {
                __m256i r = _mm256_cvtepu32_epi64(j == 0 ? _mm256_castsi256_si128(root) : _mm256_extracti128_si256(root, 1));
                r = _mm256_sub_epi64(r, _mm256_and_si256(_mm256_cmpgt_epi64(_mm256_mul_epu32(r, r), radicand[k + j]), one));
                v[k + j] = r;
                outside = _mm256_or_si256(outside, _mm256_cmpgt_epi64(r, hi));
              }
            }
            break;
          }
        }
        if (!_mm256_testz_si256(outside, outside)) [[unlikely]] {
          alignas(32) int64_t inputs[kStrip], results[kStrip];
#pragma GCC unroll 8
          for (int k = 0; k < kVectors; ++k) _mm256_store_si256(reinterpret_cast<__m256i*>(inputs + 4 * k), x[k]);
          for (int j = 0; j < kStrip; ++j) results[j] = lane_operation(op, inputs[j]);
#pragma GCC unroll 8
          for (int k = 0; k < kVectors; ++k) v[k] = _mm256_load_si256(reinterpret_cast<const __m256i*>(results + 4 * k));
        }
      }
#pragma GCC unroll 8
      for (int k = 0; k < kVectors; ++k) _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i + 4 * k), v[k]);
    }
#endif
    for (; i < active; ++i) {
      int64_t x = in[i];
      for (const Step& op : s.chain) x = lane_operation(op, x);
      out[i] = x;
    }
  }

  static void run_read(const Step& s, int64_t* base, const int64_t* address, int active) {
    const int64_t* words = s.rom.data();
    const uint64_t beyond = s.rom.size() - 1;
    int64_t* out = base + s.result;
    // Four scalar loads assembled into one vector store: a word stored lane by lane would stall
    // the next step's vector loads of it (a load is not forwarded from several stores), and
    // vpgatherqq is slower than the loads on AMD's Zen cores.
    int i = 0;
#if defined(__AVX2__)
    auto word = [&](int lane) { return words[std::min(static_cast<uint64_t>(address[lane]), beyond)]; };
    for (; i + 4 <= active; i += 4)
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), _mm256_set_epi64x(word(i + 3), word(i + 2), word(i + 1), word(i)));
#endif
    for (; i < active; ++i) out[i] = words[std::min(static_cast<uint64_t>(address[i]), beyond)];
  }

  // Whether 64-bit integers convert to single precision in vectors (AVX-512DQ; then run() is its
  // x86-64-v4 clone): without, the float root below is scalar and the double one is faster.
  static inline const bool kFloatConversionsVectorise =
#if defined(__x86_64__) && defined(__GNUC__)
      __builtin_cpu_supports("avx512dq");
#else
      false;
#endif

  // Quantize and Sqrt: the fast path over every lane (branch-free, its constants in registers),
  // then hls::Fixed's function for the lanes it leaves out of range, if any.
  [[gnu::always_inline]] static void run_rounding(const Step& s, const int64_t* a, int64_t* out, int active) {
    if (!s.fast) return run_through_fixed(s, a, out, active, [](int64_t) { return true; });
    const int shift = s.shift;
    const int64_t half = s.half, lo = s.lo, hi = s.hi;
    bool inside = true;
    if (s.op == TraceOp::Sqrt && s.radicand_bits <= 31) {
      // As below (the bound holds), in 32-bit lanes, which convert to floats in vectors everywhere.
      const int left = std::max(shift, 0), right = std::max(-shift, 0);
      uint32_t largest = 0;
      for (int i = 0; i < active; ++i) {
        const uint32_t x = static_cast<uint32_t>(((a[i] > 0 ? static_cast<uint64_t>(a[i]) : 0) << left) >> right);
        uint32_t r = static_cast<uint32_t>(static_cast<int32_t>(std::sqrt(static_cast<float>(static_cast<int32_t>(x))) + 0.5f));
        r -= r * r > x;
        out[i] = r;
        largest = std::max(largest, r);
      }
      inside = largest <= static_cast<uint64_t>(hi);
    } else if (s.op == TraceOp::Sqrt && s.radicand_bits <= 44 && kFloatConversionsVectorise) {
      // fixed.h's floor_sqrt through single precision: the radicand rounds to a float within a
      // relative 2^-24 and its root is rounded once more, so below 2^44 the float root is within
      // 2^22 * 1.5 * 2^-24 < 3/8 of the true root. Rounded to the nearest integer (adding 1/2 is
      // exact below 2^22) it is the floor or one above it, and one correction makes it exact.
      const int left = std::max(shift, 0), right = std::max(-shift, 0);
      uint64_t largest = 0;
      for (int i = 0; i < active; ++i) {
        const uint64_t x = ((a[i] > 0 ? static_cast<uint64_t>(a[i]) : 0) << left) >> right;
        uint64_t r = static_cast<uint64_t>(std::sqrt(static_cast<float>(static_cast<int64_t>(x))) + 0.5f);
        r -= r * r > x;
        out[i] = static_cast<int64_t>(r);
        largest = std::max(largest, r);
      }
      inside = largest <= static_cast<uint64_t>(hi);
    } else if (s.op == TraceOp::Sqrt && s.radicand_bits <= 52) {
      // fixed.h's floor_sqrt, in a form that vectorises: below 2^52 the radicand is the mantissa
      // of 2^52 + x, so it converts to a double exactly; the root rounded to the nearest integer
      // (the mantissa of 2^52 + root) is the floor or one above it, and the root (below 2^26)
      // squares in 32 x 32 -> 64 bits.
      constexpr double two_52 = 4503599627370496.0;
      constexpr uint64_t exponent_52 = 0x4330000000000000ull, mantissa = (uint64_t{1} << 52) - 1;
      const int left = std::max(shift, 0), right = std::max(-shift, 0);
      uint64_t largest = 0;
      for (int i = 0; i < active; ++i) {
        const uint64_t x = ((a[i] > 0 ? static_cast<uint64_t>(a[i]) : 0) << left) >> right;
        uint64_t r = std::bit_cast<uint64_t>(std::sqrt(std::bit_cast<double>(x | exponent_52) - two_52) + two_52) & mantissa;
        r -= uint64_t{static_cast<uint32_t>(r)} * static_cast<uint32_t>(r) > x;
        out[i] = static_cast<int64_t>(r);
        largest = std::max(largest, r);
      }
      inside = largest <= static_cast<uint64_t>(hi);
    } else if (s.op == TraceOp::Sqrt) {
      int64_t largest = 0;
      for (int i = 0; i < active; ++i) {
        const uint64_t x = a[i] > 0 ? static_cast<uint64_t>(a[i]) : 0;
        out[i] = static_cast<int64_t>(fixed_detail::floor_sqrt(shift > 0 ? x << shift : x >> -shift));
        largest = std::max(largest, out[i]);
      }
      inside = largest <= hi;
    } else if (shift > 0 && !s.operand_shape.is_signed) {
      // Non-negative values: a logical shift, and v > hi exactly when v has a bit above hi's
      // (hi + 1 is a power of two), which vectorises.
      const uint64_t above = ~static_cast<uint64_t>(hi);
      uint64_t outside = 0;
      for (int i = 0; i < active; ++i) {
        const uint64_t value = (static_cast<uint64_t>(a[i]) + static_cast<uint64_t>(half)) >> shift;
        out[i] = static_cast<int64_t>(value);
        outside |= value & above;
      }
      inside = outside == 0;
    } else {
      // The range check as a minimum and a maximum over the lanes, which vectorise.
      int64_t smallest = hi, largest = lo;
      if (shift > 0) {
        for (int i = 0; i < active; ++i) {
          out[i] = (a[i] + half) >> shift;
          smallest = std::min(smallest, out[i]), largest = std::max(largest, out[i]);
        }
      } else {
        for (int i = 0; i < active; ++i) {
          out[i] = a[i] << -shift;
          smallest = std::min(smallest, out[i]), largest = std::max(largest, out[i]);
        }
      }
      inside = smallest >= lo && largest <= hi;
    }
    if (!inside) [[unlikely]]
      run_through_fixed(s, a, out, active, [&](int64_t fast) { return fast < lo || fast > hi; });
  }
  // The step's hls::Fixed function on the lanes whose current `out` value `redo` selects.
  template <class Redo>
  [[gnu::noinline]] static void run_through_fixed(const Step& s, const int64_t* a, int64_t* out, int active, Redo redo) {
    for (int i = 0; i < active; ++i)
      if (redo(out[i])) out[i] = through_fixed(s, a[i]);
  }
  // A Quantize or Sqrt step's hls::Fixed function on one raw value (saturating or wrapping, counted).
  static int64_t through_fixed(const Step& s, int64_t raw) {
    const Fixed x(raw, s.operand_shape);
    return (s.op == TraceOp::Sqrt ? sqrt(x, s.format) : quantize(x, s.format)).raw();
  }

  // The common cases of quantize() and sqrt() of hls/fixed.h, resolved for the step's shapes:
  // quantize dropping 1..62 fraction bits or exactly shifting left within 64 bits (as Fixed's
  // own fast path), sqrt with a radicand below 2^63 and no shift of the root.
  static void resolve_fast_path(Step& s) {
    s.lo = s.format.min_raw(), s.hi = s.format.max_raw();
    if (s.op == TraceOp::Quantize) {
      s.shift = s.operand_shape.frac - s.format.frac;
      s.fast = s.shift > 0 ? s.shift < 63 : s.operand_shape.width - s.shift <= 63;
      if (s.shift > 0 && s.fast && s.format.quantization == Quantization::RoundHalfUp) s.half = int64_t{1} << (s.shift - 1);
      return;
    }
    const fixed_detail::SqrtScaling scaling = fixed_detail::sqrt_scaling(s.operand_shape.frac, s.format.frac);
    s.shift = scaling.right > 0 ? -std::min(scaling.right, 63) : scaling.left;
    s.fast = scaling.root_shift == 0 && (scaling.right > 0 || s.operand_shape.width + scaling.left <= 63);
    s.radicand_bits = scaling.right > 0 ? s.operand_shape.width - std::min(scaling.right, 63) : s.operand_shape.width + scaling.left;
  }

  struct Port {
    std::string name;
    Shape shape;
    int offset;
  };

  int lanes_;
  int registers_ = 0;
  std::vector<Step> steps_;
  std::vector<Port> inputs_, outputs_;
  Registers initial_;
};

}  // namespace hls
