// Mesh loading (PLY ascii / binary, OBJ) and per-vertex geometry.
//
// Files are read into memory in one go and parsed from the buffer with std::from_chars: the
// loaders sit on the start-up path of every render, and per-token iostream extraction is many
// times slower on large scans.
//
// OBJ normals: a `vn` normal is used only when every vertex is referenced with normals that
// agree (same index or same value) at all of its face corners; files with per-face or
// per-corner normals (a cube with shared corners, say) get computed area-weighted normals,
// because the mesh keeps one normal per position.
#include "host/scene/mesh.h"
#include "host/support/files.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string_view>
#include <utility>

namespace sss {
namespace {

// ---------------------------------------------------------------------------------------------
// Error reporting

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw MeshError(path + ": " + problem);
}

[[noreturn]] void fail_at_line(const std::string& path, std::size_t line, const std::string& problem) {
  fail(path, "line " + std::to_string(line) + ": " + problem);
}

// Quotes a token for a message. Unprintable bytes become '?' and long tokens are cut, because a
// binary file mistaken for a text one would otherwise put garbage into the message.
std::string quoted_token(std::string_view token) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "'";
  for (char c : token.substr(0, kMaxShown)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (token.size() > kMaxShown) out += "...";
  return out + "'";
}

// Whole numbers print without a fraction, so an index read as a double still reads "99".
std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

std::string index_out_of_range(const std::string& item, const std::string& index, std::size_t vertex_count) {
  return item + " has vertex index " + index + " but there are only " +
         std::to_string(vertex_count) + " vertices";
}

// ---------------------------------------------------------------------------------------------
// Reading files and text

std::string read_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) fail(path, "file not found");
  if (!std::filesystem::is_regular_file(path, error)) fail(path, "not a regular file");
  try {
    return read_text_file(path, kMaxMeshFileBytes, "mesh file");  // the size limit before any allocation
  } catch (const InputError& e) {
    throw MeshError(e.what());
  }
}

// Walks a buffer line by line ("\n" or "\r\n"), counting lines for error messages.
class LineReader {
 public:
  LineReader(std::string_view text, std::size_t offset, std::size_t first_line)
      : text_(text), offset_(offset), line_number_(first_line - 1) {}

  bool next(std::string_view& line) {
    if (offset_ >= text_.size()) return false;
    const std::size_t newline = text_.find('\n', offset_);
    const std::size_t end = newline == std::string_view::npos ? text_.size() : newline;
    line = text_.substr(offset_, end - offset_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    offset_ = newline == std::string_view::npos ? text_.size() : newline + 1;
    ++line_number_;
    return true;
  }

  // Number of the line last returned by next().
  std::size_t line_number() const { return line_number_; }
  // Byte offset just past the line last returned by next().
  std::size_t offset() const { return offset_; }

 private:
  std::string_view text_;
  std::size_t offset_;
  std::size_t line_number_;
};

// Splits a line at white space.
class Tokens {
 public:
  Tokens() = default;
  explicit Tokens(std::string_view line) : rest_(line) {}

  bool next(std::string_view& token) {
    const std::size_t start = rest_.find_first_not_of(kBlanks);
    if (start == std::string_view::npos) {
      rest_ = {};
      return false;
    }
    const std::size_t end = std::min(rest_.find_first_of(kBlanks, start), rest_.size());
    token = rest_.substr(start, end - start);
    rest_.remove_prefix(end);
    return true;
  }

  bool at_end() const { return rest_.find_first_not_of(kBlanks) == std::string_view::npos; }

 private:
  static constexpr const char* kBlanks = " \t\r\f\v";
  std::string_view rest_;
};

// The whole token must be a number; from_chars also accepts "nan" and "inf", which callers
// that need finite values reject with a message of their own.
std::optional<double> parse_double(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);  // from_chars refuses '+'
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (end != token.data() + token.size()) return std::nullopt;
  // from_chars reports 1e999 and 1e-999 alike as out of range; strtod gives them their IEEE
  // values (infinity, zero or a subnormal), so overflow is caught as non-finite and underflow passes.
  if (error == std::errc::result_out_of_range) return std::strtod(std::string(token).c_str(), nullptr);
  if (error != std::errc()) return std::nullopt;
  return value;
}

