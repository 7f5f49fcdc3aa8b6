#pragma once
// Named parameters of a plug-in: declared once with defaults and help text,
// resolved from `--param key=value` strings, recorded as JSON in artifacts.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace semloc {

using Json = nlohmann::json;

struct ParamSpec {
  std::string name;
  Json default_value;  // its type (number, integer, boolean, string) is the parameter's type
  std::string help;
  Json min = nullptr;  // numbers: smallest value accepted (null = no bound)
};

using ParamSpecs = std::vector<ParamSpec>;

/// Resolved parameters: every declared name present, typed as declared.
class Params {
 public:
  Params() = default;
  explicit Params(Json values) : values_(std::move(values)) {}

  double num(const std::string& name) const;
  long long integer(const std::string& name) const;
  bool flag(const std::string& name) const;
  std::string str(const std::string& name) const;
  const Json& json() const { return values_; }

 private:
  const Json& at(const std::string& name) const;
  Json values_ = Json::object();
};

/// Resolve "key=value" overrides against specs. Unknown keys, bad values,
/// non-finite numbers, numbers below the spec's min and duplicates throw semloc::Error naming `owner` (e.g. "feature shot").
Params resolveParams(const ParamSpecs& specs, const std::vector<std::string>& overrides,
                     const std::string& owner);

/// Human-readable listing of specs for --help.
std::string describeParams(const ParamSpecs& specs, const std::string& indent = "    ");

}  // namespace semloc
