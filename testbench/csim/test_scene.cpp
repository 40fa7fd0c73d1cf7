// Scene files: the built-in scenes load, and broken input is refused with a message that names
// the field and the problem.
#include "test_support.h"

#include <catch2/catch.hpp>

using namespace sss;
using namespace sss::test;

TEST_CASE("scene: every built-in scene parses", "[scene]") {
  for (const std::string& name : builtin_scene_names()) {
    INFO(name);
    const Scene scene = load_scene(name);
    CHECK(scene.name == name);
    CHECK(!scene.lights.empty());
    CHECK(scene.mesh_path.empty());
  }
}

TEST_CASE("scene: broken fields are refused naming the field", "[scene]") {
  auto refused = [](const SceneEdit& edit) {
    try {
      edited_scene("default", edit);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK_THAT(refused([](nlohmann::json& r) { r["colour"] = 1; }), Catch::Contains("unknown field 'colour'"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["lights"][0]["type"] = "spot"; }), Catch::Contains("lights[0].type"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["lights"][0]["direction"] = {0, 0, 0}; }), Catch::Contains("zero"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["material"] = "unobtainium"; }), Catch::Contains("unobtainium"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["material"] = {{"sigma_s_prime", {1, 1, -1}}, {"sigma_a", {0, 0, 0}}}; }),
             Catch::Contains("sigma_s_prime"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["camera"]["width"] = 0; }), Catch::Contains("camera.width"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["camera"]["fov_y"] = 190; }), Catch::Contains("fov_y"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["algorithm"]["threshold"] = -1; }), Catch::Contains("threshold"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["algorithm"]["sampling"] = "clever"; }), Catch::Contains("clever"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["mesh"] = "x.ply"; }), Catch::Contains("exactly one of 'mesh'"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["mm_per_unit"] = 0; }), Catch::Contains("mm_per_unit"));
  CHECK_THAT(refused([](nlohmann::json& r) { r["shape"]["type"] = "teapot"; }), Catch::Contains("accepted"));
}

TEST_CASE("scene: a missing mesh file or unknown shape fails when the frame is prepared", "[scene]") {
  const Scene teapot = edited_scene("default", [](nlohmann::json& r) { r["shape"]["type"] = "teapot"; });
  REQUIRE_THROWS_WITH(prepare_frame(teapot), Catch::Contains("teapot"));
  const Scene missing = edited_scene("default", [](nlohmann::json& r) {
    r.erase("shape");
    r["mesh"] = "/nonexistent/bunny.ply";
  });
  REQUIRE_THROWS_WITH(prepare_frame(missing), Catch::Contains("/nonexistent/bunny.ply"));
  REQUIRE_THROWS_WITH(load_scene("/nonexistent/scene.json"), Catch::Contains("no such scene file"));
}

TEST_CASE("scene: command-line light specs", "[scene]") {
  const nlohmann::json dir = light_spec_json("dir:0,0,-1:2,2,2");
  CHECK(dir["type"] == "directional");
  CHECK(dir["intensity"][0] == 2.0);
  CHECK(light_spec_json("point:1,2,3")["position"][2] == 3.0);
  REQUIRE_THROWS_WITH(light_spec_json("spot:1,2,3"), Catch::Contains("spot"));
  REQUIRE_THROWS_WITH(light_spec_json("dir:1,2"), Catch::Contains("three"));
  REQUIRE_THROWS_WITH(light_spec_json("dir:1,x,2"), Catch::Contains("'x' is not a number"));
}
