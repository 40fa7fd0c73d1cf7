// The kernels instantiated with hls::Traced record their datapath; replaying the record with
// hls::Fixed, or running it compiled (hls::TraceProgram, sss::TracedAccumulator), must give the
// kernels' own Fixed results bit for bit, saturation counts included.
#include "hls/kernels/accumulator.h"
#include "hls/kernels/rd_rom.h"
#include "hls/kernels/sampler.h"
#include "hls/trace.h"
#include "hls/trace_program.h"
#include "hls/xls_ir.h"
#include "host/accel/profile.h"
#include "host/accel/traced_accumulator.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <random>
#include <regex>
#include <sstream>

using namespace hls;
using sss::load_profile;

namespace {

template <class Num>
RdRom<Num> decaying_rom(const RdRomFormats& f, TableMapping mapping, bool interpolate) {
  RdRom<Num> rom;
  rom.formats = f;
  rom.mapping = mapping;
  rom.interpolate = interpolate;
  rom.log_mantissa_bits = 3;
  const int size = 64;
  const double r_max = 2.0;
  rom.address_scale = constant<Num>(mapping == TableMapping::Radius          ? size / r_max
                                    : mapping == TableMapping::RadiusSquared ? size / (r_max * r_max)
                                                                             : 1.0 / (r_max * r_max),
                                    f.address);
  std::vector<Rgb<Num>> words;
  for (int i = 0; i < size; ++i) {
    const double v = std::exp(-0.1 * i) * f.entry.max_value();
    words.push_back({constant<Num>(v, f.entry), constant<Num>(0.5 * v, f.entry), constant<Num>(0.25 * v, f.entry)});
  }
  const Num zero = constant<Num>(0.0, f.entry);
  rom.table = Rom<Rgb<Num>>(words, {zero, zero, zero});
  return rom;
}

Fixed random_in(std::mt19937_64& rng, const Format& f, double lo, double hi) {
  return fixed_from_double(std::uniform_real_distribution<double>(lo, hi)(rng), f);
}

}  // namespace

TEST_CASE("trace: the recorded accumulator step replays bit for bit (every Rd mapping)", "[trace]") {
  const auto profile = load_profile("default");
  const AccumulatorFormats& f = profile->formats.accumulator;
  const Format& position = f.position;
  const Format& flux = profile->formats.compactor.flux;
  for (auto [mapping, interpolate] : {std::pair{TableMapping::Radius, false}, std::pair{TableMapping::Radius, true},
                                      std::pair{TableMapping::RadiusSquared, true},
                                      std::pair{TableMapping::LogRadiusSquared, false}}) {
    TraceGraph graph;
    {
      TraceScope scope(graph);
      const RdRom<Traced> rom = decaying_rom<Traced>(profile->formats.rd_rom, mapping, interpolate);
      Rgb<Traced> b{Traced::input("b_r", f.sum), Traced::input("b_g", f.sum), Traced::input("b_b", f.sum)};
      const Vec3<Traced> x{Traced::input("x", position), Traced::input("y", position), Traced::input("z", position)};
      const AslEntry<Traced> entry{{Traced::input("ex", position), Traced::input("ey", position), Traced::input("ez", position)},
                                   {Traced::input("fr", flux), Traced::input("fg", flux), Traced::input("fb", flux)}};
      accumulate(b, x, entry, rom, f);
      b.r.output("b_r"), b.g.output("b_g"), b.b.output("b_b");
    }
    const RdRom<Fixed> rom = decaying_rom<Fixed>(profile->formats.rd_rom, mapping, interpolate);
    std::mt19937_64 rng(17);
    for (int trial = 0; trial < 3000; ++trial) {
      std::map<std::string, Fixed> in;
      for (const char* name : {"x", "y", "z", "ex", "ey", "ez"}) in[name] = random_in(rng, position, -1.0, 1.0);
      for (const char* name : {"fr", "fg", "fb"}) in[name] = random_in(rng, flux, 0.0, 50.0);
      for (const char* name : {"b_r", "b_g", "b_b"}) in[name] = random_in(rng, f.sum, 0.0, 1000.0);
      Rgb<Fixed> b{in["b_r"], in["b_g"], in["b_b"]};
      accumulate(b, {in["x"], in["y"], in["z"]}, {{in["ex"], in["ey"], in["ez"]}, {in["fr"], in["fg"], in["fb"]}}, rom, f);
      const std::vector<Fixed> replay = evaluate_trace(graph, in);
      INFO("mapping " << int(mapping) << " trial " << trial);
      REQUIRE(replay[0].raw() == b.r.raw());
      REQUIRE(replay[1].raw() == b.g.raw());
      REQUIRE(replay[2].raw() == b.b.raw());
    }
    CHECK(graph.op_counts()[TraceOp::RomRead] == (interpolate ? 6 : 3));
  }
}