template <class Integer>
std::optional<Integer> parse_integer(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  Integer value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

bool is_finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// The unit vector along v, or nothing when v has no usable direction (zero, tiny or non-finite).
std::optional<glm::vec3> unit_vector(const glm::vec3& v) {
  const double length = glm::length(glm::dvec3(v));
  if (!std::isfinite(length) || length <= std::numeric_limits<float>::min()) return std::nullopt;
  return glm::vec3(glm::dvec3(v) / length);
}

// Splits a polygon into the triangles (c0, c[i], c[i+1]); exact for convex polygons, which is
// what PLY and OBJ exporters write.
void append_fan(const std::vector<std::uint32_t>& corners, std::vector<glm::uvec3>& triangles) {
  for (std::size_t i = 1; i + 1 < corners.size(); ++i)
    triangles.emplace_back(corners[0], corners[i], corners[i + 1]);
}

// ---------------------------------------------------------------------------------------------
// PLY header

enum class PlyType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };
enum class PlyFormat : std::uint8_t { Ascii, BinaryLittleEndian, BinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;           // of the value, or of each list entry
  std::optional<PlyType> list_length_type;   // set for list properties
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;      // first byte after end_header's line
  std::size_t data_first_line = 0;  // line number of the first data line (ascii)
};

std::optional<PlyType> ply_type_named(std::string_view name) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [type_name, type] : kNames)
    if (type_name == name) return type;
  return std::nullopt;
}

