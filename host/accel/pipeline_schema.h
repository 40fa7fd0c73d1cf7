// The pipeline description (hls/pipeline/description.h) and its cycle model
// (hls/pipeline/schedule.h) as one JSON document, DIR/pipeline.json, for the Python flow: the
// schema of docs/pipeline_schema.md.
#pragma once

#include "hls/pipeline/description.h"

#include <nlohmann/json.hpp>

namespace sss {

// The top level's sizes: what the flow needs beyond the description to build sss_top.
struct TopSizes {
  int lanes = 1;
  int asl_depth = 2048;
  int asl_capacity = 2048;
};

constexpr int kPipelineSchemaVersion = 1;

nlohmann::json pipeline_schema(const hls::pipeline::Description& description, const TopSizes& top);

}  // namespace sss
