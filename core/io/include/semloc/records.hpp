#pragma once
// Typed records that artifacts carry as JSON: written by one toJson() and read
// back by one fromJson() that validates them, instead of objects built and
// picked apart by hand where they are used.
#include <cstdint>
#include <string>

#include "semloc/cloud.hpp"
#include "semloc/params.hpp"

namespace semloc {

/// The frames [begin, end) of a sequence of `of` frames that a shard holds:
/// the provenance parameter "shard" of a per-frame artifact written with
/// --frames or --shard. JSON {"begin", "end", "of"}.
struct ShardRange {
  std::uint64_t begin = 0, end = 0, of = 0;

  Json toJson() const;
  /// Exactly the keys begin, end and of, each a whole number >= 0, with
  /// begin <= end <= of. Errors name `where` (the file).
  static ShardRange fromJson(const Json& j, const std::string& where);
};

bool operator==(const ShardRange& a, const ShardRange& b);

/// How the descriptors of a frame are made (attribute "recipe" of
/// descriptors, dictionaries, histograms and models; see
/// DescriptorHeader::recipe): JSON {detector, detector_params, feature,
/// feature_params, normal_params, camera}, the parameters as objects. What
/// localize redoes per frame.
struct Recipe {
  std::string detector;                  // "none" for a global feature
  Json detector_params = Json::object();
  std::string feature;
  Json feature_params = Json::object();
  Json normal_params = Json::object();
  Camera camera;

  Json toJson() const;
  /// The attribute's text: toJson().dump().
  std::string dump() const { return toJson().dump(); }
  /// detector and feature strings, the three parameter sets objects, camera
  /// a camera object (cameraFromJson; left out in older files: the default
  /// camera), no other key. Errors name `where` (the file).
  static Recipe fromJson(const Json& j, const std::string& where);
  /// fromJson of the attribute's text; an error too when it is not JSON.
  static Recipe parse(const std::string& text, const std::string& where);
};

}  // namespace semloc
