#include "semloc/hash.hpp"

#include <xxhash.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "semloc/error.hpp"

namespace semloc {

std::string hashFile(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) fail(path, "cannot open for hashing");
  std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> st(XXH3_createState(), &XXH3_freeState);
  XXH3_64bits_reset(st.get());
  std::vector<char> buf(1 << 20);
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f.get())) > 0) XXH3_64bits_update(st.get(), buf.data(), n);
  if (std::ferror(f.get())) fail(path, "read error while hashing");
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH3_64bits_digest(st.get())));
  return hex;
}

std::string hashBytes(const void* data, std::size_t n) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(XXH3_64bits(data, n)));
  return hex;
}

Json inputRecord(const std::string& path) { return {{"path", path}, {"xxh3_64", hashFile(path)}}; }

}  // namespace semloc
