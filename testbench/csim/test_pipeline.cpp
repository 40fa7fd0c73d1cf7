// The pipeline description (hls/pipeline/description.h) and the top level's sequencing
// (hls/pipeline/schedule.h): every port has an origin of the same format, the issue order covers
// each pixel-entry pair once in ASL order, the C-simulation's bits do not depend on the lanes and
// slots, and the cycle model obeys the laws of the sequence and agrees with the closed form the
// flow used before it (checked then against the co-simulated top, as check_hls.sh still does).
#include "test_support.h"

#include "hls/kernels/accumulator.h"
#include "hls/pipeline/description.h"
#include "hls/pipeline/schedule.h"
#include "host/accel/kernel_pipeline.h"
#include "host/accel/profile.h"
#include "host/flow/hls_flow.h"
#include "host/flow/traced_units.h"

#include <catch2/catch.hpp>

#include <random>
#include <set>

using namespace sss;
namespace pipeline = hls::pipeline;

namespace {

// The format of an origin "record.field" or "unit.output" in the description.
const pipeline::Field* origin_field(const pipeline::Description& d, const std::string& origin) {
  const std::string owner = origin.substr(0, origin.find('.')), name = origin.substr(origin.find('.') + 1);
  for (const auto& r : d.records)
    if (r.name == owner)
      for (const auto& f : r.fields)
        if (f.name == name) return &f;
  for (const auto& u : d.units)
    if (u.name == owner)
      for (const auto& f : u.outputs)
        if (f.name == name) return &f;
  return nullptr;
}

}  // namespace

TEST_CASE("pipeline: every unit input and record field comes from a field of the same format", "[pipeline]") {
  const auto profile = load_profile("default");
  for (const bool interpolate : {false, true}) {
    const pipeline::Description d = pipeline::describe_pipeline(profile->formats, {40, 1024, interpolate});
    std::vector<std::pair<std::string, const pipeline::Field*>> consumers;
    for (const auto& u : d.units)
      for (const auto& f : u.inputs) consumers.push_back({u.name, &f});
    for (const auto& r : d.records)
      for (const auto& f : r.fields) consumers.push_back({r.name, &f});
    for (const auto& [owner, f] : consumers) {
      INFO(owner << "." << f->name << " <- " << f->origin);
      if (f->origin == "host") continue;
      const pipeline::Field* source = origin_field(d, f->origin);
      REQUIRE(source != nullptr);
      // Equal formats, or an unsigned integer zero-extended into a wider port.
      const bool same = source->format.width == f->format.width && source->format.frac == f->format.frac &&
                        source->format.is_signed == f->format.is_signed;
      const bool widened = !source->format.is_signed && !f->format.is_signed && source->format.frac == 0 &&
                           f->format.frac == 0 && source->format.width < f->format.width;
      CHECK((same || widened));
    }
    // 40 lights take 40 coverage fields; the ASL's write enable is an output of one bit.
    CHECK(d.unit("sampler").inputs.size() == 6 + 40);
    CHECK(origin_field(d, d.asl_write_enable)->format.width == 1);
  }
}

TEST_CASE("pipeline: the units traced from the kernels have the description's ports", "[pipeline]") {
  for (const bool interpolate : {false, true}) {
    const Scene scene = test::edited_scene("default", [&](nlohmann::json& s) {
      s["camera"]["width"] = 8, s["camera"]["height"] = 8;
      s["algorithm"]["table_interpolation"] = interpolate;
    });
    const auto profile = load_profile("default");
    const PreparedFrame frame = prepare_frame(scene);
    const pipeline::Description d = describe_pipeline(scene, *profile);
    const std::vector<TracedUnit> units = trace_units(d, frame, *profile, 0, 1);  // throws on a format that differs
    REQUIRE(units.size() == d.units.size());
    for (const TracedUnit& unit : units) {
      INFO(unit.unit.name);
      std::size_t inputs = 0;
      for (const auto& node : unit.graph.nodes) inputs += node.op == hls::TraceOp::Input;
      CHECK(inputs == unit.unit.inputs.size());
      CHECK(unit.graph.outputs.size() == unit.unit.outputs.size());
    }
  }
}

