// Tests for host/mesh: PLY (ascii, both binary byte orders) and OBJ loading, error reporting,
// normals, areas and transforms. Every test file is written here, byte by byte for the binary
// ones, so the expected values come from the geometry and not from the loader.
#include "host/scene/mesh.h"

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Catch::Contains;

#ifdef SSS_BUNNY_PATH
constexpr const char* kBunnyPath = SSS_BUNNY_PATH;
#else
constexpr const char* kBunnyPath = "/work/shared/models/bunny.ply";
#endif

// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::random_device random;
    const auto tag = std::to_string(random()) + std::to_string(random());
    dir_ = fs::temp_directory_path() / ("sss_test_mesh_" + tag);
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string write(const std::string& name, const std::string& contents) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << contents;
    return path.string();
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------
// Reference shapes

// Unit cube [0,1]^3: the bottom square counter-clockwise from the origin, then the top one.
const std::vector<glm::vec3> kCubePositions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                               {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
// Counter-clockwise seen from outside: bottom, top, front (y=0), back (y=1), left, right.
const std::vector<std::array<int, 4>> kCubeQuads = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                    {3, 7, 6, 2}, {0, 4, 7, 3}, {1, 2, 6, 5}};
// The fan (a,b,c), (a,c,d) of each quad above, written out by hand.
const std::vector<glm::uvec3> kCubeTriangles = {{0, 3, 2}, {0, 2, 1}, {4, 5, 6}, {4, 6, 7},
                                                {0, 1, 5}, {0, 5, 4}, {3, 7, 6}, {3, 6, 2},
                                                {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};

// Regular tetrahedron centred at the origin, edge 2*sqrt(2); faces counter-clockwise from outside.
const std::vector<glm::vec3> kTetraPositions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
const std::vector<glm::uvec3> kTetraTriangles = {{0, 1, 2}, {1, 3, 2}, {0, 2, 3}, {0, 3, 1}};
const double kTetraEdge = 2.0 * std::sqrt(2.0);

glm::dvec3 centroid(const sss::Mesh& mesh) {
  glm::dvec3 sum(0.0);
  for (const glm::vec3& p : mesh.positions) sum += glm::dvec3(p);
  return sum / static_cast<double>(mesh.positions.size());
}

void require_outward_unit_normals(const sss::Mesh& mesh, const std::vector<glm::vec3>& normals) {
  REQUIRE(normals.size() == mesh.positions.size());
  const glm::dvec3 centre = centroid(mesh);
  for (std::size_t v = 0; v < normals.size(); ++v) {
    INFO("vertex " << v);
    CHECK(glm::length(normals[v]) == Approx(1.0).margin(1e-6));
    CHECK(glm::dot(glm::dvec3(normals[v]), glm::dvec3(mesh.positions[v]) - centre) > 0.0);
  }
}

void require_outward_triangles(const sss::Mesh& mesh) {
  const glm::dvec3 centre = centroid(mesh);
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t[0]]), b(mesh.positions[t[1]]), c(mesh.positions[t[2]]);
    CHECK(glm::dot(glm::cross(b - a, c - a), (a + b + c) / 3.0 - centre) > 0.0);
  }
}

void require_vec_near(const glm::vec3& actual, const glm::vec3& expected, double margin = 1e-6) {
  INFO("actual (" << actual.x << ", " << actual.y << ", " << actual.z << "), expected (" << expected.x << ", "
                  << expected.y << ", " << expected.z << ")");
  CHECK(glm::length(glm::dvec3(actual) - glm::dvec3(expected)) <= margin);
}

// ---------------------------------------------------------------------------------------------
// Writing PLY files

enum class Encoding { Ascii, LittleEndian, BigEndian };

const char* format_name(Encoding encoding) {
  switch (encoding) {
    case Encoding::Ascii: return "ascii";
    case Encoding::LittleEndian: return "binary_little_endian";
    case Encoding::BigEndian: return "binary_big_endian";
  }
  return "";
}

// Appends PLY values of a named type in the chosen encoding.
class PlyData {
 public:
  explicit PlyData(Encoding encoding) : encoding_(encoding) {}