TEST_CASE("trace: the recorded sampler (directional and point lights, rsqrt) replays bit for bit, also compiled", "[trace]") {
  const auto profile = load_profile("default");
  const SamplerFormats& f = profile->formats.sampler;
  auto configure = [&](auto zero) {
    using Num = decltype(zero);
    SamplerConfig<Num> config;
    config.formats = f;
    config.one_minus_f0 = constant<Num>(1.0 - schlick_f0(1.3), f.fresnel);
    config.rsqrt_seeds = make_rsqrt_seed_rom<Num>(f.rsqrt);
    SamplerLight<Num> sun, lamp;
    sun.direction_or_position = {constant<Num>(0.6, f.normal), constant<Num>(0.0, f.normal), constant<Num>(0.8, f.normal)};
    sun.reference_distance = constant<Num>(1.0, f.light_position);
    lamp.is_point = true;
    lamp.direction_or_position = {constant<Num>(-2.0, f.light_position), constant<Num>(1.5, f.light_position),
                                  constant<Num>(0.5, f.light_position)};
    lamp.reference_distance = constant<Num>(2.55, f.light_position);
    for (int c = 0; c < 3; ++c) {
      sun.intensity[c] = constant<Num>(0.3 + 0.1 * c, f.intensity);
      lamp.intensity[c] = constant<Num>(0.2, f.intensity);
    }
    config.lights = {sun, lamp};
    return config;
  };
  TraceGraph graph;
  {
    TraceScope scope(graph);
    const SamplerConfig<Traced> config = configure(Traced());
    const StlEntry<Traced> entry{{Traced::input("x", f.position), Traced::input("y", f.position), Traced::input("z", f.position)},
                                 {Traced::input("nx", f.normal), Traced::input("ny", f.normal), Traced::input("nz", f.normal)},
                                 Traced()};
    const Traced coverage[2] = {Traced::input("coverage0", f.coverage), Traced::input("coverage1", f.coverage)};
    const Rgb<Traced> e = irradiance_at(entry, coverage, config);
    e.r.output("e_r"), e.g.output("e_g"), e.b.output("e_b");
  }
  const SamplerConfig<Fixed> config = configure(Fixed());
  // The same record compiled, on batches of lanes (the last one partly filled).
  const TraceProgram program(graph, 64);
  TraceProgram::Registers registers = program.registers();
  std::vector<Rgb<Fixed>> expected;
  auto run_batch = [&] {
    program.run(registers, static_cast<int>(expected.size()));
    for (std::size_t lane = 0; lane < expected.size(); ++lane)
      for (int c = 0; c < 3; ++c) REQUIRE(program.output(registers, c)[lane] == expected[lane][c].raw());
    expected.clear();
  };
  std::mt19937_64 rng(23);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int trial = 0; trial < 3000; ++trial) {
    std::map<std::string, Fixed> in;
    for (const char* name : {"x", "y", "z"}) in[name] = random_in(rng, f.position, -1.0, 1.0);
    double n[3] = {gauss(rng), gauss(rng), gauss(rng)};
    const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    in["nx"] = fixed_from_double(n[0] / length, f.normal);
    in["ny"] = fixed_from_double(n[1] / length, f.normal);
    in["nz"] = fixed_from_double(n[2] / length, f.normal);
    const Fixed coverage[2] = {constant<Fixed>(static_cast<double>(rng() % 9) / 8.0, f.coverage),
                               constant<Fixed>(static_cast<double>(rng() % 9) / 8.0, f.coverage)};
    in["coverage0"] = coverage[0], in["coverage1"] = coverage[1];
    const Rgb<Fixed> e = irradiance_at<Fixed>({{in["x"], in["y"], in["z"]}, {in["nx"], in["ny"], in["nz"]}, Fixed()},
                                              coverage, config);
    const std::vector<Fixed> replay = evaluate_trace(graph, in);
    INFO("trial " << trial);
    REQUIRE(replay[0].raw() == e.r.raw());
    REQUIRE(replay[2].raw() == e.b.raw());
    for (const auto& [name, value] : in) program.input(registers, program.input_index(name))[expected.size()] = value.raw();
    expected.push_back(e);
    if (expected.size() == static_cast<std::size_t>(program.lanes())) run_batch();
  }
  run_batch();
  CHECK(graph.op_counts()[TraceOp::LogAddress] == 1);  // the rsqrt seed of the point light
}

TEST_CASE("trace: the recorded output stage replays bit for bit", "[trace]") {
  const auto profile = load_profile("default");
  const AccumulatorFormats& f = profile->formats.accumulator;
  auto configure = [&](auto zero) {
    using Num = decltype(zero);
    AccumulatorConfig<Num> config;
    config.formats = f;
    config.one_minus_f0 = constant<Num>(0.98, f.fresnel);
    config.channel_scale = {constant<Num>(0.7, f.channel_scale), constant<Num>(0.02, f.channel_scale),
                            constant<Num>(3.5, f.channel_scale)};
    return config;
  };
  TraceGraph graph;
  {
    TraceScope scope(graph);
    const Rgb<Traced> b{Traced::input("b_r", f.sum), Traced::input("b_g", f.sum), Traced::input("b_b", f.sum)};
    const Rgb<Traced> l = subsurface_output(b, Traced::input("cos", f.cos), configure(Traced()));
    l.r.output("l_r"), l.g.output("l_g"), l.b.output("l_b");
  }
  const AccumulatorConfig<Fixed> config = configure(Fixed());
  std::mt19937_64 rng(29);
  for (int trial = 0; trial < 3000; ++trial) {
    std::map<std::string, Fixed> in;
    for (const char* name : {"b_r", "b_g", "b_b"}) in[name] = random_in(rng, f.sum, 0.0, 2.0);
    in["cos"] = random_in(rng, f.cos, -0.2, 1.0);
    const Rgb<Fixed> l = subsurface_output(Rgb<Fixed>{in["b_r"], in["b_g"], in["b_b"]}, in["cos"], config);
    const std::vector<Fixed> replay = evaluate_trace(graph, in);
    REQUIRE(replay[0].raw() == l.r.raw());
    REQUIRE(replay[1].raw() == l.g.raw());
    REQUIRE(replay[2].raw() == l.b.raw());
  }
}

