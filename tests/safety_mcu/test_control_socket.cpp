// The local reset/start input (issue 18, defect 5): only the configured user is obeyed, the
// kernel's credentials decide, and poll() never waits. A child process that drops to another
// user plays the process of another account.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "control_socket.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::safety::app;

namespace {

std::string temp_socket_path() {
  char dir[] = "/tmp/hc-ctl-XXXXXX";
  CHECK(mkdtemp(dir) != nullptr);
  return std::string(dir) + "/ctl";
}

// Sends `word` from a child running as `uid` (requires root to switch); returns its exit code.
int send_as(std::uint32_t uid, const std::string& path, const std::string& word) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (setuid(uid) != 0) _exit(3);
    std::string error;
    _exit(send_control_command(path, word, &error) ? 0 : 4);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_GROUP(ControlSocket) {
  std::string path = temp_socket_path();
  ControlSocket socket;
  void teardown() override {
    const std::string dir = path.substr(0, path.rfind('/'));
    unlink(path.c_str());
    rmdir(dir.c_str());
  }
};

TEST(ControlSocket, ObeysResetAndStartFromTheConfiguredUser) {
  std::string error;
  CHECK_TRUE_TEXT(socket.open(path, getuid(), &error), error.c_str());
  CHECK_TRUE(send_control_command(path, "reset\n", &error));
  ControlCommands c = socket.poll();
  CHECK_TRUE(c.reset);
  CHECK_FALSE(c.start);
  CHECK_TRUE(send_control_command(path, "start", &error));
  c = socket.poll();
  CHECK_TRUE(c.start);
  LONGS_EQUAL(2, socket.counters().accepted);
}

TEST(ControlSocket, RefusesTheSameCommandFromAnyOtherUser) {
  std::string error;
  CHECK_TRUE(socket.open(path, getuid() + 4242, &error));  // nobody runs as this user
  CHECK_TRUE(send_control_command(path, "reset", &error));
  CHECK_FALSE(socket.poll().reset);
  LONGS_EQUAL(1, socket.counters().refused_user);
}

TEST(ControlSocket, RefusesAnotherAccountEvenWhenItCanReachTheSocket) {
  if (getuid() != 0) return;  // switching users needs root; CI runs as root
  std::string error;
  CHECK_TRUE(socket.open(path, 0, &error));
  chmod(path.c_str(), 0666);  // let the other account reach it at all
  const std::string dir = path.substr(0, path.rfind('/'));
  chmod(dir.c_str(), 0755);
  LONGS_EQUAL(0, send_as(65534, path, "reset"));
  CHECK_FALSE(socket.poll().reset);
  LONGS_EQUAL(1, socket.counters().refused_user);
}

TEST(ControlSocket, RefusesUnknownWordsAndNeverWaits) {
  std::string error;
  CHECK_TRUE(socket.open(path, getuid(), &error));
  CHECK_TRUE(send_control_command(path, "resetstart", &error));
  CHECK_TRUE(send_control_command(path, "", &error));
  const ControlCommands c = socket.poll();
  CHECK_FALSE(c.reset || c.start);
  LONGS_EQUAL(2, socket.counters().refused_command);
  CHECK_FALSE(socket.poll().reset);  // nothing queued: returns at once
}

TEST(ControlSocket, RefusesAPathThatIsNoSocket) {
  const std::string dir = path.substr(0, path.rfind('/'));
  const std::string file = dir + "/plain";
  FILE* f = std::fopen(file.c_str(), "w");
  CHECK(f != nullptr);
  std::fclose(f);
  std::string error;
  CHECK_FALSE(socket.open(file, 0, &error));
  STRCMP_CONTAINS("is not a socket", error.c_str());
  unlink(file.c_str());
}

TEST(ControlSocket, TheSocketFileIsNotWorldWritable) {
  std::string error;
  CHECK_TRUE(socket.open(path, getuid(), &error));
  struct stat st {};
  CHECK(lstat(path.c_str(), &st) == 0);
  LONGS_EQUAL(0, st.st_mode & 0007);
}