  void value(const std::string& type, double v) {
    if (type == "char" || type == "int8") put(static_cast<std::int8_t>(v));
    else if (type == "uchar" || type == "uint8") put(static_cast<std::uint8_t>(v));
    else if (type == "short" || type == "int16") put(static_cast<std::int16_t>(v));
    else if (type == "ushort" || type == "uint16") put(static_cast<std::uint16_t>(v));
    else if (type == "int" || type == "int32") put(static_cast<std::int32_t>(v));
    else if (type == "uint" || type == "uint32") put(static_cast<std::uint32_t>(v));
    else if (type == "float" || type == "float32") put(static_cast<float>(v));
    else if (type == "double" || type == "float64") put(v);
    else FAIL("test bug: unknown type " << type);
  }

  // Ascii elements end with a line break; binary ones just end.
  void end_element() {
    if (encoding_ == Encoding::Ascii) bytes_.back() = '\n';
  }

  const std::string& bytes() const { return bytes_; }

 private:
  template <class T>
  void put(T v) {
    if (encoding_ == Encoding::Ascii) {
      char text[40];
      if constexpr (std::is_floating_point_v<T>)
        std::snprintf(text, sizeof text, "%.9g ", static_cast<double>(v));
      else
        std::snprintf(text, sizeof text, "%lld ", static_cast<long long>(v));
      bytes_ += text;
      return;
    }
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), &v, sizeof(T));
    const bool file_is_little = encoding_ == Encoding::LittleEndian;
    if (file_is_little != (std::endian::native == std::endian::little)) std::reverse(raw.begin(), raw.end());
    bytes_.append(raw.data(), raw.size());
  }

  Encoding encoding_;
  std::string bytes_;
};

// The unit cube with things a loader must step over: vertex properties around x, y and z, an
// `edge` element (with a list) between vertices and faces, and lists and a scalar in the face
// element around vertex_indices.
std::string cube_ply_with_extras(Encoding encoding) {
  std::string text = std::string("ply\nformat ") + format_name(encoding) +
                     " 1.0\n"
                     "comment written by test_mesh.cpp\n"
                     "obj_info extra elements and properties must be skipped\n"
                     "element vertex 8\n"
                     "property float x\n"
                     "property uchar red\n"
                     "property float y\n"
                     "property double quality\n"
                     "property float z\n"
                     "element edge 2\n"
                     "property int vertex1\n"
                     "property list uchar short path\n"
                     "property int vertex2\n"
                     "element face 6\n"
                     "property list uchar float texcoord\n"
                     "property list uchar int vertex_indices\n"
                     "property uchar flags\n"
                     "property list uchar uint material_ids\n"
                     "end_header\n";
  PlyData data(encoding);
  for (std::size_t i = 0; i < kCubePositions.size(); ++i) {
    const glm::vec3& p = kCubePositions[i];
    data.value("float", p.x);
    data.value("uchar", 200 + i);
    data.value("float", p.y);
    data.value("double", 0.25 * i);
    data.value("float", p.z);
    data.end_element();
  }
  for (int edge = 0; edge < 2; ++edge) {
    data.value("int", edge);
    data.value("uchar", 3);
    for (int step : {-1, 2, -3}) data.value("short", step);
    data.value("int", edge + 1);
    data.end_element();
  }
  for (const auto& quad : kCubeQuads) {
    data.value("uchar", 2);
    data.value("float", 0.5);
    data.value("float", 0.75);
    data.value("uchar", 4);
    for (int corner : quad) data.value("int", corner);
    data.value("uchar", 7);
    data.value("uchar", 2);
    data.value("uint", 1);
    data.value("uint", 5);
    data.end_element();
  }
  return text + data.bytes();
}

// The cube in binary with coordinates (and, for integer types, indices) of one type.
std::string cube_ply_typed(Encoding encoding, const std::string& type, bool integer_type) {
  const std::string index_type = integer_type ? type : "int";
  std::string text = std::string("ply\nformat ") + format_name(encoding) + " 1.0\nelement vertex 8\n" +
                     "property " + type + " x\nproperty " + type + " y\nproperty " + type + " z\n" +
                     "element face 6\nproperty list uint8 " + index_type + " vertex_index\nend_header\n";
  PlyData data(encoding);
  for (const glm::vec3& p : kCubePositions) {
    for (int axis = 0; axis < 3; ++axis) data.value(type, p[axis]);
    data.end_element();
  }
  for (const auto& quad : kCubeQuads) {
    data.value("uint8", 4);
    for (int corner : quad) data.value(index_type, corner);
    data.end_element();
  }
  return text + data.bytes();
}