namespace {

// Pass 2 over `pixels`: the radiance and every counter of the profile afterwards.
struct PassTwo {
  std::vector<Rgb<Fixed>> radiance;
  std::vector<uint64_t> saturations;
};
template <class Accumulate>
PassTwo pass_two(sss::Profile& profile, const std::vector<PixelRecord<Fixed>>& pixels, Accumulate accumulate) {
  profile.reset_counters();
  Stream<PixelRecord<Fixed>> in("pixels");
  for (const auto& p : pixels) in.write(p);
  Stream<Rgb<Fixed>> out("l_sss");
  accumulate(in, out);
  PassTwo result;
  while (!out.empty()) result.radiance.push_back(out.read());
  for (const SaturationCounter& c : profile.counters) result.saturations.push_back(c.events);
  return result;
}

// The compiled trace against hls::accumulator<hls::Fixed> on one configuration, bit for bit.
void check_traced_accumulator(sss::Profile& profile, const AccumulatorFormats& f, TableMapping mapping, bool interpolate,
                              const std::vector<PixelRecord<Fixed>>& pixels, const std::vector<AslEntry<Fixed>>& asl,
                              bool must_saturate = false) {
  AccumulatorConfig<Fixed> config;
  config.formats = f;
  config.one_minus_f0 = constant<Fixed>(0.96, f.fresnel);
  config.channel_scale = {constant<Fixed>(0.7, f.channel_scale), constant<Fixed>(0.02, f.channel_scale),
                          constant<Fixed>(3.5, f.channel_scale)};
  const RdRom<Fixed> rom = decaying_rom<Fixed>(profile.formats.rd_rom, mapping, interpolate);
  const PassTwo yardstick = pass_two(profile, pixels, [&](auto& in, auto& out) {
    accumulator(in, out, pixels.size(), asl, rom, config, {profile.lanes, 1});
  });
  const sss::TracedAccumulator traced(rom, config, profile.formats.sampler.position, profile.formats.compactor.flux);
  const PassTwo fast = pass_two(profile, pixels, [&](auto& in, auto& out) { traced.run(in, out, pixels.size(), asl); });
  INFO("profile " << profile.name << ", mapping " << int(mapping) << (interpolate ? " interpolated" : "") << ", "
                  << pixels.size() << " pixels, " << asl.size() << " ASL entries");
  REQUIRE(fast.radiance.size() == pixels.size());
  for (std::size_t p = 0; p < pixels.size(); ++p)
    for (int c = 0; c < 3; ++c) REQUIRE(fast.radiance[p][c].raw() == yardstick.radiance[p][c].raw());
  CHECK(fast.saturations == yardstick.saturations);
  if (must_saturate) CHECK(profile.total_saturations() > 0);
}

const std::vector<std::pair<TableMapping, bool>> kEveryTableDesign = {
    {TableMapping::Radius, false},        {TableMapping::Radius, true}, {TableMapping::RadiusSquared, false},
    {TableMapping::RadiusSquared, true}, {TableMapping::LogRadiusSquared, false}};

}  // namespace

TEST_CASE("trace program: the traced accumulator equals hls::accumulator<hls::Fixed> on random inputs", "[trace]") {
  for (const char* name : {"default", "wide"}) {
    auto profile = load_profile(name);
    const Format& position = profile->formats.accumulator.position;
    const Format& flux = profile->formats.compactor.flux;
    std::mt19937_64 rng(31);
    auto random_point = [&](const Format& f) {
      return Vec3<Fixed>{random_in(rng, f, -1.0, 1.0), random_in(rng, f, -1.0, 1.0), random_in(rng, f, -1.0, 1.0)};
    };
    std::vector<PixelRecord<Fixed>> pixels;  // not a multiple of the batch
    for (int p = 0; p < 2 * sss::TracedAccumulator::kBatch + 22; ++p)
      pixels.push_back({random_point(position), random_in(rng, profile->formats.accumulator.cos, -0.2, 1.0)});
    std::vector<AslEntry<Fixed>> asl;
    for (int e = 0; e < 300; ++e)
      asl.push_back({random_point(profile->formats.sampler.position),
                     {random_in(rng, flux, 0.0, 50.0), random_in(rng, flux, 0.0, 50.0), random_in(rng, flux, 0.0, 50.0)}});
    for (auto [mapping, interpolate] : kEveryTableDesign) {
      check_traced_accumulator(*profile, profile->formats.accumulator, mapping, interpolate, pixels, asl);
      // One pixel, exactly one batch, and an empty ASL.
      check_traced_accumulator(*profile, profile->formats.accumulator, mapping, interpolate, {pixels[0]}, asl);
      check_traced_accumulator(*profile, profile->formats.accumulator, mapping, interpolate,
                               {pixels.begin(), pixels.begin() + sss::TracedAccumulator::kBatch}, asl);
      check_traced_accumulator(*profile, profile->formats.accumulator, mapping, interpolate, pixels, {});
    }
  }
}