std::size_t ply_type_size(PlyType type) {
  switch (type) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

bool is_integer_type(PlyType type) { return type != PlyType::Float32 && type != PlyType::Float64; }

// A header line names what it lacks, so a hand-written header is easy to fix.
std::string_view require_token(Tokens& tokens, const std::string& path, std::size_t line, const char* missing) {
  std::string_view token;
  if (!tokens.next(token)) fail_at_line(path, line, missing);
  return token;
}

PlyType require_type(Tokens& tokens, const std::string& path, std::size_t line) {
  const std::string_view name = require_token(tokens, path, line, "property line lacks a type");
  const auto type = ply_type_named(name);
  if (!type) fail_at_line(path, line, "unknown PLY property type " + quoted_token(name));
  return *type;
}

PlyFormat parse_format_line(Tokens& tokens, const std::string& path, std::size_t line) {
  const std::string_view name = require_token(tokens, path, line, "format line lacks the format name");
  const std::string_view version = require_token(tokens, path, line, "format line lacks the version");
  if (parse_double(version) != 1.0) fail_at_line(path, line, "unsupported PLY version " + quoted_token(version));
  if (name == "ascii") return PlyFormat::Ascii;
  if (name == "binary_little_endian") return PlyFormat::BinaryLittleEndian;
  if (name == "binary_big_endian") return PlyFormat::BinaryBigEndian;
  fail_at_line(path, line, "unsupported PLY format " + quoted_token(name));
}

PlyElement parse_element_line(Tokens& tokens, const std::string& path, std::size_t line) {
  PlyElement element;
  element.name = require_token(tokens, path, line, "element line lacks a name");
  const std::string_view count = require_token(tokens, path, line, "element line lacks a count");
  const auto value = parse_integer<std::size_t>(count);
  if (!value) fail_at_line(path, line, "element count " + quoted_token(count) + " is not a non-negative integer");
  element.count = *value;
  return element;
}

PlyProperty parse_property_line(Tokens& tokens, const std::string& path, std::size_t line) {
  PlyProperty property;
  Tokens peek = tokens;
  std::string_view first;
  if (peek.next(first) && first == "list") {
    tokens = peek;
    property.list_length_type = require_type(tokens, path, line);
    if (!is_integer_type(*property.list_length_type))
      fail_at_line(path, line, "list length type must be an integer type");
  }
  property.type = require_type(tokens, path, line);
  property.name = require_token(tokens, path, line, "property line lacks a name");
  return property;
}

PlyHeader parse_ply_header(const std::string& path, std::string_view text) {
  LineReader lines(text, 0, 1);
  std::string_view line;
  std::string_view magic;
  Tokens first_line;
  if (lines.next(line)) first_line = Tokens(line);
  if (!first_line.next(magic) || magic != "ply" || !first_line.at_end())
    fail(path, "not a PLY file (missing 'ply' magic on the first line)");

  PlyHeader header;
  bool has_format = false;
  while (lines.next(line)) {
    const std::size_t number = lines.line_number();
    Tokens tokens(line);
    std::string_view keyword;
    if (!tokens.next(keyword) || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "end_header") {
      if (!has_format) fail_at_line(path, number, "PLY header has no format line");
      header.data_offset = lines.offset();
      header.data_first_line = number + 1;
      return header;
    }
    if (keyword == "format") {
      header.format = parse_format_line(tokens, path, number);
      has_format = true;
    } else if (keyword == "element") {
      header.elements.push_back(parse_element_line(tokens, path, number));
    } else if (keyword == "property") {
      if (header.elements.empty()) fail_at_line(path, number, "property line before any element line");
      header.elements.back().properties.push_back(parse_property_line(tokens, path, number));
    } else {
      fail_at_line(path, number, "unknown PLY header keyword " + quoted_token(keyword));
    }
  }
  fail(path, "PLY header is not terminated by end_header");
}

// ---------------------------------------------------------------------------------------------
// PLY data: the two encodings behind one interface, so element parsing is written once.

std::string truncated(const PlyElement& element, std::size_t complete) {
  return "truncated: the data ends after " + std::to_string(complete) + " of " +
         std::to_string(element.count) + " " + element.name + " elements";
}

// Ascii: one element per line, values separated by white space; blank lines are skipped.
class PlyAsciiValues {
 public:
  PlyAsciiValues(const std::string& path, const PlyHeader& header, std::string_view text)
      : path_(path), lines_(text, header.data_offset, header.data_first_line) {}

  void begin_instance(const PlyElement& element, std::size_t index) {
    element_ = &element;
    index_ = index;
    std::string_view line;
    do {
      if (!lines_.next(line)) sss::fail(path_, truncated(element, index));
      tokens_ = Tokens(line);
    } while (tokens_.at_end());
  }

  double read(PlyType) {  // every ascii number parses as a double, whatever its declared type
    std::string_view token;
    if (!tokens_.next(token)) fail(instance() + " has fewer values than the header declares");
    const auto value = parse_double(token);
    if (!value) fail(instance() + " has a non-numeric value " + quoted_token(token));
    return *value;
  }

  void end_instance() {
    if (!tokens_.at_end()) fail(instance() + " has more values than the header declares");
  }

  [[noreturn]] void fail(const std::string& problem) const { fail_at_line(path_, lines_.line_number(), problem); }

 private:
  std::string instance() const { return element_->name + " " + std::to_string(index_); }

  const std::string& path_;
  LineReader lines_;
  Tokens tokens_;
  const PlyElement* element_ = nullptr;
  std::size_t index_ = 0;
};

template <class T>
T load_scalar(const char* bytes, bool swap_bytes) {
  std::array<char, sizeof(T)> buffer;
  std::memcpy(buffer.data(), bytes, sizeof(T));
  if (swap_bytes) std::reverse(buffer.begin(), buffer.end());
  return std::bit_cast<T>(buffer);
}

double decode_scalar(PlyType type, const char* bytes, bool swap_bytes) {
  switch (type) {
    case PlyType::Int8: return load_scalar<std::int8_t>(bytes, swap_bytes);
    case PlyType::UInt8: return load_scalar<std::uint8_t>(bytes, swap_bytes);
    case PlyType::Int16: return load_scalar<std::int16_t>(bytes, swap_bytes);
    case PlyType::UInt16: return load_scalar<std::uint16_t>(bytes, swap_bytes);
    case PlyType::Int32: return load_scalar<std::int32_t>(bytes, swap_bytes);
    case PlyType::UInt32: return load_scalar<std::uint32_t>(bytes, swap_bytes);
    case PlyType::Float32: return load_scalar<float>(bytes, swap_bytes);
    case PlyType::Float64: return load_scalar<double>(bytes, swap_bytes);
  }
  return 0.0;
}

// Binary: values packed back to back in the file's byte order.
class PlyBinaryValues {
 public:
  PlyBinaryValues(const std::string& path, const PlyHeader& header, std::string_view bytes)
      : path_(path),
        data_(bytes.substr(header.data_offset)),
        swap_bytes_((header.format == PlyFormat::BinaryLittleEndian) != (std::endian::native == std::endian::little)) {}

  void begin_instance(const PlyElement& element, std::size_t index) {
    element_ = &element;
    index_ = index;
  }

  double read(PlyType type) {
    const std::size_t size = ply_type_size(type);
    if (data_.size() - offset_ < size) fail(truncated(*element_, index_));
    const double value = decode_scalar(type, data_.data() + offset_, swap_bytes_);
    offset_ += size;
    return value;
  }

  void end_instance() {}

  [[noreturn]] void fail(const std::string& problem) const { sss::fail(path_, problem); }

 private:
  const std::string& path_;
  std::string_view data_;
  bool swap_bytes_;
  std::size_t offset_ = 0;
  const PlyElement* element_ = nullptr;
  std::size_t index_ = 0;
};

// Where the loader finds positions and normals among the vertex properties.
struct VertexLayout {
  std::array<std::size_t, 3> position;
  std::optional<std::array<std::size_t, 3>> normal;
};

std::optional<std::size_t> find_scalar_property(const PlyElement& element, std::string_view name) {
  for (std::size_t i = 0; i < element.properties.size(); ++i)
    if (element.properties[i].name == name && !element.properties[i].list_length_type) return i;
  return std::nullopt;
}

VertexLayout vertex_layout(const std::string& path, const PlyElement& vertices) {
  VertexLayout layout{};
  const char* axes[] = {"x", "y", "z"};
  for (int axis = 0; axis < 3; ++axis) {
    const auto property = find_scalar_property(vertices, axes[axis]);
    if (!property) fail(path, "vertex element has no '" + std::string(axes[axis]) + "' property");
    layout.position[axis] = *property;
  }
  const auto nx = find_scalar_property(vertices, "nx");
  const auto ny = find_scalar_property(vertices, "ny");
  const auto nz = find_scalar_property(vertices, "nz");
  if (nx && ny && nz) layout.normal = std::array{*nx, *ny, *nz};
  return layout;
}

std::size_t face_index_property(const std::string& path, const PlyElement& faces) {
  for (std::size_t i = 0; i < faces.properties.size(); ++i) {
    const PlyProperty& property = faces.properties[i];
    if (property.list_length_type && (property.name == "vertex_indices" || property.name == "vertex_index"))
      return i;
  }
  fail(path, "face element has no 'vertex_indices' list property");
}

const PlyElement* find_unique_element(const std::string& path, const PlyHeader& header, std::string_view name) {
  const PlyElement* found = nullptr;
  for (const PlyElement& element : header.elements) {
    if (element.name != name) continue;
    if (found) fail(path, "PLY header declares more than one '" + std::string(name) + "' element");
    found = &element;
  }
  return found;
}

// The values of one element instance: scalars by property position (lists leave theirs unset),
// and the entries of one chosen list property; other lists are read past and dropped.
struct InstanceValues {
  std::vector<double> scalars;
  std::vector<double> list;
};

template <class Values>
void read_instance(Values& values, const PlyElement& element, std::size_t index,
                   std::optional<std::size_t> kept_list, InstanceValues& out) {
  out.scalars.resize(element.properties.size());
  values.begin_instance(element, index);
  for (std::size_t p = 0; p < element.properties.size(); ++p) {
    const PlyProperty& property = element.properties[p];
    if (!property.list_length_type) {
      out.scalars[p] = values.read(property.type);
      continue;
    }
    const double length = values.read(*property.list_length_type);
    // Ascii files can spell any number here; binary ones hold at most a uint32.
    if (!(length >= 0) || length != std::floor(length) || length > std::numeric_limits<std::uint32_t>::max())
      values.fail(element.name + " " + std::to_string(index) + " has invalid list length " + format_number(length));
    const bool keep = kept_list == p;
    if (keep) out.list.clear();
    for (std::size_t i = 0; i < static_cast<std::size_t>(length); ++i) {
      const double entry = values.read(property.type);
      if (keep) out.list.push_back(entry);
    }
  }
  values.end_instance();
}

template <class Values>
void read_vertices(Values& values, const PlyElement& element, const VertexLayout& layout, std::size_t reserve,
                   Mesh& mesh) {
  mesh.positions.reserve(reserve);
  if (layout.normal) mesh.normals.reserve(reserve);
  InstanceValues instance;
  for (std::size_t i = 0; i < element.count; ++i) {
    read_instance(values, element, i, std::nullopt, instance);
    const auto& s = instance.scalars;
    const glm::vec3 position(s[layout.position[0]], s[layout.position[1]], s[layout.position[2]]);
    if (!is_finite(position)) values.fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
    mesh.positions.push_back(position);
    if (layout.normal) {
      const auto& n = *layout.normal;
      mesh.normals.emplace_back(s[n[0]], s[n[1]], s[n[2]]);
    }
  }
}

template <class Values>
void read_faces(Values& values, const PlyElement& element, std::size_t index_property, std::size_t vertex_count,
                std::size_t reserve, Mesh& mesh) {
  mesh.triangles.reserve(reserve);
  InstanceValues instance;
  std::vector<std::uint32_t> corners;
  for (std::size_t i = 0; i < element.count; ++i) {
    read_instance(values, element, i, index_property, instance);
    const std::string face = "face " + std::to_string(i);
    if (instance.list.size() < 3)
      values.fail(face + " has only " + std::to_string(instance.list.size()) + " vertices");
    corners.clear();
    for (const double index : instance.list) {
      if (index != std::floor(index) || index < 0)
        values.fail(face + " has invalid vertex index " + format_number(index));
      if (index >= static_cast<double>(vertex_count))
        values.fail(index_out_of_range(face, format_number(index), vertex_count));
      corners.push_back(static_cast<std::uint32_t>(index));
    }
    append_fan(corners, mesh.triangles);
  }
}

template <class Values>
void skip_element(Values& values, const PlyElement& element) {
  InstanceValues instance;
  for (std::size_t i = 0; i < element.count; ++i) read_instance(values, element, i, std::nullopt, instance);
}

template <class Values>
Mesh read_ply_data(const std::string& path, const PlyHeader& header, std::size_t data_bytes, Values& values) {
  const PlyElement* vertices = find_unique_element(path, header, "vertex");
  if (!vertices) fail(path, "PLY header declares no vertex element");
  if (vertices->count > std::numeric_limits<std::uint32_t>::max())
    fail(path, "vertex count " + std::to_string(vertices->count) + " exceeds 32-bit indices");
  const VertexLayout layout = vertex_layout(path, *vertices);
  const PlyElement* faces = find_unique_element(path, header, "face");
  const std::size_t face_indices = faces ? face_index_property(path, *faces) : 0;

  Mesh mesh;
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty()) continue;  // holds no data in either encoding
    // Every instance takes at least one byte, so a lying header cannot make us reserve more.
    const std::size_t reserve = std::min(element.count, data_bytes);
    if (&element == vertices)
      read_vertices(values, element, layout, reserve, mesh);
    else if (&element == faces)
      read_faces(values, element, face_indices, vertices->count, reserve, mesh);
    else
      skip_element(values, element);
  }
  return mesh;
}