const std::vector<std::string> kCubeVertexLines = {"0 0 0", "1 0 0", "1 1 0", "0 1 0",
                                                   "0 0 1", "1 0 1", "1 1 1", "0 1 1"};
const std::vector<std::string> kCubeFaceLines = {"4 0 3 2 1", "4 4 5 6 7", "4 0 1 5 4",
                                                 "4 3 7 6 2", "4 0 4 7 3", "4 1 2 6 5"};

// A nine-line header (so vertex i sits on line 10 + i) followed by the given data lines.
std::string ascii_ply(std::size_t vertex_count, const std::vector<std::string>& vertex_lines,
                      std::size_t face_count, const std::vector<std::string>& face_lines) {
  std::string text = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(vertex_count) +
                     "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                     std::to_string(face_count) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& line : vertex_lines) text += line + "\n";
  for (const auto& line : face_lines) text += line + "\n";
  return text;
}

std::string ascii_cube_ply() { return ascii_ply(8, kCubeVertexLines, 6, kCubeFaceLines); }

void require_cube(const sss::Mesh& mesh) {
  REQUIRE(mesh.positions == kCubePositions);
  REQUIRE(mesh.triangles == kCubeTriangles);
  CHECK(sss::surface_area(mesh) == Approx(6.0).epsilon(1e-12));
}

void require_load_error(const std::string& path, const std::string& problem) {
  INFO("expected a MeshError mentioning \"" << problem << "\"");
  REQUIRE_THROWS_AS(sss::load_mesh(path), sss::MeshError);
  REQUIRE_THROWS_WITH(sss::load_mesh(path), Contains(path) && Contains(problem));
}

std::string cube_obj_text() {
  return "# cube of six quads in every face-corner form\n"
         "mtllib cube.mtl\n"
         "o cube\n"
         "g faces\n"
         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
         "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1  # trailing comment\n"
         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
         "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n"
         "usemtl red\n"
         "s off\n"
         "f 1/1/1 4/2/1 3/3/1 2/4/1\n"
         "f 5/1/2 6/2/2 7/3/2 8/4/2\n"
         "f 1//3 2//3 6//3 5//3\n"
         "f 4/1 8/2 7/3 3/4\n"
         "f 1 5 8 4\r\n"
         "f 2/1/6 3/2/6 7/3/6 6/4/6\n";
}