TEST_CASE("trace program: the traced accumulator equals hls::accumulator<hls::Fixed> at the extremes, saturation counts included",
          "[trace]") {
  for (const char* name : {"default", "wide"}) {
    auto profile = load_profile(name);
    const Format& position = profile->formats.accumulator.position;
    const Format& flux = profile->formats.compactor.flux;
    // Pixels and entries at the corners of the position range (distances beyond the table, and
    // squared distances beyond their format), and a pile of entries of the largest flux on one
    // pixel (the sums saturate).
    auto point = [](const Format& f, double x, double y, double z) {
      return Vec3<Fixed>{fixed_from_double(x, f), fixed_from_double(y, f), fixed_from_double(z, f)};
    };
    const double top = position.max_value(), bottom = position.min_value();
    std::vector<PixelRecord<Fixed>> pixels;
    const Fixed cos = constant<Fixed>(1.0, profile->formats.accumulator.cos);
    for (double x : {bottom, 0.1, top})
      for (double y : {bottom, 0.2, top})
        for (double z : {bottom, 0.3, top}) pixels.push_back({point(position, x, y, z), cos});
    const Format& entry_position = profile->formats.sampler.position;
    const Fixed most = fixed_from_double(flux.max_value(), flux), none = constant<Fixed>(0.0, flux);
    std::vector<AslEntry<Fixed>> asl;
    for (double x : {entry_position.min_value(), entry_position.max_value()})
      asl.push_back({point(entry_position, x, -x, x), {most, none, most}});
    for (int e = 0; e < 400; ++e) asl.push_back({point(entry_position, 0.1, 0.2, 0.3), {most, most, none}});
    // The profile's formats, then a narrow wrapping sum and truncating distances.
    AccumulatorFormats narrow = profile->formats.accumulator;
    narrow.sum.width -= 8;
    narrow.sum.overflow = Overflow::Wrap;
    narrow.distance2.quantization = Quantization::Truncate;
    for (auto [mapping, interpolate] : kEveryTableDesign) {
      check_traced_accumulator(*profile, profile->formats.accumulator, mapping, interpolate, pixels, asl, true);
      check_traced_accumulator(*profile, narrow, mapping, interpolate, pixels, asl, true);
    }
  }
}

TEST_CASE("xls front end: products wider than the multiplier become partial products that fit it", "[trace]") {
  // Signed x signed, signed x unsigned, unsigned x unsigned, and thin top pieces (19 = 17 + 2 bits).
  const std::vector<std::pair<Format, Format>> cases = {
      {{30, 10, true}, {30, 12, true}}, {{25, 16, true}, {24, 16, false}}, {{24, 16, false}, {36, 20, false}},
      {{19, 16, true}, {19, 16, true}}};
  for (const auto& [fa, fb] : cases) {
    TraceGraph graph;
    {
      TraceScope scope(graph);
      const Traced a = Traced::input("a", fa), b = Traced::input("b", fb);
      (a * b).output("p");
    }
    // The width of every multiply's operands, from the IR's declarations.
    auto multiplies = [](const std::string& ir) {
      std::map<std::string, int> widths;
      std::vector<std::pair<int, int>> found;
      std::istringstream lines(ir);
      for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        const std::regex declaration(R"((\w+): bits\[(\d+)\])");  // values and the function's parameters
        for (auto it = std::sregex_iterator(line.begin(), line.end(), declaration); it != std::sregex_iterator(); ++it)
          widths[(*it)[1]] = std::stoi((*it)[2]);
        if (std::regex_search(line, m, std::regex(R"([su]mul\((\w+), (\w+)\))"))) found.push_back({widths[m[1]], widths[m[2]]});
      }
      return found;
    };
    INFO(fa.width << " x " << fb.width);
    const auto whole = multiplies(emit_xls_function(graph, "p", "p", 0));
    REQUIRE(whole.size() == 1);
    CHECK(std::max(whole[0].first, whole[0].second) > 18);
    const auto split = multiplies(emit_xls_function(graph, "p", "p", 18));
    CHECK(split.size() >= 1);
    for (const auto& [wa, wb] : split) CHECK((wa <= 18 && wb <= 18));
  }
}

