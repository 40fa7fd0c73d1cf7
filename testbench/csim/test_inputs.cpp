// Untrusted input files: vector set manifests that lie, and the size limits, refused with a
// message naming the file and the problem (never undefined behaviour; fuzz_vector_manifest found
// the first of these under AddressSanitizer).
#include "host/accel/profile.h"
#include "host/scene/mesh.h"
#include "host/scene/scene.h"
#include "host/support/vector_set.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

namespace {

std::string scratch(const std::string& name) {
  const std::string dir = (std::filesystem::temp_directory_path() / ("sss_inputs_" + name)).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// A one-stream vector set with the given field list (JSON) and stream file contents.
std::string vector_set(const std::string& name, const std::string& fields, const std::string& file, const std::string& rows,
                       int records) {
  const std::string dir = scratch(name);
  write(dir + "/manifest.json", R"({"format": "sss-vectors", "version": 1, "streams": {"s": {"file": ")" + file +
                                    R"(", "records": )" + std::to_string(records) + R"(, "fields": )" + fields + "}}}");
  write(dir + "/s.hex", rows);
  return dir;
}

const std::string kTwoFields = R"([{"name": "a", "width": 8, "frac": 0, "signed": false},
                                   {"name": "b", "width": 4, "frac": 2, "signed": true}])";

}  // namespace

TEST_CASE("a well-formed vector set reads back its words", "[inputs]") {
  const sss::VectorStream s = sss::VectorSet::read(vector_set("good", kTwoFields, "s.hex", "ff 7\n0 8\n", 2)).stream("s");
  REQUIRE(s.rows == std::vector<std::vector<uint64_t>>{{0xff, 0x7}, {0x0, 0x8}});
  REQUIRE(s.fields[1].name == "b");
  REQUIRE(s.fields[1].frac == 2);
}

TEST_CASE("a lying vector set manifest is refused, naming the problem", "[inputs]") {
  using Catch::Matchers::Contains;
  const auto refused = [](const std::string& dir, const std::string& problem) {
    REQUIRE_THROWS_WITH(sss::VectorSet::read(dir).stream("s"), Contains(problem));
  };
  refused(vector_set("no_width", R"([{"name": "a", "frac": 0, "signed": false}])", "s.hex", "1\n", 1), "width");
  refused(vector_set("wide", R"([{"name": "a", "width": 65, "frac": 0, "signed": false}])", "s.hex", "1\n", 1), "from 1 to 64");
  // Numbers that are no int: get<int>() of them would be undefined behaviour (fuzz_vector_manifest).
  refused(vector_set("huge", R"([{"name": "a", "width": 3e108, "frac": 0, "signed": false}])", "s.hex", "1\n", 1), "'width' is 3e+108");
  refused(vector_set("fraction", R"([{"name": "a", "width": 8, "frac": 1.5, "signed": false}])", "s.hex", "1\n", 1), "'frac' is 1.5");
  refused(vector_set("negative", kTwoFields, "s.hex", "1 1\n", -1), "'records' is -1");
  refused(vector_set("outside", kTwoFields, "../s.hex", "1 1\n", 1), "not a file name");
  refused(vector_set("too_few", kTwoFields, "s.hex", "1 1\n", 2), "the manifest says 2");
  refused(vector_set("beyond_width", kTwoFields, "s.hex", "100 1\n", 1), "not a hexadecimal word of the field's width");
  refused(vector_set("not_hex", kTwoFields, "s.hex", "zz 1\n", 1), "not a hexadecimal word");
  refused(vector_set("words", kTwoFields, "s.hex", "1\n", 1), "1 words for 2 fields");
  const std::string dir = scratch("no_streams");
  write(dir + "/manifest.json", R"({"format": "sss-vectors", "streams": []})");
  REQUIRE_THROWS_WITH(sss::VectorSet::read(dir), Contains("not an sss-vectors manifest"));
}

TEST_CASE("input files beyond their documented size limit are refused before they are read", "[inputs]") {
  using Catch::Matchers::Contains;
  const std::string dir = scratch("limits");
  // A JSON file of 1 MiB + 1 byte (valid JSON: whitespace), as a scene and as a profile.
  const std::string big = "{}" + std::string(sss::kMaxJsonFileBytes - 1, ' ');
  write(dir + "/scene.json", big);
  write(dir + "/profile.json", big);
  REQUIRE_THROWS_WITH(sss::read_scene_source(dir + "/scene.json"), Contains("more than the limit of 1048576"));
  REQUIRE_THROWS_WITH(sss::load_profile(dir + "/profile.json"), Contains("more than the limit of 1048576"));
  REQUIRE_THROWS_AS(sss::read_scene_source(dir + "/scene.json"), sss::InputError);
}

TEST_CASE("a scene with more lights than the limit is refused", "[inputs]") {
  sss::SceneSource source = sss::read_scene_source("slab");
  nlohmann::json light = source.root["lights"][0];
  source.root["lights"] = nlohmann::json::array();
  for (std::size_t i = 0; i <= sss::kMaxLights; ++i) source.root["lights"].push_back(light);
  REQUIRE_THROWS_WITH(sss::parse_scene(source), Catch::Matchers::Contains("257 lights, more than the limit of 256"));
  source.root["lights"].erase(source.root["lights"].begin());
  REQUIRE_NOTHROW(sss::parse_scene(source));
}