std::string tetra_obj_prefix() { return "v 1 1 1\nv 1 -1 -1\nv -1 1 -1\nv -1 -1 1\n"; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// PLY

TEST_CASE("mesh: ascii, little- and big-endian PLY cubes with extra data load to the same mesh", "[mesh]") {
  TempDir dir;
  for (Encoding encoding : {Encoding::Ascii, Encoding::LittleEndian, Encoding::BigEndian}) {
    INFO("format " << format_name(encoding));
    const sss::Mesh mesh =
        sss::load_mesh(dir.write(std::string("cube_") + format_name(encoding) + ".ply", cube_ply_with_extras(encoding)));
    require_cube(mesh);
    require_outward_triangles(mesh);
  }
}

TEST_CASE("mesh: PLY coordinates and indices may use every scalar type name", "[mesh]") {
  TempDir dir;
  const std::vector<std::pair<std::string, bool>> types = {
      {"char", true},     {"uchar", true},   {"short", true},   {"ushort", true},
      {"int", true},      {"uint", true},    {"float", false},  {"double", false},
      {"int8", true},     {"uint8", true},   {"int16", true},   {"uint16", true},
      {"int32", true},    {"uint32", true},  {"float32", false}, {"float64", false}};
  for (std::size_t i = 0; i < types.size(); ++i) {
    const auto& [type, integer] = types[i];
    const Encoding encoding = i % 2 == 0 ? Encoding::LittleEndian : Encoding::BigEndian;
    INFO("type " << type << ", " << format_name(encoding));
    require_cube(sss::load_mesh(dir.write("cube_" + type + ".ply", cube_ply_typed(encoding, type, integer))));
  }
}

TEST_CASE("mesh: extension is matched case-insensitively and PLY lines may end in CRLF", "[mesh]") {
  TempDir dir;
  std::string text;
  for (char c : ascii_cube_ply()) text += c == '\n' ? std::string("\r\n") : std::string(1, c);
  require_cube(sss::load_mesh(dir.write("CUBE.PLY", text)));
}

TEST_CASE("mesh: regular tetrahedron has area sqrt(3) a^2 and a quarter of it at each vertex", "[mesh]") {
  TempDir dir;
  const std::string path = dir.write("tetra.ply", ascii_ply(4, {"1 1 1", "1 -1 -1", "-1 1 -1", "-1 -1 1"}, 4,
                                                            {"3 0 1 2", "3 1 3 2", "3 0 2 3", "3 0 3 1"}));
  const sss::Mesh mesh = sss::load_mesh(path);
  REQUIRE(mesh.positions == kTetraPositions);
  REQUIRE(mesh.triangles == kTetraTriangles);
  const double area = std::sqrt(3.0) * kTetraEdge * kTetraEdge;
  CHECK(sss::surface_area(mesh) == Approx(area).epsilon(1e-12));
  for (double vertex_area : sss::vertex_areas(mesh)) CHECK(vertex_area == Approx(area / 4.0).epsilon(1e-12));
}

TEST_CASE("mesh: PLY file normals are normalised, and one zero normal means all are computed", "[mesh]") {
  TempDir dir;
  std::vector<std::string> lines;
  for (const glm::vec3& p : kCubePositions) {
    const glm::vec3 n = 4.0f * (p - glm::vec3(0.5f));  // length 2*sqrt(3): not unit on purpose
    lines.push_back(std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " " +
                    std::to_string(n.x) + " " + std::to_string(n.y) + " " + std::to_string(n.z));
  }
  auto with_normals = [&](const std::vector<std::string>& vertex_lines) {
    std::string text = ascii_ply(8, vertex_lines, 6, kCubeFaceLines);
    const std::string xyz = "property float z\n";
    text.insert(text.find(xyz) + xyz.size(), "property float nx\nproperty float ny\nproperty float nz\n");
    return text;
  };

  const sss::Mesh mesh = sss::load_mesh(dir.write("normals.ply", with_normals(lines)));
  for (std::size_t v = 0; v < 8; ++v)
    require_vec_near(mesh.normals[v], glm::normalize(kCubePositions[v] - glm::vec3(0.5f)));

  lines[5] = "1 0 1 0 0 0";
  const sss::Mesh fallback = sss::load_mesh(dir.write("zero_normal.ply", with_normals(lines)));
  CHECK(fallback.normals == sss::area_weighted_normals(fallback));
  require_outward_unit_normals(fallback, fallback.normals);
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST_CASE("mesh: OBJ cube of six quads in every corner form gives twelve triangles", "[mesh]") {
  TempDir dir;
  const sss::Mesh mesh = sss::load_mesh(dir.write("cube.obj", cube_obj_text()));
  require_cube(mesh);
  // Each corner is shared by three faces with different normals, so the normals are computed.
  CHECK(mesh.normals == sss::area_weighted_normals(mesh));
  require_outward_unit_normals(mesh, mesh.normals);
}

TEST_CASE("mesh: OBJ negative indices count back from the latest vertex", "[mesh]") {
  TempDir dir;
  const std::string text =
      "v 1 1 1\nv 1 -1 -1\nv -1 1 -1\n"
      "f -3 -2 -1\n"
      "v -1 -1 1\n"
      "f -3 -1 -2\n"
      "vn 0 0 1\n"
      "f -4//-1 -2//-1 -1//-1\n"
      "vt 0 0\n"
      "f -4/-1 -1/-1 -3/-1\n";
  const sss::Mesh mesh = sss::load_mesh(dir.write("relative.obj", text));
  REQUIRE(mesh.positions == kTetraPositions);
  REQUIRE(mesh.triangles == kTetraTriangles);
}

TEST_CASE("mesh: OBJ normals are used only when every vertex has one consistent normal", "[mesh]") {
  TempDir dir;
  SECTION("consistent, even through two vn records with the same value") {
    const std::string text = tetra_obj_prefix() +
                             "vn 0 0 2\nvn 0 0 2\n"
                             "f 1//1 2//1 3//1\nf 2//1 4//1 3//2\nf 1//2 3//2 4//2\nf 1//1 4//2 2//2\n";
    const sss::Mesh mesh = sss::load_mesh(dir.write("consistent.obj", text));
    for (const glm::vec3& n : mesh.normals) require_vec_near(n, {0, 0, 1});
  }
  SECTION("a vertex with two different normals: computed normals, radial for the regular tetrahedron") {
    const std::string text = tetra_obj_prefix() +
                             "vn 0 0 2\nvn 0 2 0\n"
                             "f 1//1 2//1 3//1\nf 2//1 4//1 3//1\nf 1//2 3//1 4//1\nf 1//1 4//1 2//1\n";
    const sss::Mesh mesh = sss::load_mesh(dir.write("inconsistent.obj", text));
    for (std::size_t v = 0; v < 4; ++v) require_vec_near(mesh.normals[v], kTetraPositions[v] / std::sqrt(3.0f));
  }
}

// ---------------------------------------------------------------------------------------------
// Normals, areas, transforms

TEST_CASE("mesh: area-weighted normals of closed convex shapes point outward with unit length", "[mesh]") {
  const sss::Mesh cube{kCubePositions, {}, kCubeTriangles};
  require_outward_unit_normals(cube, sss::area_weighted_normals(cube));

  // By symmetry the normal at a vertex of the centred regular tetrahedron is along its position.
  const sss::Mesh tetra{kTetraPositions, {}, kTetraTriangles};
  const auto normals = sss::area_weighted_normals(tetra);
  require_outward_unit_normals(tetra, normals);
  for (std::size_t v = 0; v < 4; ++v) require_vec_near(normals[v], kTetraPositions[v] / std::sqrt(3.0f));
}

TEST_CASE("mesh: isolated vertices and cancelling faces get zero normals", "[mesh]") {
  // Triangle 0-1-2 and the same triangle reversed; vertex 3 is on no triangle.
  const sss::Mesh mesh{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}}, {}, {{0, 1, 2}, {0, 2, 1}}};
  for (const glm::vec3& n : sss::area_weighted_normals(mesh)) CHECK(n == glm::vec3(0.0f));
}