TEST_CASE("trace program: the compiled square root is fixed.h's floor sqrt at every perfect square's edges", "[trace]") {
  // Radicands up to 2^31 take the single-precision path in 32-bit lanes, up to 2^44 the one in
  // 64-bit lanes (with AVX-512; in a chain, two exact halves), up to 2^52 the double-precision one, wider ones the exact loop:
  // check each, at its widest, on n^2 - 1, n^2 and n^2 + 1, where a rounded root is one off if it
  // is not corrected.
  for (int width : {20, 31, 32, 40, 44, 45, 52, 53, 62}) {
    const Format in{width, 8, false};
    const Format out{32, 4, false};
    TraceGraph graph;
    {
      TraceScope scope(graph);
      sqrt(Traced::input("x", in), out).output("root");
    }
    std::vector<int64_t> radicands = {0, 1, 2, 3, in.max_raw(), in.max_raw() - 1};
    std::mt19937_64 rng(width);
    for (int k = 0; k < 300; ++k) {
      const int64_t n = static_cast<int64_t>(std::sqrt(static_cast<double>(in.max_raw()))) - std::uniform_int_distribution<int64_t>(0, 1000)(rng);
      for (int64_t d : {-1, 0, 1}) radicands.push_back(std::clamp<int64_t>(n * n + d, 0, in.max_raw()));
    }
    // The root alone, and in a chain (times one: a LaneChain, which takes radicands below 2^44).
    TraceGraph chained;
    {
      TraceScope scope(chained);
      (sqrt(Traced::input("x", in), out) * constant<Traced>(1.0, Format{2, 0, false})).output("root");
    }
    for (const TraceGraph* g : {&graph, &chained}) {
      const TraceProgram program(*g, static_cast<int>(radicands.size()));
      if (g == &chained) CHECK(program.steps() == (width <= 44 ? 1u : 2u));
      TraceProgram::Registers registers = program.registers();
      std::copy(radicands.begin(), radicands.end(), program.input(registers, program.input_index("x")));
      program.run(registers, static_cast<int>(radicands.size()));
      for (std::size_t i = 0; i < radicands.size(); ++i) {
        INFO("width " << width << (g == &chained ? ", in a chain" : "") << ", radicand " << radicands[i]);
        CHECK(program.output(registers, 0)[i] == sqrt(Fixed(radicands[i], in.width, in.frac, false), out).raw());
      }
    }
  }
}

TEST_CASE("trace program: a carried output accumulates across runs in its input's lanes, and a carry that would clobber a read is refused",
          "[trace]") {
  const Format sum{24, 8, false}, term{12, 4, false};
  TraceGraph graph;
  {
    TraceScope scope(graph);
    const Traced s = Traced::input("s", sum), x = Traced::input("x", term);
    quantize(s + x * x, sum).output("next");
  }
  TraceProgram program(graph, 16);
  program.carry(0, program.input_index("s"));
  TraceProgram::Registers registers = program.registers();
  std::vector<Fixed> expected(16, constant<Fixed>(0.0, sum));
  std::mt19937_64 rng(5);
  for (int run = 0; run < 20; ++run) {
    int64_t* x = program.input(registers, program.input_index("x"));
    for (int lane = 0; lane < 16; ++lane) {
      x[lane] = std::uniform_int_distribution<int64_t>(0, term.max_raw())(rng);
      const Fixed xf(x[lane], term.width, term.frac, false);
      expected[lane] = quantize(expected[lane] + xf * xf, sum);
    }
    program.run(registers, 16);
  }
  for (int lane = 0; lane < 16; ++lane) {
    CHECK(program.output(registers, 0)[lane] == expected[lane].raw());
    CHECK(program.input(registers, program.input_index("s"))[lane] == expected[lane].raw());
  }

  // The input read again after the output is computed: carrying would change what that read sees.
  TraceGraph reread;
  {
    TraceScope scope(reread);
    const Traced s = Traced::input("s", sum), x = Traced::input("x", term);
    const Traced next = quantize(s + x, sum);
    next.output("next");
    quantize(next + s, sum).output("twice");
  }
  TraceProgram refused(reread, 4);
  CHECK_THROWS_WITH(refused.carry(0, refused.input_index("s")), Catch::Contains("read after"));
  CHECK_THROWS_WITH(refused.carry(0, refused.input_index("x")), Catch::Contains("shapes differ"));
}

TEST_CASE("trace program: a broadcast input gives what the same value in every lane gives, and is refused where it cannot be",
          "[trace]") {
  // x - e, e - x and e * x (e broadcast, the first operand of the product) against hls::Fixed lane
  // by lane: products in 32 x 32 bits signed and unsigned, and wider.
  struct Widths {
    Format x, e;
  };
  for (const Widths& w : {Widths{{20, 10, true}, {20, 10, true}}, Widths{{12, 6, false}, {12, 6, false}},
                          Widths{{20, 10, true}, {40, 20, true}}}) {
    TraceGraph graph;
    {
      TraceScope scope(graph);
      const Traced x = Traced::input("x", w.x), e = Traced::input("e", w.e);
      (x - e).output("difference");
      (e - x).output("reversed");
      (e * x).output("product");
    }
    TraceProgram program(graph, 13);
    program.broadcast(program.input_index("e"));
    TraceProgram::Registers registers = program.registers();
    std::mt19937_64 rng(w.e.width);
    const int64_t e = std::uniform_int_distribution<int64_t>(w.e.min_raw(), w.e.max_raw())(rng);
    program.input(registers, program.input_index("e"))[0] = e;
    int64_t* x = program.input(registers, program.input_index("x"));
    for (int lane = 0; lane < 13; ++lane) x[lane] = std::uniform_int_distribution<int64_t>(w.x.min_raw(), w.x.max_raw())(rng);
    program.run(registers, 13);
    const Fixed ef(e, w.e.width, w.e.frac, w.e.is_signed);
    for (int lane = 0; lane < 13; ++lane) {
      const Fixed xf(x[lane], w.x.width, w.x.frac, w.x.is_signed);
      INFO("widths " << w.x.width << " and " << w.e.width << ", lane " << lane);
      CHECK(program.output(registers, 0)[lane] == (xf - ef).raw());
      CHECK(program.output(registers, 1)[lane] == (ef - xf).raw());
      CHECK(program.output(registers, 2)[lane] == (ef * xf).raw());
    }
  }

  const Format f{16, 8, true};
  TraceGraph added, squared;
  {
    TraceScope scope(added);
    (Traced::input("x", f) + Traced::input("e", f)).output("sum");
  }
  {
    TraceScope scope(squared);
    const Traced e = Traced::input("e", f);
    (e * e).output("square");
  }
  TraceProgram sum(added, 4), square(squared, 4);
  CHECK_THROWS_WITH(sum.broadcast(sum.input_index("e")), Catch::Contains("other than - and *"));
  CHECK_THROWS_WITH(square.broadcast(square.input_index("e")), Catch::Contains("both operands"));
}

