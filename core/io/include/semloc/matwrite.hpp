#pragma once
// Writing MATLAB .mat variables with libmatio (Debian libmatio-dev): the
// strings and cells of strings that the ImageCLEF and NYU layouts hold. For
// the programs that write such files (synth-layout, the tests, the fuzz seed
// generator); semloc's readers are in importers.cpp. Header-only: include it
// from a target that links libmatio. Variables made here are owned by the
// caller (Mat_VarFree), or by the struct or cell they are set into.
#include <matio.h>

#include <string>
#include <vector>

namespace semloc::mat {

/// A 1 x n char array (UTF-8 bytes as MATLAB's uint8 chars).
inline matvar_t* string(const std::string& s, const char* name = nullptr) {
  std::size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
}

/// A cell of strings, 1 x n (row) or n x 1.
inline matvar_t* cellOfStrings(const char* name, const std::vector<std::string>& v, bool row) {
  std::size_t dims[2] = {row ? 1 : v.size(), row ? v.size() : 1};
  matvar_t* c = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
  for (std::size_t i = 0; i < v.size(); ++i) Mat_VarSetCell(c, static_cast<int>(i), string(v[i]));
  return c;
}

}  // namespace semloc::mat