TEST_CASE("mesh: vertex areas sum to the surface area", "[mesh]") {
  const sss::Mesh cube{kCubePositions, {}, kCubeTriangles};
  const auto areas = sss::vertex_areas(cube);
  double sum = 0.0;
  for (double area : areas) sum += area;
  CHECK(sum == Approx(6.0).epsilon(1e-12));
  CHECK(sum == Approx(sss::surface_area(cube)).epsilon(1e-12));
}

TEST_CASE("mesh: transform_mesh with scale k multiplies area by k^2 and keeps normals unit", "[mesh]") {
  sss::Mesh cube{kCubePositions, {}, kCubeTriangles};
  cube.normals = sss::area_weighted_normals(cube);
  const float k = 3.0f;
  const glm::vec3 offset(1, 2, 3);
  sss::transform_mesh(cube, glm::scale(glm::translate(glm::mat4(1.0f), offset), glm::vec3(k)));
  CHECK(sss::surface_area(cube) == Approx(6.0 * k * k).epsilon(1e-6));
  for (std::size_t v = 0; v < 8; ++v) require_vec_near(cube.positions[v], k * kCubePositions[v] + offset, 1e-5);
  require_outward_unit_normals(cube, cube.normals);
}

TEST_CASE("mesh: transform_mesh maps normals by the inverse transpose, also through a mirror", "[mesh]") {
  // A tilted triangle: after any invertible linear map, its vertex normals must equal the unit
  // geometric normal of the mapped triangle as stored (counter-clockwise).
  const glm::mat4 shear_scale = glm::mat4(glm::vec4(2, 0, 0, 0), glm::vec4(0.5f, 1, 0, 0), glm::vec4(0, 0.3f, 0.2f, 0),
                                          glm::vec4(0, 0, 0, 1));
  const glm::mat4 mirrored = glm::scale(shear_scale, glm::vec3(-1, 1, 1));
  for (const glm::mat4& transform : {shear_scale, mirrored}) {
    sss::Mesh triangle{{{0, 0, 0}, {1, 0, 0}, {0, 1, 1}}, {}, {{0, 1, 2}}};
    triangle.normals = sss::area_weighted_normals(triangle);
    sss::transform_mesh(triangle, transform);
    const glm::uvec3 t = triangle.triangles[0];
    const glm::vec3 expected =
        glm::normalize(glm::cross(triangle.positions[t[1]] - triangle.positions[t[0]],
                                  triangle.positions[t[2]] - triangle.positions[t[0]]));
    for (const glm::vec3& n : triangle.normals) require_vec_near(n, expected, 1e-5);
  }

  sss::Mesh cube{kCubePositions, {}, kCubeTriangles};
  cube.normals = sss::area_weighted_normals(cube);
  sss::transform_mesh(cube, glm::scale(glm::mat4(1.0f), glm::vec3(-1, 1, 1)));
  require_outward_triangles(cube);
  require_outward_unit_normals(cube, cube.normals);
  CHECK(sss::surface_area(cube) == Approx(6.0).epsilon(1e-12));
}

