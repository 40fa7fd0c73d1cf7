// The one vector format of the project (docs/pipeline_schema.md, "Vector sets"): a folder with
// manifest.json, naming each stream's file, record count and fields (name, width, frac, signed),
// and one DIR/<stream>.hex per stream, a record a line, each field a hexadecimal two's-complement
// word masked to its width, in the manifest's field order. The C-simulation writes every unit's
// test vectors and a frame's streams so; the flow (scripts/flow/vectors.py), the co-simulation
// benches and `render --mode rtl` read them so. The manifest is written last: a folder with a
// manifest is complete. Header-only C++17, for the Verilator benches.
#pragma once

#include "host/support/files.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sss {

struct VectorField {
  std::string name;
  int width = 1;
  int frac = 0;
  bool is_signed = false;
};

struct VectorStream {
  std::vector<VectorField> fields;
  std::vector<std::vector<uint64_t>> rows;
  std::vector<int> widths() const {
    std::vector<int> w;
    for (const VectorField& f : fields) w.push_back(f.width);
    return w;
  }
};

class VectorSetWriter {
 public:
  explicit VectorSetWriter(std::string dir) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_);
    std::filesystem::remove(dir_ + "/manifest.json");
    manifest_ = {{"format", "sss-vectors"}, {"version", 1}, {"streams", nlohmann::json::object()}};
  }
  // One stream; every row has a word per field, within the field's width.
  void write_stream(const std::string& name, const VectorStream& stream) {
    nlohmann::json columns = nlohmann::json::array();
    for (const VectorField& f : stream.fields)
      columns.push_back({{"name", f.name}, {"width", f.width}, {"frac", f.frac}, {"signed", f.is_signed}});
    std::ofstream out(dir_ + "/" + name + ".hex");
    for (const auto& row : stream.rows) {
      if (row.size() != stream.fields.size())
        throw std::logic_error("vector set " + dir_ + ": a row of " + name + " has " + std::to_string(row.size()) + " words for " +
                               std::to_string(stream.fields.size()) + " fields");
      for (std::size_t f = 0; f < row.size(); ++f) {
        char word[20];
        std::snprintf(word, sizeof word, "%llx", static_cast<unsigned long long>(row[f]));
        out << (f ? " " : "") << word;
      }
      out << '\n';
    }
    if (!out) throw std::runtime_error(dir_ + "/" + name + ".hex: cannot write");
    manifest_["streams"][name] = {{"file", name + ".hex"}, {"records", stream.rows.size()}, {"fields", columns}};
  }
  void note(const std::string& key, const nlohmann::json& value) { manifest_["notes"][key] = value; }
  void finish() { write_text_file(dir_ + "/manifest.json", manifest_.dump(2) + "\n"); }

 private:
  std::string dir_;
  nlohmann::json manifest_;
};

// A vector set as written by VectorSetWriter; throws std::runtime_error naming the file and the
// problem when it is not one.
struct VectorSet {
  std::string dir;
  nlohmann::json manifest;

  static VectorSet read(const std::string& dir) {
    if (!std::ifstream(dir + "/manifest.json")) throw std::runtime_error(dir + "/manifest.json: cannot open (not a complete vector set)");
    VectorSet set{dir, nlohmann::json::parse(read_text_file(dir + "/manifest.json", kMaxManifestBytes, "vector set manifest"),
                                             nullptr, false)};
    if (!set.manifest.is_object() || set.manifest.value("format", "") != "sss-vectors" || !set.manifest.contains("streams") ||
        !set.manifest["streams"].is_object())
      throw std::runtime_error(dir + "/manifest.json: not an sss-vectors manifest");
    return set;
  }
  // A whole number of the manifest within [lo, hi]: get<int>() of a number such as 3e108 would be
  // undefined behaviour (fuzz_vector_manifest found it).
  static long long whole_number(const nlohmann::json& value, const std::string& where, const char* key, long long lo, long long hi) {
    const bool whole = value.is_number_integer();
    const bool in_range = whole && (value.is_number_unsigned() ? value.get<unsigned long long>() <= static_cast<unsigned long long>(hi)
                                                               : value.get<long long>() >= lo && value.get<long long>() <= hi);
    if (!in_range)
      throw std::runtime_error(where + ": '" + key + "' is " + value.dump() + ", not a whole number from " + std::to_string(lo) +
                               " to " + std::to_string(hi));
    return value.get<long long>();
  }
  bool has(const std::string& name) const { return manifest.at("streams").contains(name); }
  // The stream `name`, every field format and every word checked: a manifest is read as
  // untrusted input (const access to a missing JSON key is undefined behaviour, so only at()).
  VectorStream stream(const std::string& name) const {
    if (!has(name)) throw std::runtime_error(dir + "/manifest.json: no stream '" + name + "'");
    const std::string where = dir + "/manifest.json: stream '" + name + "'";
    VectorStream stream;
    std::string file;
    std::size_t records = 0;
    try {
      const nlohmann::json& s = manifest.at("streams").at(name);
      for (const auto& f : s.at("fields"))
        stream.fields.push_back({f.at("name").get<std::string>(), static_cast<int>(whole_number(f.at("width"), where, "width", 1, 64)),
                                 static_cast<int>(whole_number(f.at("frac"), where, "frac", -4096, 4096)), f.at("signed").get<bool>()});
      file = s.at("file").get<std::string>();
      records = static_cast<std::size_t>(whole_number(s.at("records"), where, "records", 0, 1LL << 40));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    if (file.empty() || file.find('/') != std::string::npos || file == "." || file == "..")
      throw std::runtime_error(where + ": file '" + file + "' is not a file name in the vector set's folder");
    const std::string path = dir + "/" + file;
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    std::string line;
    for (std::size_t r = 0; r < records; ++r) {
      if (!std::getline(in, line)) throw std::runtime_error(path + ": " + std::to_string(r) + " records, the manifest says " + std::to_string(records));
      std::istringstream words(line);
      std::vector<uint64_t> row;
      for (std::string w; words >> w;) {
        const std::size_t f = row.size();
        const bool hex = w.size() <= 16 && w.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos;
        const uint64_t value = hex ? std::stoull(w, nullptr, 16) : 0;
        if (!hex || (f < stream.fields.size() && stream.fields[f].width < 64 && value >> stream.fields[f].width))
          throw std::runtime_error(path + ": record " + std::to_string(r + 1) + ": word '" + w.substr(0, 20) +
                                   "' is not a hexadecimal word of the field's width");
        row.push_back(value);
      }
      if (row.size() != stream.fields.size())
        throw std::runtime_error(path + ": record " + std::to_string(r + 1) + " has " + std::to_string(row.size()) + " words for " +
                                 std::to_string(stream.fields.size()) + " fields");
      stream.rows.push_back(std::move(row));
    }
    return stream;
  }
};

}  // namespace sss