TEST_CASE("trace program: chains run as one step give what their operations give one by one, out-of-range lanes included",
          "[trace]") {
  // quantize(b + w * f) (hls/trace_fusion.h's MultiplyAccumulate) with signed and unsigned operands,
  // rounding and truncating, saturating and wrapping, lanes that leave the target's range among
  // lanes that do not, f broadcast or a lane value, lane counts that leave a partial vector.
  struct Case {
    Format b, w, f, sum;
  };
  SaturationCounter program_events, expected_events;
  for (const Case& c : {Case{{30, 10, true}, {16, 8, true}, {14, 6, true}, {22, 6, true}},
                        Case{{30, 10, true}, {16, 8, true}, {14, 6, true}, {22, 6, true, Quantization::Truncate, Overflow::Wrap}},
                        Case{{40, 20, false}, {18, 18, false}, {24, 16, false}, {28, 10, false}},
                        Case{{40, 20, false}, {18, 18, false}, {24, 16, false}, {30, 12, false, Quantization::Truncate}}}) {
    for (bool broadcast : {false, true}) {
      for (int lanes : {3, 21, 71}) {
        Format sum = c.sum, expected_sum = c.sum;
        sum.counter = &program_events, expected_sum.counter = &expected_events;
        program_events.events = expected_events.events = 0;
        TraceGraph graph;
        {
          TraceScope scope(graph);
          quantize(Traced::input("b", c.b) + Traced::input("w", c.w) * Traced::input("f", c.f), sum).output("next");
        }
        TraceProgram program(graph, lanes);
        CHECK(program.steps() == 1);  // the chain was taken
        if (broadcast) program.broadcast(program.input_index("f"));
        TraceProgram::Registers registers = program.registers();
        std::mt19937_64 rng(lanes + c.sum.width);
        auto draw = [&](const Format& f) { return std::uniform_int_distribution<int64_t>(f.min_raw(), f.max_raw())(rng); };
        int64_t* b = program.input(registers, program.input_index("b"));
        int64_t* w = program.input(registers, program.input_index("w"));
        int64_t* f = program.input(registers, program.input_index("f"));
        for (int lane = 0; lane < lanes; ++lane) b[lane] = draw(c.b), w[lane] = draw(c.w), f[lane] = draw(c.f);
        program.run(registers, lanes);
        for (int lane = 0; lane < lanes; ++lane) {
          const Fixed bf(b[lane], c.b.width, c.b.frac, c.b.is_signed), wf(w[lane], c.w.width, c.w.frac, c.w.is_signed),
              ff(f[broadcast ? 0 : lane], c.f.width, c.f.frac, c.f.is_signed);
          INFO("sum format " << c.sum.width << "." << c.sum.frac << (c.sum.is_signed ? " signed" : "") << ", lanes " << lanes
                             << (broadcast ? ", f broadcast" : "") << ", lane " << lane);
          CHECK(program.output(registers, 0)[lane] == quantize(bf + wf * ff, expected_sum).raw());
        }
        CHECK(expected_events.events > 0);  // the ranges above make some lanes leave the format
        CHECK(program_events.events == expected_events.events);
      }
    }
  }

  // A chain of lane operations (LaneChain): quantise (negative values saturate at 0), root,
  // product by a literal, quantise (large ones saturate), linear address, as the Rd ROM's address.
  SaturationCounter events, reference_events;
  auto formats = [](SaturationCounter* counter) {
    return std::array<Format, 3>{Format{32, 16, false, Quantization::RoundHalfUp, Overflow::Saturate, counter},
                                 Format{20, 12, false, Quantization::RoundHalfUp, Overflow::Saturate, counter},
                                 Format{14, 6, false, Quantization::RoundHalfUp, Overflow::Saturate, counter}};
  };
  const Format in{40, 20, true}, scale{12, 4, false};
  const Fixed scale_value = fixed_from_double(37.25, scale);
  for (int lanes : {7, 16, 100}) {
    const std::array<Format, 3> f = formats(&events), r = formats(&reference_events);
    events.events = reference_events.events = 0;
    TraceGraph graph;
    {
      TraceScope scope(graph);
      const Traced root = sqrt(quantize(Traced::input("x", in), f[0]), f[1]);
      linear_address(quantize(root * constant<Traced>(37.25, scale), f[2]), 90).output("address");
    }
    const TraceProgram program(graph, lanes);
    CHECK(program.steps() == 1);
    TraceProgram::Registers registers = program.registers();
    int64_t* x = program.input(registers, program.input_index("x"));
    std::mt19937_64 rng(lanes);
    for (int lane = 0; lane < lanes; ++lane) x[lane] = std::uniform_int_distribution<int64_t>(in.min_raw() / 8, in.max_raw())(rng);
    program.run(registers, lanes);
    for (int lane = 0; lane < lanes; ++lane) {
      const Fixed xf(x[lane], in.width, in.frac, true);
      const Fixed scaled = quantize(sqrt(quantize(xf, r[0]), r[1]) * scale_value, r[2]);
      INFO("lanes " << lanes << ", lane " << lane << ", x " << xf.to_double());
      CHECK(program.output(registers, 0)[lane] == static_cast<int64_t>(linear_address(scaled, 90)));
    }
    CHECK(reference_events.events > 0);
    CHECK(events.events == reference_events.events);

    // Signed values before the address: a negative one is beyond the table.
    const Format signed_position{24, 0, true};  // no fraction: the address is the value itself
    TraceGraph signed_graph;
    {
      TraceScope scope(signed_graph);
      linear_address(quantize(Traced::input("x", in), signed_position), 50).output("address");
    }
    const TraceProgram signed_program(signed_graph, lanes);
    CHECK(signed_program.steps() == 1);
    TraceProgram::Registers signed_registers = signed_program.registers();
    std::copy(x, x + lanes, signed_program.input(signed_registers, signed_program.input_index("x")));
    signed_program.run(signed_registers, lanes);
    for (int lane = 0; lane < lanes; ++lane) {
      INFO("lanes " << lanes << ", lane " << lane << ", signed x " << x[lane]);
      CHECK(signed_program.output(signed_registers, 0)[lane] ==
            static_cast<int64_t>(linear_address(quantize(Fixed(x[lane], in.width, in.frac, true), signed_position), 50)));
    }
  }
}