TEST_CASE("mesh: transform_mesh keeps zero normals zero", "[mesh]") {
  sss::Mesh mesh{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}}, {}, {{0, 1, 2}}};
  mesh.normals = sss::area_weighted_normals(mesh);
  sss::transform_mesh(mesh, glm::scale(glm::mat4(1.0f), glm::vec3(2, 3, 4)));
  CHECK(mesh.normals[3] == glm::vec3(0.0f));
  require_vec_near(mesh.normals[0], {0, 0, 1});
}

TEST_CASE("mesh: validate_mesh rejects out-of-range indices and non-finite coordinates", "[mesh]") {
  sss::Mesh mesh{kCubePositions, {}, kCubeTriangles};
  REQUIRE_NOTHROW(sss::validate_mesh(mesh, "cube"));
  SECTION("index") {
    mesh.triangles[4][1] = 8;
    REQUIRE_THROWS_WITH(sss::validate_mesh(mesh, "cube"),
                        Contains("cube") && Contains("triangle 4 has vertex index 8 but there are only 8 vertices"));
  }
  SECTION("coordinate") {
    mesh.positions[2].y = std::numeric_limits<float>::quiet_NaN();
    REQUIRE_THROWS_WITH(sss::validate_mesh(mesh, "cube"), Contains("cube") && Contains("vertex 2 has a non-finite"));
  }
}

// ---------------------------------------------------------------------------------------------
// Broken input

TEST_CASE("mesh: unreadable files and unknown extensions raise MeshError", "[mesh]") {
  TempDir dir;
  SECTION("missing file") { require_load_error(dir.path("missing.ply"), "not found"); }
  SECTION("directory") {
    fs::create_directory(dir.path("folder.obj"));
    require_load_error(dir.path("folder.obj"), "not a regular file");
  }
  SECTION("unknown extension") { require_load_error(dir.write("cube.stl", ascii_cube_ply()), "extension"); }
  SECTION("no extension") { require_load_error(dir.write("cube", ascii_cube_ply()), "extension"); }
}

TEST_CASE("mesh: malformed PLY headers raise MeshError naming file and problem", "[mesh]") {
  TempDir dir;
  const std::string cube = ascii_cube_ply();
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string text = cube;
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  SECTION("magic") { require_load_error(dir.write("magic.ply", replaced("ply\n", "plx\n")), "magic"); }
  SECTION("format") {
    require_load_error(dir.write("format.ply", replaced("ascii", "binary_middle_endian")), "unsupported PLY format");
  }
  SECTION("version") { require_load_error(dir.write("version.ply", replaced("1.0", "2.0")), "unsupported PLY version"); }
  SECTION("missing y") {
    require_load_error(dir.write("no_y.ply", replaced("property float y\n", "")), "no 'y' property");
  }
  SECTION("unknown type") {
    require_load_error(dir.write("type.ply", replaced("float y", "quad y")), "unknown PLY property type 'quad'");
  }
  SECTION("no end_header") {
    require_load_error(dir.write("open.ply", cube.substr(0, cube.find("end_header"))), "end_header");
  }
  SECTION("unknown keyword") {
    require_load_error(dir.write("keyword.ply", replaced("end_header", "remark\nend_header")), "unknown PLY header keyword 'remark'");
  }
  SECTION("no vertex indices") {
    require_load_error(dir.write("faces.ply", replaced("vertex_indices", "corners")), "vertex_indices");
  }
}

