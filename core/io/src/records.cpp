#include "semloc/records.hpp"

#include "semloc/error.hpp"

namespace semloc {

// ------------------------------------------------------------------ ShardRange

Json ShardRange::toJson() const { return {{"begin", begin}, {"end", end}, {"of", of}}; }

ShardRange ShardRange::fromJson(const Json& j, const std::string& where) {
  const auto bad = [&](const std::string& what) { fail(where, "shard record " + j.dump() + ": " + what); };
  if (!j.is_object()) bad("expected an object {begin, end, of}");
  for (const auto& [key, _] : j.items())
    if (key != "begin" && key != "end" && key != "of") bad("unknown key \"" + key + "\" (known keys: begin, end, of)");
  const auto number = [&](const char* key) {
    if (!j.contains(key)) bad(std::string("missing \"") + key + "\"");
    const Json& v = j.at(key);
    if (!v.is_number_unsigned()) bad(std::string("\"") + key + "\" must be a whole number >= 0");
    return v.get<std::uint64_t>();
  };
  ShardRange r;
  r.begin = number("begin");
  r.end = number("end");
  r.of = number("of");
  if (r.begin > r.end || r.end > r.of) bad("expected begin <= end <= of");
  return r;
}

bool operator==(const ShardRange& a, const ShardRange& b) {
  return a.begin == b.begin && a.end == b.end && a.of == b.of;
}

// ------------------------------------------------------------------ Recipe

Json Recipe::toJson() const {
  return Json{{"detector", detector},
              {"detector_params", detector_params},
              {"feature", feature},
              {"feature_params", feature_params},
              {"normal_params", normal_params},
              {"camera", cameraJson(camera)}};
}

Recipe Recipe::fromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) fail(where, "recipe is not an object");
  for (const auto& [key, _] : j.items())
    if (key != "detector" && key != "detector_params" && key != "feature" && key != "feature_params" &&
        key != "normal_params" && key != "camera")
      fail(where, "recipe: unknown key \"" + key +
                      "\" (known keys: detector, detector_params, feature, feature_params, normal_params, camera)");
  const auto text = [&](const char* key) {
    if (!j.contains(key) || !j.at(key).is_string()) fail(where, std::string("recipe has no ") + key);
    return j.at(key).get<std::string>();
  };
  const auto object = [&](const char* key) {
    if (!j.contains(key) || !j.at(key).is_object()) fail(where, std::string("recipe has no \"") + key + "\" object");
    return j.at(key);
  };
  Recipe r;
  r.feature = text("feature");
  r.feature_params = object("feature_params");
  r.normal_params = object("normal_params");
  r.detector = text("detector");
  r.detector_params = object("detector_params");
  if (j.contains("camera")) r.camera = cameraFromJson(j.at("camera"), Camera{}, where, "recipe camera");
  return r;
}

Recipe Recipe::parse(const std::string& text, const std::string& where) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    fail(where, std::string("recipe is not JSON: ") + e.what());
  }
  return fromJson(j, where);
}

}  // namespace semloc