TEST_CASE("trace program: three channels at one ROM address join into one chain, whether their formats agree or not", "[trace]") {
  // B_c = quantize(b_c + rom[a][c] * f_c) for c = r, g, b, f broadcast: the shape of the
  // accumulator's B += flux * Rd, joined into one step. The chain keeps one set of constants
  // when the three quantisations agree and each channel's own otherwise; both against the
  // operations done directly with hls::Fixed, lanes out of range and past the ROM's end included.
  const Format entry{16, 14, false}, b_format{36, 20, false}, f_format{18, 10, false}, index{8, 0, false};
  constexpr int kWords = 40;
  std::mt19937_64 rng(7);
  std::vector<Rgb<Fixed>> words;
  for (int i = 0; i < kWords; ++i) words.push_back({random_in(rng, entry, 0.0, 3.9), random_in(rng, entry, 0.0, 3.9), random_in(rng, entry, 0.0, 3.9)});
  const Rgb<Fixed> beyond{constant<Fixed>(0.0, entry), constant<Fixed>(0.0, entry), constant<Fixed>(0.0, entry)};
  const std::array<Format, 3> same = {Format{24, 14, false}, Format{24, 14, false}, Format{24, 14, false}};
  const std::array<Format, 3> each = {Format{24, 14, false}, Format{26, 12, false, Quantization::Truncate},
                                      Format{22, 16, false, Quantization::RoundHalfUp, Overflow::Wrap}};
  for (const std::array<Format, 3>* formats : {&same, &each}) {
    for (int lanes : {5, 64, 77}) {
      SaturationCounter program_events, expected_events;
      std::array<Format, 3> recorded = *formats, expected = *formats;
      for (int c = 0; c < 3; ++c) recorded[c].counter = &program_events, expected[c].counter = &expected_events;
      TraceGraph graph;
      {
        TraceScope scope(graph);
        std::vector<Rgb<Traced>> traced_words;
        for (const Rgb<Fixed>& w : words) traced_words.push_back({literal(w.r), literal(w.g), literal(w.b)});
        const Rom<Rgb<Traced>> rom(traced_words, {literal(beyond.r), literal(beyond.g), literal(beyond.b)});
        const Rgb<Traced> w = rom.read(linear_address(Traced::input("a", index), kWords));
        for (int c = 0; c < 3; ++c)
          quantize(Traced::input("b" + std::to_string(c), b_format) + w[c] * Traced::input("f" + std::to_string(c), f_format),
                   recorded[c])
              .output("next" + std::to_string(c));
      }
      TraceProgram program(graph, lanes);
      CHECK(program.steps() == 2);  // the address, and the three channels as one chain
      for (int c = 0; c < 3; ++c) program.broadcast(program.input_index("f" + std::to_string(c)));
      TraceProgram::Registers registers = program.registers();
      int64_t* a = program.input(registers, program.input_index("a"));
      std::array<int64_t*, 3> b, f;
      for (int c = 0; c < 3; ++c) {
        b[c] = program.input(registers, program.input_index("b" + std::to_string(c)));
        f[c] = program.input(registers, program.input_index("f" + std::to_string(c)));
        f[c][0] = random_in(rng, f_format, 10.0, 120.0).raw();
      }
      std::vector<std::array<int64_t, 3>> b_in(lanes);
      for (int lane = 0; lane < lanes; ++lane) {
        a[lane] = std::uniform_int_distribution<int64_t>(0, kWords + 5)(rng);
        for (int c = 0; c < 3; ++c) b[c][lane] = b_in[lane][c] = random_in(rng, b_format, 400.0, 1000.0).raw();
      }
      program.run(registers, lanes);
      for (int lane = 0; lane < lanes; ++lane) {
        const Rgb<Fixed> word = a[lane] < kWords ? words[a[lane]] : beyond;
        for (int c = 0; c < 3; ++c) {
          const Fixed sum = Fixed(b_in[lane][c], b_format.width, b_format.frac, false) +
                            word[c] * Fixed(f[c][0], f_format.width, f_format.frac, false);
          INFO((formats == &same ? "formats agree" : "formats differ") << ", lanes " << lanes << ", lane " << lane << ", channel " << c);
          CHECK(program.output(registers, c)[lane] == quantize(sum, expected[c]).raw());
        }
      }
      CHECK(expected_events.events > 0);  // sums of 400 to 1000 + 3.9 * 120 leave the 24.14 formats
      CHECK(program_events.events == expected_events.events);
    }
  }
}

