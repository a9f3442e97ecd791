#pragma once
// Runs the mbk CLI with arguments and captures exit status, stdout and stderr, for end-to-end
// tests of the command line. MBK_CLI_PATH (set by mbk_use_cli in tests/CMakeLists.txt) is the
// CLI's path relative to the folder of the running test executable.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "support/temp_dir.hpp"

namespace mbk::test {

struct cli_result {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') q += "'\\''";
    else q += c;
  }
  return q + "'";
}

inline std::filesystem::path cli_path() {
  static const std::filesystem::path path =
      (std::filesystem::read_symlink("/proc/self/exe").parent_path() / MBK_CLI_PATH).lexically_normal();
  return path;
}

inline cli_result run_cli(const std::vector<std::string>& args) {
  const auto dir = temp_dir("cli");
  std::string cmd = shell_quote(cli_path().string());
  for (const auto& a : args) cmd += " " + shell_quote(a);
  cmd += " >" + shell_quote((dir / "out").string()) + " 2>" + shell_quote((dir / "err").string());
  const int raw = std::system(cmd.c_str());
  cli_result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + (WIFSIGNALED(raw) ? WTERMSIG(raw) : 0);
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace mbk::test
