#pragma once
// Stage options that check themselves (COLMAP's option structs are the model).
// A stage's options are one struct; its fields() declares each field once:
// flag, help, check and the key under which it goes into the artifact's
// provenance. One helper binds the fields to CLI11, another records them;
// check() holds the rules that span fields. A stage main reads:
//
//   struct ClusterStageOptions {
//     std::string descriptors, out;
//     std::uint32_t k = 50;
//     std::uint64_t seed = 1;
//     template <class F> void fields(F&& f) {
//       f(descriptors, Opt("--descriptors", "descriptors artifact").required());
//       f(k, Opt("-k,--k", "dictionary size").positive().showDefault());
//       f(seed, Opt("--seed", "random seed").showDefault().record("seed"));
//       f(out, Opt("--out", "dictionary artifact to write (.h5)").required());
//     }
//     void check() const {}  // optional: cross-field rules, throw semloc::Error
//   };
//
//   ClusterStageOptions o;
//   bindOptions(cli, o);  // CLI11 options in field order; check() after parsing (exit 2)
//   return cli.run(argc, argv, [&] { Provenance prov = stageProvenance(cli.name(), o); ... });
//
// Every integer field gets the plain-decimal check (StageCli::decimal(), or
// .positive() / .nonNegative()): CLI11 alone reads "050" as octal 40.
#include <CLI/CLI.hpp>

#include <concepts>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "semloc/params.hpp"
#include "semloc/schema.hpp"
#include "semloc/stage.hpp"

namespace semloc {

/// How one option is declared: CLI11 name ("--k", "-k,--k", or a positional
/// "shards"), help, checks, and its key in provenance ("" = not recorded).
class Opt {
 public:
  Opt(std::string flag, std::string help) : flag_(std::move(flag)), help_(std::move(help)) {}
  Opt& required() { required_ = true; return *this; }
  /// Help and the echo show the default (CLI11's capture_default_str); for a
  /// std::optional field, `text` is what they show.
  Opt& showDefault(std::string text = {}) { show_default_ = true; default_text_ = std::move(text); return *this; }
  /// Recorded in provenance params under `key` (an unset std::optional is left out).
  Opt& record(std::string key) { key_ = std::move(key); return *this; }
  /// Integers: at least 1, at least 0 (default: any plain decimal integer).
  Opt& positive() { integer_ = &StageCli::positive(); return *this; }
  Opt& nonNegative() { integer_ = &StageCli::nonNegative(); return *this; }
  /// A further check (CLI11 validator), after the integer one.
  Opt& check(CLI::Validator v) { checks_.push_back(std::move(v)); return *this; }
  Opt& oneOf(std::vector<std::string> values) { return check(CLI::IsMember(std::move(values))); }
  Opt& typeName(std::string t) { type_name_ = std::move(t); return *this; }
  /// Repeatable list option (KEY=VALUE lists): every value after the flag.
  Opt& takeAll() { take_all_ = true; return *this; }

  const std::string& flag() const { return flag_; }
  const std::string& help() const { return help_; }
  const std::string& key() const { return key_; }

 private:
  friend struct OptionBinder;
  std::string flag_, help_, key_, type_name_, default_text_;
  bool required_ = false, show_default_ = false, take_all_ = false;
  const CLI::Validator* integer_ = nullptr;
  std::vector<CLI::Validator> checks_;
};

namespace detail {
template <class T> struct IsOptional : std::false_type {};
template <class T> struct IsOptional<std::optional<T>> : std::true_type {};
template <class T>
constexpr bool isInteger = std::is_integral_v<T> && !std::is_same_v<T, bool>;
}  // namespace detail

/// Adds each field of an options struct to a CLI11 app, in field order.
struct OptionBinder {
  CLI::App& app;
  template <class T>
  void operator()(T& value, const Opt& o) const {
    CLI::Option* opt = nullptr;
    if constexpr (std::is_same_v<T, SmoothGrid>) {
      bindSmoothGrid(app, value);  // its five list options
      return;
    } else if constexpr (std::is_same_v<T, bool>) {
      opt = app.add_flag(o.flag_, value, o.help_);
    } else if constexpr (detail::IsOptional<T>::value) {
      using V = typename T::value_type;
      opt = app.add_option_function<V>(o.flag_, [&value](const V& v) { value = v; }, o.help_);
      if (o.show_default_) opt->default_str(o.default_text_);
      if constexpr (detail::isInteger<V>) opt->check(o.integer_ ? *o.integer_ : StageCli::decimal());
    } else {
      opt = app.add_option(o.flag_, value, o.help_);
      if constexpr (detail::isInteger<T>) opt->check(o.integer_ ? *o.integer_ : StageCli::decimal());
      if (o.show_default_) opt->capture_default_str();
    }
    for (const auto& v : o.checks_) opt->check(v);
    if (!o.type_name_.empty()) opt->type_name(o.type_name_);
    if (o.take_all_) opt->take_all();
    if (o.required_) opt->required();
  }
};

/// Records the fields that have a provenance key, as JSON of their type
/// (integers stay integers, an unset std::optional stays absent).
struct OptionRecorder {
  Json& params;
  template <class T>
  void operator()(const T& value, const Opt& o) const {
    if (o.key().empty()) return;
    if constexpr (std::is_same_v<T, SmoothGrid>) {
      return;  // a grid is resolved by the stage, which records what it chose
    } else if constexpr (detail::IsOptional<T>::value) {
      if (value) params[o.key()] = *value;
    } else {
      params[o.key()] = value;
    }
  }
};

template <class O>
concept SelfChecking = requires(const O& o) { o.check(); };

/// Binds the fields of `o` to `app` (CLI11 only: no check(); for tests and tools).
template <class O>
void bindOptions(CLI::App& app, O& o) {
  o.fields(OptionBinder{app});
}

/// Binds the fields of `o` to the stage's options; StageCli::run calls
/// o.check() right after parsing, so its failure is a usage error (exit 2).
/// `o` must outlive cli.run().
template <class O>
void bindOptions(StageCli& cli, O& o) {
  bindOptions(cli.app(), o);
  if constexpr (SelfChecking<O>) cli.addCheck([&o] { o.check(); });
}

/// The fields of `o` recorded in provenance, as a JSON object.
template <class O>
Json recordedOptions(O& o) {
  Json params = Json::object();
  o.fields(OptionRecorder{params});
  return params;
}

/// Provenance of a stage's output: the stage's name, the recorded fields of
/// `o`, and `resolved` merged in (what the stage resolved from them, e.g. a
/// plug-in's parameters as {"detector_params": ...}). Inputs are the stage's
/// to add, in the order it reads them.
template <class O>
Provenance stageProvenance(const std::string& stage, O& o, const Json& resolved = Json::object()) {
  Provenance p;
  p.stage = stage;
  p.params = recordedOptions(o);
  for (const auto& [k, v] : resolved.items()) p.params[k] = v;
  return p;
}

}  // namespace semloc
