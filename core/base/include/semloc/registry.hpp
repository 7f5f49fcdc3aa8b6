#pragma once
// One registry per plug-in kind (detector, feature, classifier). A plug-in is
// one .cpp file in core/plugins/ that ends with a SEMLOC_REGISTER(...) line.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "semloc/error.hpp"
#include "semloc/params.hpp"

namespace semloc {

template <class Base>
struct PluginInfo {
  std::string name;
  std::string summary;
  ParamSpecs params;
  std::function<std::unique_ptr<Base>(const Params&)> make;
};

template <class Base>
class Registry {
 public:
  static Registry& instance() {
    static Registry r;
    return r;
  }
  bool add(PluginInfo<Base> info) {
    auto name = info.name;
    if (!entries_.emplace(name, std::move(info)).second)
      throw Error("plug-in registered twice: " + name);
    return true;
  }
  const PluginInfo<Base>& get(const std::string& name) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) {
      std::string known;
      for (const auto& [n, _] : entries_) known += (known.empty() ? "" : ", ") + n;
      throw Error("unknown " + std::string(Base::kKind) + " '" + name + "' (known: " + known + ")");
    }
    return it->second;
  }
  bool has(const std::string& name) const { return entries_.count(name) != 0; }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& [n, _] : entries_) out.push_back(n);
    return out;
  }
  /// All plug-ins with their parameters, for --help.
  std::string describe() const {
    std::string out;
    for (const auto& [n, info] : entries_)
      out += "  " + n + ": " + info.summary + "\n" + describeParams(info.params);
    return out;
  }

 private:
  Registry() = default;
  std::map<std::string, PluginInfo<Base>> entries_;
};

}  // namespace semloc

#define SEMLOC_PP_CAT2(a, b) a##b
#define SEMLOC_PP_CAT(a, b) SEMLOC_PP_CAT2(a, b)
/// Register a plug-in: SEMLOC_REGISTER(Detector, {"us", "summary", {params}, factory});
#define SEMLOC_REGISTER(Base, ...)                                                   \
  namespace {                                                                       \
  [[maybe_unused]] const bool SEMLOC_PP_CAT(semloc_registered_, __LINE__) =        \
      ::semloc::Registry<::semloc::Base>::instance().add(                           \
          ::semloc::PluginInfo<::semloc::Base> __VA_ARGS__);                        \
  }
