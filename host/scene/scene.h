// Scene description: read from JSON (a file, or the text of a built-in scene) into plain structs.
// Format reference: README.md, "Scene files".
#pragma once

#include "hls/kernels/formats.h"
#include "host/scene/material.h"

#include <nlohmann/json.hpp>

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sss {

struct Light {
  enum class Type { Directional, Point };
  Type type = Type::Directional;
  glm::vec3 direction{0, 0, -1};  // directional: the direction the light travels
  glm::vec3 position{0, 0, 0};    // point
  glm::vec3 intensity{1, 1, 1};   // directional: irradiance at normal incidence; point: W/sr (1/mm^2 falloff)
};

struct Camera {
  glm::vec3 eye{0, 0, 5}, target{0, 0, 0}, up{0, 1, 0};
  float fov_y_degrees = 40.0f;
  int width = 512, height = 512;
};

enum class SamplingStrategy { Auto, Linear, Random, Grid, Normal, GridNormal };

// What one STL sample's Rd stands for: the paper's point (Rd at one point), or the area it
// represents, as a Gaussian just wide enough that the samples' spacing leaves no ripple through
// Rd (host/physics/dipole.h footprint_sigma_for_spacing, footprint_rd).
enum class SampleFootprint { Point, Gaussian };

// Where the part of Rd near x_out (within a radius of a few footprint sigmas, host/accel
// kNearRadiusPerSigma) comes from: the samples, as the rest (the paper's), or the pixels' own
// irradiance around x_out, which holds the detail finer than the samples' spacing that the
// footprint blurs (host/physics/dipole.h far_field_rd, host/physics/near_field.h).
enum class NearField { Samples, Pixel };

struct AlgorithmParams {
  int stl_capacity = 2048;
  SamplingStrategy strategy = SamplingStrategy::Auto;
  int grid_cells = 0;    // cells per axis for Grid / GridNormal; 0 = largest grid that fits the STL
  int normal_bins = 8;   // Normal / GridNormal: 2 k^2 latitude-longitude bins (8, 32, ...)
  uint64_t seed = 1;     // Random and the in-group choices
  bool virtual_points = true;  // fill the STL with area-distributed surface points on sparse meshes
  int relaxation_steps = 3;    // Lloyd steps centring each subsampled or virtual sample on its area
  int coverage_rays = 8;       // occlusion rays per light over each sample's area (1: its own point, the paper's)
  int asl_capacity = 2048;
  double threshold = 0.0;     // ASL keeps samples whose irradiance exceeds this (any channel)
  int table_size = 1024;
  double table_range_mm = 0.0;  // 0: automatic (99.9 % of Rd's energy, capped by the object's extent)
  hls::TableMapping table_mapping = hls::TableMapping::Radius;  // "r", "r2", "log_r2"
  bool table_interpolation = false;
  int table_log_mantissa_bits = -1;  // log_r2: 2^m bins per octave; -1: automatic (16 octaves)
  SampleFootprint footprint = SampleFootprint::Gaussian;
  NearField near_field = NearField::Pixel;
  double reference_tolerance = 0.01;  // the reference's bound on its quadrature error, relative to B
  int output_stride = 1;  // pass 2 evaluates every output_stride-th pixel and row; the host interpolates
};

struct Shape {
  std::string type;  // "bulb", "sphere", "slab"
  double size = 1.0;        // sphere radius / slab width / bulb length
  double thickness = 0.1;   // slab thickness
  int resolution = 64;      // tessellation
};

struct SurfaceShading {
  glm::vec3 diffuse{0.15f, 0.15f, 0.15f};  // Lambertian albedo of the surface reflection
  float specular = 1.0f;                   // weight of the Schlick-weighted Blinn-Phong lobe
  float shininess = 60.0f;
};

struct Scene {
  std::string name;
  std::string mesh_path;  // empty: use `shape`
  Shape shape;
  glm::mat4 transform{1.0f};
  double mm_per_unit = 1.0;
  Material material;
  SurfaceShading surface;
  std::vector<Light> lights;
  Camera camera;
  AlgorithmParams algorithm;
  glm::vec3 background{0.02f, 0.02f, 0.025f};
  float exposure = 1.0f;
  std::string source_text;  // the JSON it was read from, normalised (for caching and the report)
};

// A scene's JSON before it is interpreted, so that command-line options can override fields.
struct SceneSource {
  nlohmann::json root;
  std::string where;     // the file path or "built-in scene 'NAME'", for error messages
  std::string base_dir;  // relative mesh paths are relative to this
};

// `name_or_path`: a built-in scene name ("default", ...) or a JSON file path.
// Throws std::runtime_error naming the file and the problem.
SceneSource read_scene_source(const std::string& name_or_path);
// Interprets and validates; throws std::runtime_error naming the field.
Scene parse_scene(const SceneSource& source);
Scene load_scene(const std::string& name_or_path);
std::vector<std::string> builtin_scene_names();

// One light from the command line, "dir:dx,dy,dz[:r,g,b]" or "point:x,y,z[:r,g,b]", as scene JSON.
nlohmann::json light_spec_json(const std::string& spec);
SamplingStrategy parse_strategy(const std::string& name);
hls::TableMapping parse_table_mapping(const std::string& name);
// The log mapping's bins per octave as 2^m: the configured m, or the one that spreads the table
// over 16 octaves of r^2 (r down to r_max / 256), as far as the size allows.
int log_mantissa_bits(const AlgorithmParams& params);
std::string table_mapping_name(hls::TableMapping mapping);
std::string strategy_name(SamplingStrategy strategy);
SampleFootprint parse_footprint(const std::string& name);
std::string footprint_name(SampleFootprint footprint);
NearField parse_near_field(const std::string& name);
std::string near_field_name(NearField near_field);

}  // namespace sss