TEST_CASE("pipeline: the issue order takes every pixel-entry pair once, each pixel's entries in ASL order", "[pipeline]") {
  for (const pipeline::TopConfig config : {pipeline::TopConfig{1, 1}, {1, 8}, {3, 4}, {4, 16}}) {
    for (const std::size_t count : {std::size_t{1}, config.group() - 1, config.group()}) {
      if (count == 0) continue;
      std::vector<std::size_t> next(count, 0);
      std::size_t pairs = 0;
      pipeline::for_each_issue(count, 5, config, [&](std::size_t entry, std::size_t pixel) {
        REQUIRE(pixel < count);
        CHECK(entry == next[pixel]);
        ++next[pixel], ++pairs;
      });
      CHECK(pairs == 5 * count);
    }
    std::size_t covered = 0, groups = 0;
    pipeline::for_each_group(1000, config, [&](std::size_t first, std::size_t n) {
      CHECK(first == covered);
      covered += n, ++groups;
    });
    CHECK(covered == 1000);
    CHECK(groups == (1000 + config.group() - 1) / config.group());
  }
}

TEST_CASE("pipeline: the accumulator's bits do not depend on the lanes and slots", "[pipeline]") {
  const auto profile = load_profile("default");
  const hls::KernelFormats& f = profile->formats;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5), e(0.0, 0.01);
  std::vector<hls::AslEntry<hls::Fixed>> asl;
  for (int i = 0; i < 37; ++i)
    asl.push_back({to_kernel<hls::Fixed>({u(rng), u(rng), u(rng)}, f.sampler.position),
                   {hls::constant<hls::Fixed>(e(rng), f.compactor.flux), hls::constant<hls::Fixed>(e(rng), f.compactor.flux),
                    hls::constant<hls::Fixed>(e(rng), f.compactor.flux)}});
  std::vector<hls::PixelRecord<hls::Fixed>> pixels;
  for (int i = 0; i < 101; ++i)
    pixels.push_back({to_kernel<hls::Fixed>({u(rng), u(rng), u(rng)}, f.accumulator.position),
                      hls::constant<hls::Fixed>(0.5 + u(rng), f.accumulator.cos)});
  hls::RdRom<hls::Fixed> rom;
  rom.formats = f.rd_rom;
  rom.mapping = hls::TableMapping::RadiusSquared;
  rom.address_scale = hls::constant<hls::Fixed>(64.0, f.rd_rom.address);
  std::vector<hls::Rgb<hls::Fixed>> words;
  for (int i = 0; i < 64; ++i) {
    const hls::Fixed w = hls::constant<hls::Fixed>(std::exp(-0.1 * i) * 0.9, f.rd_rom.entry);
    words.push_back({w, w, w});
  }
  const hls::Fixed zero = hls::constant<hls::Fixed>(0.0, f.rd_rom.entry);
  rom.table = hls::Rom<hls::Rgb<hls::Fixed>>(words, {zero, zero, zero});
  hls::AccumulatorConfig<hls::Fixed> config;
  config.formats = f.accumulator;
  config.one_minus_f0 = hls::constant<hls::Fixed>(0.96, f.accumulator.fresnel);
  for (int c = 0; c < 3; ++c) config.channel_scale[c] = hls::constant<hls::Fixed>(0.5, f.accumulator.channel_scale);
  auto run = [&](const pipeline::TopConfig& top) {
    hls::Stream<hls::PixelRecord<hls::Fixed>> in("pixels");
    for (const auto& p : pixels) in.write(p);
    hls::Stream<hls::Rgb<hls::Fixed>> out("l_sss");
    hls::accumulator(in, out, pixels.size(), asl, rom, config, top);
    std::vector<int64_t> raw;
    while (!out.empty()) {
      const auto l = out.read();
      raw.insert(raw.end(), {l.r.raw(), l.g.raw(), l.b.raw()});
    }
    return raw;
  };
  const std::vector<int64_t> one = run({1, 1});
  REQUIRE(one.size() == 3 * pixels.size());
  int nonzero = 0;
  for (int64_t v : one) nonzero += v != 0;
  CHECK(nonzero > 100);  // the comparison below compares something
  for (const pipeline::TopConfig top : {pipeline::TopConfig{4, 1}, {3, 4}, {4, 16}, {200, 4}}) CHECK(run(top) == one);
}