TEST_CASE("trace program: the accumulator's step compiles to three chains, and a chain refuses what its operations refuse",
          "[trace]") {
  // The squared distance, the Rd address and B += flux * Rd for the three channels: if a chain
  // stopped being recognised, fixed mode would still be right but several times slower.
  auto profile = load_profile("default");
  const AccumulatorFormats& f = profile->formats.accumulator;
  AccumulatorConfig<Fixed> config;
  config.formats = f;
  const RdRom<Fixed> rom = decaying_rom<Fixed>(profile->formats.rd_rom, TableMapping::Radius, false);
  const sss::TracedAccumulator traced(rom, config, profile->formats.sampler.position, profile->formats.compactor.flux);
  CHECK(traced.program().steps() == 3);

  const Format x{20, 10, true}, sum{40, 20, true}, next{40, 16, true};  // the quantisation a right shift, as a chain needs
  TraceGraph accumulate, square_accumulate, distance;
  {
    TraceScope scope(accumulate);
    quantize(Traced::input("b", sum) + Traced::input("w", x) * Traced::input("f", x), next).output("next");
  }
  {
    TraceScope scope(square_accumulate);
    const Traced e = Traced::input("e", x);
    quantize(Traced::input("b", sum) + e * e, next).output("next");
  }
  {
    TraceScope scope(distance);
    Traced d[3];
    for (int k = 0; k < 3; ++k) d[k] = Traced::input("x" + std::to_string(k), x) - Traced::input("e" + std::to_string(k), x);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).output("r2");
  }
  TraceProgram mac(accumulate, 4), square(square_accumulate, 4), r2(distance, 4);
  CHECK(mac.steps() == 1);
  CHECK(square.steps() == 1);
  CHECK(r2.steps() == 1);
  CHECK_THROWS_WITH(mac.broadcast(mac.input_index("b")), Catch::Contains("other than - and *"));
  mac.broadcast(mac.input_index("f"));
  CHECK_THROWS_WITH(mac.broadcast(mac.input_index("w")), Catch::Contains("both operands"));
  CHECK_THROWS_WITH(square.broadcast(square.input_index("e")), Catch::Contains("both operands"));
  r2.broadcast(r2.input_index("e1"));
  CHECK_THROWS_WITH(r2.broadcast(r2.input_index("x1")), Catch::Contains("both operands"));

  // A chain that starts with a product may have its input broadcast, as the product alone may:
  // every lane gets the value, and counts the saturation of the quantisation after it.
  SaturationCounter events;
  const Format narrow{8, 2, true, Quantization::RoundHalfUp, Overflow::Saturate, &events};
  TraceGraph scaled;
  {
    TraceScope scope(scaled);
    quantize(Traced::input("e", x) * constant<Traced>(3.5, Format{6, 2, false}), narrow).output("scaled");
  }
  TraceProgram chain(scaled, 5);
  CHECK(chain.steps() == 1);
  chain.broadcast(chain.input_index("e"));
  TraceProgram::Registers registers = chain.registers();
  const Fixed e = fixed_from_double(100.0, x);
  chain.input(registers, chain.input_index("e"))[0] = e.raw();
  chain.run(registers, 5);
  Format uncounted = narrow;
  uncounted.counter = nullptr;
  for (int lane = 0; lane < 5; ++lane)
    CHECK(chain.output(registers, 0)[lane] == quantize(e * fixed_from_double(3.5, Format{6, 2, false}), uncounted).raw());
  CHECK(events.events == 5);
}