Mesh parse_ply(const std::string& path, std::string_view bytes) {
  const PlyHeader header = parse_ply_header(path, bytes);
  const std::size_t data_bytes = bytes.size() - header.data_offset;
  if (header.format == PlyFormat::Ascii) {
    PlyAsciiValues values(path, header, bytes);
    return read_ply_data(path, header, data_bytes, values);
  }
  PlyBinaryValues values(path, header, bytes);
  return read_ply_data(path, header, data_bytes, values);
}

// ---------------------------------------------------------------------------------------------
// OBJ

// Largest 1-based reference seen and its line. Positive OBJ indices may point at records defined
// further down, so they are checked once the whole file has been read.
struct FurthestReference {
  std::size_t index = 0;
  std::size_t line = 0;

  void note(std::size_t one_based, std::size_t at_line) {
    if (one_based > index) *this = {one_based, at_line};
  }
};

struct ObjContents {
  Mesh mesh;
  std::vector<glm::vec3> file_normals;                                // the vn records
  std::vector<std::pair<std::uint32_t, std::size_t>> corner_normals;  // (vertex, vn) per face corner
  bool some_corner_lacks_normal = false;
  FurthestReference furthest_vertex;
  FurthestReference furthest_normal;
};

glm::vec3 parse_obj_vector(Tokens& tokens, const std::string& path, std::size_t line, const char* record) {
  glm::vec3 v;
  for (int axis = 0; axis < 3; ++axis) {
    std::string_view token;
    if (!tokens.next(token)) fail_at_line(path, line, std::string(record) + " needs three coordinates");
    const auto value = parse_double(token);
    if (!value) fail_at_line(path, line, "non-numeric coordinate " + quoted_token(token));
    v[axis] = static_cast<float>(*value);
  }
  return v;  // further values (w, vertex colours) are not used
}

