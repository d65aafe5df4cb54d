// Small helpers shared by the test suites that read files and run the
// hopper binary through a shell.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hopper::test {

// the whole file, bytes as they are ("" if it cannot be read)
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `s` quoted for a POSIX shell
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace hopper::test
