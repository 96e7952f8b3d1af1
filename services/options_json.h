#pragma once
// The pipeline's options as JSON: every field of every stage's options struct, nested as the
// structs are. It is what PipelineOptions::fingerprint() hashes, so any field that changes
// changes the fingerprint; services/options_json.cpp fails to compile when a struct gains a
// field that is not serialised.

#include <nlohmann/json_fwd.hpp>

#include "core/error.h"
#include "services/pipeline.h"

namespace ph {

nlohmann::json pipelineOptionsToJson(const PipelineOptions& options);

// Reads what pipelineOptionsToJson wrote; fields absent from `json` keep their values in
// `*options`, which is unchanged on error. It does not check the values: call check().
// Errors: PARSE_ERROR (not an object, or a field of the wrong type).
Status pipelineOptionsFromJson(const nlohmann::json& json, PipelineOptions* options);

}  // namespace ph
