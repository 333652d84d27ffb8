// Files and processes for safety_mcu's app tests: the shipped configuration, edited copies in a
// fresh folder with their own key, and the real executable run on them.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CppUTest/TestHarness.h>

extern char** environ;

namespace hybridcell::safety::test {

inline const std::string kShippedConfig = std::string(HC_SOURCE_DIR) + "/config/safety_mcu.conf";

inline std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string shipped() { return read_all(kShippedConfig); }

// `text` with the line that starts with `key` replaced by `line`.
inline std::string replace_line(std::string text, const std::string& key, const std::string& line) {
  const std::size_t at = text.find("\n" + key);
  CHECK_TRUE(at != std::string::npos);
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, line);
  return text;
}

inline std::string temp_dir() {
  char tmpl[] = "/tmp/safety_app_test.XXXXXX";
  const char* d = mkdtemp(tmpl);
  CHECK_TRUE(d != nullptr);
  return d;
}

inline void write_file(const std::string& path, const std::string& text, mode_t mode) {
  std::ofstream(path) << text;
  CHECK_EQUAL(0, chmod(path.c_str(), mode));
}

// A config in a fresh folder with the shipped robot file and a key of the given mode.
inline std::string make_setup(const std::string& text, mode_t key_mode) {
  const std::string dir = temp_dir();
  write_file(dir + "/key", std::string(64, 'a') + "\n", key_mode);
  std::string t = replace_line(text, "key_file", "key_file = key");
  t = replace_line(
      t, "robot_file",
      "robot_file = " + std::string(HC_SOURCE_DIR) + "/config/robots/kr6r900sixx.robot");
  write_file(dir + "/safety_mcu.conf", t, 0600);
  return dir + "/safety_mcu.conf";
}

// Runs safety_mcu with `args`, stdout and stderr into `out_path`; returns its exit status and
// what it printed.
inline int run_safety_mcu(std::vector<std::string> args, const std::string& out_path,
                          std::string* output) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::string exe = HC_SAFETY_MCU_EXE;
  std::vector<char*> argv{exe.data()};
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  CHECK_EQUAL(0, posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ));
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  CHECK_EQUAL(pid, waitpid(pid, &status, 0));
  *output = read_all(out_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace hybridcell::safety::test
