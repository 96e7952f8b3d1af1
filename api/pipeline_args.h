#pragma once
// Pipeline options shared by `build`, `batch` and `demo`.

#include "api/args.h"
#include "services/pipeline.h"

namespace ph::cli {

inline Expected<PipelineOptions> pipelineOptionsFrom(const ParsedArgs& args) {
  PipelineOptions o;
  auto tex = args.getInt("--texture-size", o.texture_size);
  if (!tex) return tex.error();
  auto threads = args.getInt("--threads", o.threads);
  if (!threads) return threads.error();
  o.texture_size = *tex;
  o.threads = *threads;
  o.pick_largest_face = args.has("--largest-face");
  o.thumbnails = !args.has("--no-thumbnails");
  // A profile photo the profile stage cannot read then fails with its code instead of giving
  // a head from the front photo alone (PipelineOptions::front_only_fallback).
  if (args.has("--require-profile")) o.front_only_fallback = false;
  PH_RETURN_IF_ERROR(o.check());
  return o;
}

}  // namespace ph::cli