TEST_CASE("mesh: malformed PLY data raise MeshError naming file, line and problem", "[mesh]") {
  TempDir dir;
  auto vertices_with = [](std::size_t i, const std::string& line) {
    auto lines = kCubeVertexLines;
    lines[i] = line;
    return lines;
  };
  auto faces_with = [](std::size_t i, const std::string& line) {
    auto lines = kCubeFaceLines;
    lines[i] = line;
    return lines;
  };
  const std::vector<std::string> five_vertices(kCubeVertexLines.begin(), kCubeVertexLines.begin() + 5);
  const std::vector<std::string> four_faces(kCubeFaceLines.begin(), kCubeFaceLines.begin() + 4);

  SECTION("ascii vertices truncated") {
    require_load_error(dir.write("short_v.ply", ascii_ply(8, five_vertices, 0, {})),
                       "truncated: the data ends after 5 of 8 vertex elements");
  }
  SECTION("ascii faces truncated") {
    require_load_error(dir.write("short_f.ply", ascii_ply(8, kCubeVertexLines, 6, four_faces)), "4 of 6 face");
  }
  SECTION("non-numeric value") {
    const std::string path = dir.write("word.ply", ascii_ply(8, vertices_with(2, "1 one 0"), 6, kCubeFaceLines));
    require_load_error(path, "line 12: vertex 2 has a non-numeric value 'one'");
  }
  SECTION("index out of range") {
    const std::string path = dir.write("range.ply", ascii_ply(8, kCubeVertexLines, 6, faces_with(3, "4 3 7 99 2")));
    require_load_error(path, "line 21: face 3 has vertex index 99 but there are only 8 vertices");
  }
  SECTION("negative index") {
    const std::string path = dir.write("neg.ply", ascii_ply(8, kCubeVertexLines, 6, faces_with(0, "3 0 -1 2")));
    require_load_error(path, "line 18: face 0 has invalid vertex index -1");
  }
  SECTION("nan coordinate") {
    const std::string path = dir.write("nan.ply", ascii_ply(8, vertices_with(7, "nan 1 1"), 6, kCubeFaceLines));
    require_load_error(path, "line 17: vertex 7 has a non-finite coordinate");
  }
  SECTION("infinite coordinate") {
    const std::string path = dir.write("inf.ply", ascii_ply(8, vertices_with(0, "0 -inf 0"), 6, kCubeFaceLines));
    require_load_error(path, "non-finite");
  }
  SECTION("face with two vertices") {
    const std::string path = dir.write("edge.ply", ascii_ply(8, kCubeVertexLines, 6, faces_with(1, "2 4 5")));
    require_load_error(path, "face 1 has only 2 vertices");
  }
  SECTION("too many values on a line") {
    const std::string path = dir.write("extra.ply", ascii_ply(8, vertices_with(1, "1 0 0 4"), 6, kCubeFaceLines));
    require_load_error(path, "line 11: vertex 1 has more values than the header declares");
  }
  SECTION("zero faces") {
    require_load_error(dir.write("empty.ply", ascii_ply(8, kCubeVertexLines, 0, {})), "no triangles");
  }
  SECTION("no face element") {
    std::string text = ascii_ply(8, kCubeVertexLines, 0, {});
    const std::string faces = "element face 0\nproperty list uchar int vertex_indices\n";
    text.erase(text.find(faces), faces.size());
    require_load_error(dir.write("points.ply", text), "no triangles");
  }
}

