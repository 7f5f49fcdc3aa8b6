#include "semloc/params.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "semloc/error.hpp"

namespace semloc {

const Json& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("internal: parameter '" + name + "' was not declared");
  return *it;
}
double Params::num(const std::string& name) const { return at(name).get<double>(); }
long long Params::integer(const std::string& name) const { return at(name).get<long long>(); }
bool Params::flag(const std::string& name) const { return at(name).get<bool>(); }
std::string Params::str(const std::string& name) const { return at(name).get<std::string>(); }

namespace {

Json parseAs(const Json& def, const std::string& text, const std::string& where) {
  try {
    std::size_t used = 0;
    if (def.is_boolean()) {
      if (text == "true" || text == "1" || text == "on" || text == "yes") return true;
      if (text == "false" || text == "0" || text == "off" || text == "no") return false;
      throw Error(where + ": expected true/false, got '" + text + "'");
    }
    if (def.is_number_integer()) {
      long long v = std::stoll(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      return v;
    }
    if (def.is_number()) {
      double v = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      return v;
    }
    if (def.is_array()) {  // comma-separated numbers or strings, typed like the default's first element
      Json out = Json::array();
      std::stringstream ss(text);
      std::string item;
      Json elem = def.empty() ? Json(0.0) : def.front();
      while (std::getline(ss, item, ',')) out.push_back(parseAs(elem, item, where));
      return out;
    }
    return text;
  } catch (const Error&) {
    throw;
  } catch (const std::exception&) {
    throw Error(where + ": cannot read '" + text + "' as " + std::string(def.type_name()));
  }
}

}  // namespace

Params resolveParams(const ParamSpecs& specs, const std::vector<std::string>& overrides,
                     const std::string& owner) {
  Json values = Json::object();
  for (const auto& s : specs) values[s.name] = s.default_value;
  std::set<std::string> seen;
  for (const auto& o : overrides) {
    auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error(owner + ": parameter '" + o + "' is not of the form key=value");
    std::string key = o.substr(0, eq), text = o.substr(eq + 1);
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == key) spec = &s;
    if (!spec) {
      std::string known;
      for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
      throw Error(owner + ": unknown parameter '" + key + "' (known: " + (known.empty() ? "none" : known) + ")");
    }
    if (!seen.insert(key).second) throw Error(owner + ": parameter '" + key + "' given twice");
    Json v = parseAs(spec->default_value, text, owner + " parameter " + key);
    if (v.is_number_float() && !std::isfinite(v.get<double>()))
      throw Error(owner + ": parameter " + key + " must be a finite number, got '" + text + "'");
    if (v.is_number() && spec->min.is_number() && v.get<double>() < spec->min.get<double>())
      throw Error(owner + ": parameter " + key + " must be at least " + spec->min.dump() + ", got " + text);
    values[key] = std::move(v);
  }
  return Params(values);
}

std::string describeParams(const ParamSpecs& specs, const std::string& indent) {
  std::string out;
  for (const auto& s : specs)
    out += indent + s.name + " = " + s.default_value.dump() + "  " + s.help +
           (s.min.is_number() ? " (>= " + s.min.dump() + ")" : "") + "\n";
  return out;
}

}  // namespace semloc