TEST_CASE("pipeline: the cycle model follows the top's sequence", "[pipeline]") {
  const std::map<std::string, long> latency = {{"sampler", 5},      {"compactor", 2},       {"accumulator_distance", 2},
                                               {"rd_rom_address", 4}, {"rd_rom_table", 2},    {"accumulator_mac", 2},
                                               {"accumulator_output", 4}};
  const std::vector<std::string> lane = {"accumulator_distance", "rd_rom_address", "rd_rom_table", "accumulator_mac"};
  const long lane_latency = 10;
  const auto phases = pipeline::top_phases();
  auto cycles = [&](long stl, long asl, long pixels, int lanes, int slots) {
    return pipeline::frame_cycles(phases, latency, lane, {stl, asl, pixels}, {lanes, slots});
  };
  // The closed form of scripts/flow/top.py's sequence, which the flow's frame co-simulation of sss_top
  // checks (check_hls, check_route): the reset copies, the compactor's registered input, the ASL
  // read ahead, the lanes' copies of the item and the returned credit, and the output stage's
  // reads are the constants beside the counts.
  SECTION("the closed form of the top's sequence") {
    for (const auto& [stl, asl, pixels, lanes, slots] :
         std::vector<std::tuple<long, long, long, int, int>>{{2048, 1500, 711, 4, 16}, {100, 1, 1, 1, 4}, {5000, 333, 4096, 7, 32}}) {
      const long groups = (pixels + lanes * slots - 1) / (lanes * slots);
      const pipeline::FrameCycles c = cycles(stl, asl, pixels, lanes, slots);
      CHECK(c.pass1 == stl + latency.at("sampler") + latency.at("compactor") + 5);
      CHECK(c.pass2 == groups * (asl * slots + lane_latency + 7) + 2 * pixels + latency.at("accumulator_output") + 3);
    }
  }
  SECTION("each ASL entry costs every group `slots` cycles; pass 1 does not see the pixels") {
    const long groups = (1000 + 63) / 64;
    CHECK(cycles(300, 51, 1000, 4, 16).pass2 - cycles(300, 50, 1000, 4, 16).pass2 == groups * 16);
    CHECK(cycles(300, 50, 1000, 4, 16).pass1 == cycles(300, 50, 7, 1, 4).pass1);
    CHECK(cycles(301, 50, 1000, 4, 16).pass1 - cycles(300, 50, 1000, 4, 16).pass1 == 1);
  }
  SECTION("an empty ASL skips the accumulation and the drain") {
    const long groups = (1000 + 63) / 64;
    CHECK(cycles(300, 0, 1000, 4, 16).pass2 == groups * 4 + 2 * 1000 + latency.at("accumulator_output") + 3);
  }
  SECTION("the slots hold the lane's loop") {
    CHECK(pipeline::slots_for_lane_latency(10) == 16);
    CHECK(pipeline::slots_for_lane_latency(12) == 16);
    CHECK(pipeline::slots_for_lane_latency(13) == 32);
    CHECK(pipeline::slots_for_lane_latency(0) == 4);
  }
  SECTION("a unit without a latency is an error that names it") {
    CHECK_THROWS_WITH(pipeline::frame_cycles(phases, {{"sampler", 1}}, lane, {1, 1, 1}, {1, 4}),
                      Catch::Contains("compactor"));
  }
}
