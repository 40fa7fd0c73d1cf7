#include "host/accel/golden_vectors.h"

#include <stdexcept>

namespace sss {

VectorStream fixed_point_stream(const std::vector<hls::pipeline::Field>& fields,
                                const std::vector<std::vector<hls::Fixed>>& rows, const std::string& what) {
  VectorStream stream;
  for (const hls::pipeline::Field& f : fields) stream.fields.push_back({f.name, f.format.width, f.format.frac, f.format.is_signed});
  for (const auto& row : rows) {
    if (row.size() != fields.size())
      throw std::logic_error(what + ": a row of " + std::to_string(row.size()) + " values for " + std::to_string(fields.size()) +
                             " fields");
    std::vector<uint64_t> words;
    for (std::size_t f = 0; f < row.size(); ++f) {
      const hls::Format& want = fields[f].format;
      if (row[f].width() != want.width || row[f].frac() != want.frac || row[f].is_signed() != want.is_signed)
        throw std::logic_error(what + ": field " + fields[f].name + " is " + std::to_string(row[f].width()) + "." +
                               std::to_string(row[f].frac()) + " in the C-simulation, " + std::to_string(want.width) + "." +
                               std::to_string(want.frac) + " in the pipeline description");
      const uint64_t mask = want.width >= 64 ? ~uint64_t{0} : (uint64_t{1} << want.width) - 1;
      words.push_back(static_cast<uint64_t>(row[f].raw()) & mask);
    }
    stream.rows.push_back(std::move(words));
  }
  return stream;
}

}  // namespace sss