TEST_CASE("mesh: truncated and non-finite binary PLY raise MeshError", "[mesh]") {
  TempDir dir;
  for (Encoding encoding : {Encoding::LittleEndian, Encoding::BigEndian}) {
    INFO("format " << format_name(encoding));
    const std::string whole = cube_ply_typed(encoding, "float", false);
    const std::size_t header = whole.find("end_header\n") + 11;
    // 12 bytes per vertex, 1 + 4 * 4 = 17 per face.
    require_load_error(dir.write("cut_v.ply", whole.substr(0, header + 3 * 12 + 5)), "3 of 8 vertex");
    require_load_error(dir.write("cut_f.ply", whole.substr(0, whole.size() - 1)), "5 of 6 face");

    // Vertex 4's y becomes the quiet NaN 0x7fc00000, spelled in the file's byte order.
    std::string nan = whole;
    const std::string bytes = encoding == Encoding::LittleEndian ? std::string("\x00\x00\xc0\x7f", 4)
                                                                 : std::string("\x7f\xc0\x00\x00", 4);
    nan.replace(header + 4 * 12 + 4, 4, bytes);
    require_load_error(dir.write("nan.ply", nan), "vertex 4 has a non-finite coordinate");
  }
}

TEST_CASE("mesh: malformed OBJ files raise MeshError naming file, line and problem", "[mesh]") {
  TempDir dir;
  const std::string tetra = tetra_obj_prefix();
  SECTION("non-numeric coordinate") {
    require_load_error(dir.write("word.obj", "v 0 0 0\nv 0 zero 0\n"), "line 2: non-numeric coordinate 'zero'");
  }
  SECTION("too few coordinates") { require_load_error(dir.write("short.obj", "v 0 0\n"), "three coordinates"); }
  SECTION("non-numeric index") {
    require_load_error(dir.write("index.obj", tetra + "f 1 two 3\n"), "line 5: non-numeric vertex index 'two'");
  }
  SECTION("non-numeric texture index") {
    require_load_error(dir.write("tex.obj", tetra + "f 1/a 2/1 3/1\n"), "non-numeric texture index 'a'");
  }
  SECTION("index out of range") {
    require_load_error(dir.write("range.obj", tetra + "f 1 2 3\nf 1 2 9\n"),
                       "line 6: face has vertex index 9 but there are only 4 vertices");
  }
  SECTION("relative index before the first vertex") {
    require_load_error(dir.write("relative.obj", tetra + "f -1 -2 -5\n"), "line 5: relative vertex index -5");
  }
  SECTION("index zero") { require_load_error(dir.write("zero.obj", tetra + "f 0 1 2\n"), "index 0 is invalid"); }
  SECTION("normal index out of range") {
    require_load_error(dir.write("normal.obj", tetra + "vn 0 0 1\nf 1//1 2//1 3//2\n"), "normal index 2");
  }
  SECTION("malformed corner") {
    require_load_error(dir.write("corner.obj", tetra + "f 1/1/1/1 2 3\n"), "malformed face corner");
  }
  SECTION("non-finite coordinate") {
    require_load_error(dir.write("nan.obj", "v 0 0 0\nv 0 nan 0\n"), "line 2: vertex has a non-finite coordinate");
    require_load_error(dir.write("huge.obj", "v 0 0 0\nv 0 1e999 0\n"), "line 2: vertex has a non-finite coordinate");
  }
  SECTION("face with two vertices") {
    require_load_error(dir.write("edge.obj", tetra + "f 1 2\n"), "line 5: face has only 2 vertices");
  }
  SECTION("no faces") { require_load_error(dir.write("points.obj", tetra), "no triangles"); }
}

// ---------------------------------------------------------------------------------------------
// A real scan

TEST_CASE("mesh: the Stanford bunny loads with its published counts and unit normals", "[mesh]") {
  if (!fs::exists(kBunnyPath)) {
    WARN("skipped: Stanford bunny not found at " << kBunnyPath);
    return;
  }
  const sss::Mesh bunny = sss::load_mesh(kBunnyPath);
  CHECK(bunny.positions.size() == 35947);
  CHECK(bunny.triangles.size() == 69451);
  REQUIRE(bunny.normals.size() == bunny.positions.size());
  std::size_t bad = 0;
  for (const glm::vec3& n : bunny.normals) {
    const float length = glm::length(n);
    if (length != 0.0f && std::abs(length - 1.0f) > 1e-5f) ++bad;
  }
  CHECK(bad == 0);
  REQUIRE_NOTHROW(sss::validate_mesh(bunny, kBunnyPath));
}