// Turns a 1-based or negative (counted back from the latest record) OBJ index into a 0-based one.
std::size_t resolve_obj_index(std::string_view token, std::size_t defined_so_far, const char* kind,
                              const std::string& path, std::size_t line, FurthestReference& furthest) {
  const auto raw = parse_integer<long long>(token);
  if (!raw) fail_at_line(path, line, std::string("non-numeric ") + kind + " index " + quoted_token(token));
  if (*raw == 0) fail_at_line(path, line, std::string(kind) + " index 0 is invalid (OBJ indices start at 1)");
  if (*raw > 0) {
    furthest.note(static_cast<std::size_t>(*raw), line);
    return static_cast<std::size_t>(*raw - 1);
  }
  const auto back = static_cast<std::size_t>(-(*raw + 1)) + 1;  // -raw without overflow at LLONG_MIN
  if (back > defined_so_far)
    fail_at_line(path, line, "relative " + std::string(kind) + " index " + std::string(token) +
                                 " reaches before the first one (" + std::to_string(defined_so_far) +
                                 " defined so far)");
  return defined_so_far - back;
}

// One face corner: "v", "v/t", "v//n" or "v/t/n". Texture indices are not used.
void parse_obj_corner(std::string_view corner, std::size_t line, const std::string& path, ObjContents& obj,
                      std::vector<std::uint32_t>& corners) {
  std::array<std::string_view, 3> parts;
  std::size_t count = 0;
  for (std::size_t start = 0;; ++count) {
    if (count == parts.size()) fail_at_line(path, line, "malformed face corner " + quoted_token(corner));
    const std::size_t slash = corner.find('/', start);
    parts[count] = corner.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  if (count >= 1 && !parts[1].empty() && !parse_integer<long long>(parts[1]))
    fail_at_line(path, line, "non-numeric texture index " + quoted_token(parts[1]));
  const std::size_t vertex =
      resolve_obj_index(parts[0], obj.mesh.positions.size(), "vertex", path, line, obj.furthest_vertex);
  corners.push_back(static_cast<std::uint32_t>(vertex));
  if (count == 2 && !parts[2].empty()) {
    const std::size_t normal =
        resolve_obj_index(parts[2], obj.file_normals.size(), "normal", path, line, obj.furthest_normal);
    obj.corner_normals.emplace_back(static_cast<std::uint32_t>(vertex), normal);
  } else {
    obj.some_corner_lacks_normal = true;
  }
}

void parse_obj_face(Tokens& tokens, std::size_t line, const std::string& path, ObjContents& obj,
                    std::vector<std::uint32_t>& corners) {
  corners.clear();
  std::string_view corner;
  while (tokens.next(corner)) parse_obj_corner(corner, line, path, obj, corners);
  if (corners.size() < 3)
    fail_at_line(path, line, "face has only " + std::to_string(corners.size()) + " vertices");
  append_fan(corners, obj.mesh.triangles);
}

void check_forward_references(const std::string& path, const ObjContents& obj) {
  const std::size_t vertex_count = obj.mesh.positions.size();
  if (obj.furthest_vertex.index > vertex_count)
    fail_at_line(path, obj.furthest_vertex.line,
                 index_out_of_range("face", std::to_string(obj.furthest_vertex.index), vertex_count) +
                     " (OBJ indices start at 1)");
  if (obj.furthest_normal.index > obj.file_normals.size())
    fail_at_line(path, obj.furthest_normal.line,
                 "face has normal index " + std::to_string(obj.furthest_normal.index) + " but there are only " +
                     std::to_string(obj.file_normals.size()) + " normals");
}

// One normal per vertex when the file gives every vertex a single, consistent normal;
// otherwise empty, and load_mesh computes normals instead.
std::vector<glm::vec3> per_vertex_obj_normals(const ObjContents& obj) {
  const std::size_t vertex_count = obj.mesh.positions.size();
  if (obj.some_corner_lacks_normal) return {};
  constexpr std::size_t kUnset = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> normal_of_vertex(vertex_count, kUnset);
  for (const auto& [vertex, normal] : obj.corner_normals) {
    std::size_t& chosen = normal_of_vertex[vertex];
    if (chosen == kUnset)
      chosen = normal;
    else if (obj.file_normals[chosen] != obj.file_normals[normal])
      return {};
  }
  std::vector<glm::vec3> normals(vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    if (normal_of_vertex[v] == kUnset) return {};  // a vertex on no face has no normal
    normals[v] = obj.file_normals[normal_of_vertex[v]];
  }
  return normals;
}

Mesh parse_obj(const std::string& path, std::string_view text) {
  ObjContents obj;
  std::vector<std::uint32_t> corners;
  LineReader lines(text, 0, 1);
  std::string_view line;
  while (lines.next(line)) {
    const std::size_t number = lines.line_number();
    Tokens tokens(line.substr(0, line.find('#')));
    std::string_view keyword;
    if (!tokens.next(keyword)) continue;
    if (keyword == "v") {
      const glm::vec3 position = parse_obj_vector(tokens, path, number, "vertex");
      if (!is_finite(position)) fail_at_line(path, number, "vertex has a non-finite coordinate");
      obj.mesh.positions.push_back(position);
    } else if (keyword == "vn") {
      obj.file_normals.push_back(parse_obj_vector(tokens, path, number, "normal"));
    } else if (keyword == "f") {
      parse_obj_face(tokens, number, path, obj, corners);
    }
    // Everything else (vt, g, o, s, usemtl, mtllib, ...) carries nothing the renderer uses.
  }
  check_forward_references(path, obj);
  obj.mesh.normals = per_vertex_obj_normals(obj);
  return std::move(obj.mesh);
}

// ---------------------------------------------------------------------------------------------
// Assembling the mesh

enum class MeshFormat : std::uint8_t { Ply, Obj };

MeshFormat format_from_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".ply") return MeshFormat::Ply;
  if (extension == ".obj") return MeshFormat::Obj;
  if (extension.empty()) fail(path, "no file extension (expected .ply or .obj)");
  fail(path, "unknown mesh file extension " + quoted_token(extension) + " (expected .ply or .obj)");
}

