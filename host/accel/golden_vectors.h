// Golden vectors: the C-simulation's fixed-point values as vector sets (host/support/vector_set.h)
// whose fields are the pipeline description's (hls/pipeline/description.h), for the RTL
// co-simulation to replay and compare bit for bit.
#pragma once

#include "hls/fixed.h"
#include "hls/pipeline/description.h"
#include "host/support/vector_set.h"

#include <vector>

namespace sss {

// Rows of fixed-point values as a stream with `fields`; throws std::logic_error when a value's
// format is not its field's (the description and the kernels disagree).
VectorStream fixed_point_stream(const std::vector<hls::pipeline::Field>& fields,
                                const std::vector<std::vector<hls::Fixed>>& rows, const std::string& what);

}  // namespace sss
