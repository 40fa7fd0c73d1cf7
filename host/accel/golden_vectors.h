// Golden vectors: every kernel's input and output streams of one fixed-mode frame, as raw
// two's-complement words, for the RTL co-simulation to replay and compare bit for bit.
// DIR/manifest.json names each stream's file, its record count and its fields with their
// formats (width, frac, signed); each DIR/<stream>.hex holds one record a line, the fields as
// hexadecimal words masked to their widths, in the manifest's order.
#pragma once

#include "hls/fixed.h"
#include "hls/kernels/records.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sss {

class GoldenVectors {
 public:
  explicit GoldenVectors(std::string dir);

  // One stream: `fields` names the columns; every row has that many values.
  void write_stream(const std::string& name, const std::vector<std::string>& fields,
                    const std::vector<std::vector<hls::Fixed>>& rows);
  // Plain unsigned words (visibility bits, counts).
  void write_words(const std::string& name, const std::vector<uint64_t>& words, int width);
  void note(const std::string& key, const nlohmann::json& value) { manifest_["notes"][key] = value; }
  // Writes manifest.json last, so a complete manifest means a complete dump.
  void finish();

 private:
  std::string dir_;
  nlohmann::json manifest_;
};

// The fields of each record type, flattened in the order the RTL packs them.
std::vector<hls::Fixed> fields_of(const hls::StlEntry<hls::Fixed>& e);
std::vector<hls::Fixed> fields_of(const hls::IrradianceSample<hls::Fixed>& s);
std::vector<hls::Fixed> fields_of(const hls::AslEntry<hls::Fixed>& e);
std::vector<hls::Fixed> fields_of(const hls::PixelRecord<hls::Fixed>& p);
std::vector<hls::Fixed> fields_of(const hls::Rgb<hls::Fixed>& c);

}  // namespace sss