// File normals are trusted only if every vertex has a usable one: a single missing, zero or
// non-finite normal says the file's normals are unreliable, so all of them are recomputed.
void settle_normals(Mesh& mesh) {
  bool usable = mesh.normals.size() == mesh.positions.size();
  for (std::size_t v = 0; usable && v < mesh.normals.size(); ++v) {
    const auto unit = unit_vector(mesh.normals[v]);
    usable = unit.has_value();
    if (usable) mesh.normals[v] = *unit;
  }
  if (!usable) mesh.normals = area_weighted_normals(mesh);
}

// Twice the area times the unit normal of triangle t, in double so that large meshes with tiny
// triangles keep their precision.
glm::dvec3 doubled_area_normal(const Mesh& mesh, const glm::uvec3& t) {
  const glm::dvec3 a(mesh.positions[t[0]]);
  const glm::dvec3 b(mesh.positions[t[1]]);
  const glm::dvec3 c(mesh.positions[t[2]]);
  return glm::cross(b - a, c - a);
}

// The normal matrix inverse-transpose(M) as sign(det M) times the cofactor matrix, whose columns
// are cross products of M's columns: unlike an explicit inverse it stays finite for a singular M.
glm::mat3 normal_matrix(const glm::mat3& m) {
  const float sign = glm::determinant(m) < 0.0f ? -1.0f : 1.0f;
  return sign * glm::mat3(glm::cross(m[1], m[2]), glm::cross(m[2], m[0]), glm::cross(m[0], m[1]));
}

}  // namespace

