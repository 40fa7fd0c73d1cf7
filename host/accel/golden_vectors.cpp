#include "host/accel/golden_vectors.h"

#include "host/support/files.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace sss {
namespace {

std::string hex_word(uint64_t bits) {
  char text[20];
  std::snprintf(text, sizeof text, "%llx", static_cast<unsigned long long>(bits));
  return text;
}

uint64_t masked(const hls::Fixed& x) {
  const uint64_t mask = x.width() >= 64 ? ~uint64_t{0} : (uint64_t{1} << x.width()) - 1;
  return static_cast<uint64_t>(x.raw()) & mask;
}

}  // namespace

GoldenVectors::GoldenVectors(std::string dir) : dir_(std::move(dir)) {
  std::filesystem::create_directories(dir_);
  std::filesystem::remove(dir_ + "/manifest.json");
  manifest_ = {{"format", "one record a line; fields as hexadecimal two's-complement words masked to their widths"},
               {"streams", nlohmann::json::object()}};
}

void GoldenVectors::write_stream(const std::string& name, const std::vector<std::string>& fields,
                                 const std::vector<std::vector<hls::Fixed>>& rows) {
  nlohmann::json columns = nlohmann::json::array();
  for (std::size_t f = 0; f < fields.size(); ++f) {
    nlohmann::json column = {{"name", fields[f]}};
    if (!rows.empty())
      column.update({{"width", rows[0][f].width()}, {"frac", rows[0][f].frac()}, {"signed", rows[0][f].is_signed()}});
    columns.push_back(column);
  }
  std::ofstream out(dir_ + "/" + name + ".hex");
  for (const auto& row : rows) {
    if (row.size() != fields.size()) throw std::logic_error("golden vectors: row width differs from the fields of " + name);
    for (std::size_t f = 0; f < row.size(); ++f) {
      if (row[f].width() != rows[0][f].width() || row[f].frac() != rows[0][f].frac())
        throw std::logic_error("golden vectors: field " + fields[f] + " of " + name + " changes format");
      out << (f ? " " : "") << hex_word(masked(row[f]));
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error(dir_ + "/" + name + ".hex: cannot write");
  manifest_["streams"][name] = {{"file", name + ".hex"}, {"records", rows.size()}, {"fields", columns}};
}

void GoldenVectors::write_words(const std::string& name, const std::vector<uint64_t>& words, int width) {
  std::ofstream out(dir_ + "/" + name + ".hex");
  for (uint64_t w : words) out << hex_word(w) << '\n';
  if (!out) throw std::runtime_error(dir_ + "/" + name + ".hex: cannot write");
  manifest_["streams"][name] = {{"file", name + ".hex"}, {"records", words.size()},
                                {"fields", {{{"name", "word"}, {"width", width}, {"frac", 0}, {"signed", false}}}}};
}

void GoldenVectors::finish() { write_text_file(dir_ + "/manifest.json", manifest_.dump(2) + "\n"); }

std::vector<hls::Fixed> fields_of(const hls::StlEntry<hls::Fixed>& e) {
  return {e.position.x, e.position.y, e.position.z, e.normal.x, e.normal.y, e.normal.z, e.area};
}
std::vector<hls::Fixed> fields_of(const hls::IrradianceSample<hls::Fixed>& s) {
  return {s.position.x, s.position.y, s.position.z, s.irradiance.r, s.irradiance.g, s.irradiance.b, s.area};
}
std::vector<hls::Fixed> fields_of(const hls::AslEntry<hls::Fixed>& e) {
  return {e.position.x, e.position.y, e.position.z, e.flux.r, e.flux.g, e.flux.b};
}
std::vector<hls::Fixed> fields_of(const hls::PixelRecord<hls::Fixed>& p) {
  return {p.position.x, p.position.y, p.position.z, p.cos_phi};
}
std::vector<hls::Fixed> fields_of(const hls::Rgb<hls::Fixed>& c) { return {c.r, c.g, c.b}; }

}  // namespace sss
