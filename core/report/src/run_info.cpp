#include "semloc/run_info.hpp"

#include <climits>
#include <set>

#include "semloc/error.hpp"

namespace semloc {

namespace {

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

void read(const Json& v, std::string& out, const std::string& where, const char* key) {
  if (!v.is_string()) fail(where, std::string("\"") + key + "\" must be a string, got " + v.dump());
  out = v.get<std::string>();
}

void read(const Json& v, long long& out, const std::string& where, const char* key) {
  if (!v.is_number_integer()) fail(where, std::string("\"") + key + "\" must be an integer, got " + v.dump());
  if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(LLONG_MAX))
    fail(where, std::string("\"") + key + "\" is too large: " + v.dump());
  out = v.get<long long>();
}

template <class T>
void read(const Json& v, std::optional<T>& out, const std::string& where, const char* key) {
  T x{};
  read(v, x, where, key);
  out = std::move(x);
}

/// The keys of the fields, ", "-joined: all of them, or only the required ones.
std::string keys(bool required_only) {
  std::string s;
  auto add = [&](const auto& f) {
    if (required_only && IsOptional<std::decay_t<decltype(RunInfo{}.*f.member)>>::value) return;
    s += (s.empty() ? "" : ", ") + std::string(f.key);
  };
  std::apply([&](const auto&... f) { (add(f), ...); }, RunInfo::fields());
  return s;
}

}  // namespace

Json RunInfo::toJson() const {
  Json j = Json::object();
  std::apply(
      [&](const auto&... f) {
        auto put = [&](const auto& field) {
          const auto& v = this->*field.member;
          if constexpr (IsOptional<std::decay_t<decltype(v)>>::value) {
            if (v) j[field.key] = *v;
          } else {
            j[field.key] = v;
          }
        };
        (put(f), ...);
      },
      fields());
  return j;
}

RunInfo RunInfo::fromJson(const Json& j, const std::string& where) {
  if (!j.is_object()) fail(where, "the run record must be a JSON object {" + keys(false) + "}, got " + j.dump());
  RunInfo r;
  std::set<std::string> known;
  std::apply(
      [&](const auto&... f) {
        auto get = [&](const auto& field) {
          known.insert(field.key);
          auto& v = r.*field.member;
          const auto it = j.find(field.key);
          if (it == j.end()) {
            if constexpr (!IsOptional<std::decay_t<decltype(v)>>::value)
              fail(where, std::string("the run record has no \"") + field.key + "\" (required: " + keys(true) + ")");
            return;
          }
          read(*it, v, where, field.key);
        };
        (get(f), ...);
      },
      fields());
  for (const auto& [key, v] : j.items())
    if (!known.count(key)) fail(where, "unknown key \"" + key + "\" in the run record (known: " + keys(false) + ")");
  if (r.k < 0) fail(where, "\"k\" must be >= 0, got " + std::to_string(r.k));
  return r;
}

}  // namespace semloc