Mesh load_mesh(const std::string& path) {
  const MeshFormat format = format_from_extension(path);
  const std::string bytes = read_file(path);
  Mesh mesh = format == MeshFormat::Ply ? parse_ply(path, bytes) : parse_obj(path, bytes);
  if (mesh.triangles.empty()) fail(path, "the mesh has no triangles");
  settle_normals(mesh);
  return mesh;
}

void validate_mesh(const Mesh& mesh, const std::string& what) {
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (!is_finite(mesh.positions[v]))
      throw MeshError(what + ": vertex " + std::to_string(v) + " has a non-finite coordinate");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int corner = 0; corner < 3; ++corner)
      if (mesh.triangles[t][corner] >= mesh.positions.size())
        throw MeshError(what + ": " +
                        index_out_of_range("triangle " + std::to_string(t),
                                           std::to_string(mesh.triangles[t][corner]), mesh.positions.size()));
}

std::vector<glm::vec3> area_weighted_normals(const Mesh& mesh) {
  // Incident faces that cancel (a vertex on a fin, or on both sides of a sheet) leave a sum
  // that is rounding noise compared with the contributions; its direction means nothing.
  constexpr double kCancellation = 1e-6;
  std::vector<glm::dvec3> sum(mesh.positions.size(), glm::dvec3(0.0));
  std::vector<double> contributions(mesh.positions.size(), 0.0);
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 n = doubled_area_normal(mesh, t);
    const double magnitude = glm::length(n);
    for (int corner = 0; corner < 3; ++corner) {
      sum[t[corner]] += n;
      contributions[t[corner]] += magnitude;
    }
  }
  std::vector<glm::vec3> normals(mesh.positions.size(), glm::vec3(0.0f));
  for (std::size_t v = 0; v < normals.size(); ++v) {
    const double length = glm::length(sum[v]);
    if (length > kCancellation * contributions[v]) normals[v] = glm::vec3(sum[v] / length);
  }
  return normals;
}

