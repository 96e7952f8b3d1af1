// The options fingerprint covers every field: each JSON leaf of the serialised options, changed
// alone, changes PipelineOptions::fingerprint(); the serialisation round-trips.
#include "services/options_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace ph {
namespace {

using Json = nlohmann::json;

// Every leaf (number, bool, string) with its JSON pointer.
void leaves(const Json& j, const std::string& path, std::vector<std::string>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) leaves(it.value(), path + "/" + it.key(), out);
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) leaves(j[i], path + "/" + std::to_string(i), out);
  } else {
    out->push_back(path);
  }
}

Json perturbed(const Json& v) {
  if (v.is_boolean()) return !v.get<bool>();
  if (v.is_number_integer() || v.is_number_unsigned()) return v.get<int64_t>() + 1;
  if (v.is_number_float()) return v.get<double>() * 1.5 + 0.25;
  if (v.is_string()) return v.get<std::string>() + "x";
  ADD_FAILURE() << "unexpected leaf " << v.dump();
  return v;
}

TEST(OptionsJson, RoundTripsEveryField) {
  PipelineOptions defaults;
  const Json j = pipelineOptionsToJson(defaults);
  PipelineOptions back;
  back.texture_size = 4096;  // overwritten by the JSON
  back.fit.soft_weight = 99;
  ASSERT_TRUE(pipelineOptionsFromJson(j, &back).ok());
  EXPECT_EQ(pipelineOptionsToJson(back), j);
  EXPECT_EQ(back.fingerprint(), defaults.fingerprint());
}

TEST(OptionsJson, EverySingleFieldChangesTheFingerprint) {
  const PipelineOptions defaults;
  const Json j = pipelineOptionsToJson(defaults);
  const std::string base = defaults.fingerprint();
  std::vector<std::string> paths;
  leaves(j, "", &paths);
  ASSERT_GT(paths.size(), 300u);  // every stage's options are in, not just the top level
  // Fields that do not change the output, normalised before hashing.
  const std::set<std::string> normalised = {"/threads", "/texture/atlas/size"};
  int checked = 0;
  for (const std::string& path : paths) {
    Json changed = j;
    const Json::json_pointer ptr(path);
    changed[ptr] = perturbed(j[ptr]);
    PipelineOptions o;
    ASSERT_TRUE(pipelineOptionsFromJson(changed, &o).ok()) << path;
    const Json back = pipelineOptionsToJson(o)[ptr];
    if (back.is_number_float())  // a float field holds the perturbed double to float precision
      EXPECT_NEAR(back.get<double>(), changed[ptr].get<double>(),
                  1e-6 * std::abs(changed[ptr].get<double>()))
          << path;
    else
      EXPECT_EQ(back, changed[ptr]) << path << " did not read back";
    if (normalised.count(path)) {
      EXPECT_EQ(o.fingerprint(), base) << path << " does not change the output";
    } else {
      EXPECT_NE(o.fingerprint(), base) << path << " does not change the fingerprint";
      ++checked;
    }
  }
  EXPECT_EQ(checked, int(paths.size() - normalised.size()));
}

TEST(OptionsJson, ListsThatGrowChangeTheFingerprint) {
  PipelineOptions o;
  const std::string base = o.fingerprint();
  o.front_fit_fdp.push_back("fdp.9.3");
  EXPECT_NE(o.fingerprint(), base);
}

TEST(OptionsJson, DerivedDefaultsHashLikeTheirValues) {
  PipelineOptions a, b;
  b.decode_dimension = a.decodeDimension();  // 0 means "derived from the texture size"
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
  b.threads = 2;
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
}

TEST(OptionsJson, WrongTypesAreParseErrors) {
  PipelineOptions o;
  const std::string before = o.fingerprint();
  Json j = pipelineOptionsToJson(o);
  j["fit"]["soft_weight"] = "heavy";
  const Status s = pipelineOptionsFromJson(j, &o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kParseError);
  EXPECT_EQ(o.fingerprint(), before);  // unchanged on error
  EXPECT_FALSE(pipelineOptionsFromJson(Json::array(), &o).ok());
  Json k = pipelineOptionsToJson(o);
  k["texture"]["stock"]["teeth"] = Json::array({1, 2});  // a colour has three channels
  EXPECT_FALSE(pipelineOptionsFromJson(k, &o).ok());
}

}  // namespace
}  // namespace ph