std::vector<double> vertex_areas(const Mesh& mesh) {
  std::vector<double> areas(mesh.positions.size(), 0.0);
  for (const glm::uvec3& t : mesh.triangles) {
    const double third = glm::length(doubled_area_normal(mesh, t)) / 6.0;
    for (int corner = 0; corner < 3; ++corner) areas[t[corner]] += third;
  }
  return areas;
}

double surface_area(const Mesh& mesh) {
  double twice_area = 0.0;
  for (const glm::uvec3& t : mesh.triangles) twice_area += glm::length(doubled_area_normal(mesh, t));
  return 0.5 * twice_area;
}

BoundingBox bounding_box(const std::vector<glm::vec3>& points) {
  BoundingBox box;
  for (glm::vec3 p : points) box.lo = glm::min(box.lo, p), box.hi = glm::max(box.hi, p);
  return box;
}

void transform_mesh(Mesh& mesh, const glm::mat4& transform) {
  for (glm::vec3& p : mesh.positions) p = glm::vec3(transform * glm::vec4(p, 1.0f));
  const glm::mat3 linear(transform);
  const glm::mat3 to_normal = normal_matrix(linear);
  for (glm::vec3& n : mesh.normals) n = unit_vector(to_normal * n).value_or(glm::vec3(0.0f));
  // A mirroring transform turns counter-clockwise triangles clockwise; swapping two corners
  // keeps them counter-clockwise seen from outside, as Mesh promises.
  if (glm::determinant(linear) < 0.0f)
    for (glm::uvec3& t : mesh.triangles) std::swap(t[1], t[2]);
}

glm::dvec3 smooth_surface_point(const std::array<glm::dvec3, 3>& vertices, const std::array<glm::dvec3, 3>& normals,
                                glm::dvec3 b) {
  const glm::dvec3 x = b.x * vertices[0] + b.y * vertices[1] + b.z * vertices[2];
  glm::dvec3 lifted(0.0);
  for (int k = 0; k < 3; ++k) {
    const double below = std::min(glm::dot(x - vertices[k], normals[k]), 0.0);
    lifted += b[k] * (x - below * normals[k]);
  }
  return lifted;
}

}  // namespace sss
