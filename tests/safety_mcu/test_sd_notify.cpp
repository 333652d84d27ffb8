// The sd_notify datagrams safety_mcu sends under systemd: received on a real AF_UNIX socket
// named by NOTIFY_SOCKET (path and abstract forms), a no-op without it, a clear error for a
// socket nobody listens on, and a watchdog ping that allocates nothing and never blocks.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>

#include "alloc_counter.hpp"
#include "sd_notify.hpp"

#include <CppUTest/TestHarness.h>

using hybridcell::safety::app::SystemdNotifier;

namespace {

// systemd's end: a datagram socket bound at `name` ("@..." = abstract).
struct FakeSystemd {
  int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  std::string path;
  explicit FakeSystemd(const std::string& name) : path(name) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path, name.data(), name.size());
    if (name[0] == '@') a.sun_path[0] = '\0';
    const auto len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
    CHECK_EQUAL(0, bind(fd, reinterpret_cast<sockaddr*>(&a), len));
  }
  ~FakeSystemd() {
    close(fd);
    if (path[0] == '/') unlink(path.c_str());
  }
  std::string receive() {
    char buf[64] = {};
    const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  }
};

std::string unique_name(const char* prefix) {
  return std::string(prefix) + "hc_sd_notify_test." + std::to_string(getpid());
}

}  // namespace

TEST_GROUP(SystemdNotifier){void teardown() override{unsetenv("NOTIFY_SOCKET");
unsetenv("WATCHDOG_USEC");
}
}
;

TEST(SystemdNotifier, DoesNothingWhenNotStartedBySystemd) {
  unsetenv("NOTIFY_SOCKET");
  SystemdNotifier n;
  std::string error;
  CHECK_TRUE(n.open(&error));
  CHECK_FALSE(n.active());
  n.ready();
  n.watchdog();
  LONGS_EQUAL(0, n.failed_sends());
}

TEST(SystemdNotifier, SendsReadyAndWatchdogToAPathSocketWithTheWatchdogPeriod) {
  FakeSystemd systemd("/tmp/" + unique_name(""));
  setenv("NOTIFY_SOCKET", systemd.path.c_str(), 1);
  setenv("WATCHDOG_USEC", "500000", 1);
  SystemdNotifier n;
  std::string error;
  CHECK_TRUE_TEXT(n.open(&error), error.c_str());
  LONGS_EQUAL(500000, n.watchdog_us());
  n.ready();
  STRCMP_EQUAL("READY=1", systemd.receive().c_str());
  n.watchdog();
  STRCMP_EQUAL("WATCHDOG=1", systemd.receive().c_str());
}

TEST(SystemdNotifier, LeavesTheWatchdogToTheProcessWatchdogPidNames) {
  FakeSystemd systemd("/tmp/" + unique_name("pid."));
  setenv("NOTIFY_SOCKET", systemd.path.c_str(), 1);
  setenv("WATCHDOG_USEC", "500000", 1);
  setenv("WATCHDOG_PID", std::to_string(getpid() + 1).c_str(), 1);
  SystemdNotifier other;
  std::string error;
  CHECK_TRUE_TEXT(other.open(&error), error.c_str());
  LONGS_EQUAL(0, other.watchdog_us());
  setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  SystemdNotifier own;
  CHECK_TRUE_TEXT(own.open(&error), error.c_str());
  LONGS_EQUAL(500000, own.watchdog_us());
}

TEST(SystemdNotifier, ReachesAnAbstractSocket) {
  FakeSystemd systemd(unique_name("@"));
  setenv("NOTIFY_SOCKET", systemd.path.c_str(), 1);
  SystemdNotifier n;
  std::string error;
  CHECK_TRUE_TEXT(n.open(&error), error.c_str());
  LONGS_EQUAL(0, n.watchdog_us());
  n.ready();
  STRCMP_EQUAL("READY=1", systemd.receive().c_str());
}

TEST(SystemdNotifier, NamesTheSocketNobodyListensOnAndABadWatchdogPeriod) {
  setenv("NOTIFY_SOCKET", "/nonexistent/notify", 1);
  SystemdNotifier n;
  std::string error;
  CHECK_FALSE(n.open(&error));
  CHECK_TRUE_TEXT(error.find("NOTIFY_SOCKET") != std::string::npos, error.c_str());
  FakeSystemd systemd("/tmp/" + unique_name("w."));
  setenv("NOTIFY_SOCKET", systemd.path.c_str(), 1);
  setenv("WATCHDOG_USEC", "soon", 1);
  SystemdNotifier m;
  CHECK_FALSE(m.open(&error));
  CHECK_TRUE_TEXT(error.find("WATCHDOG_USEC") != std::string::npos, error.c_str());
}

TEST(SystemdNotifier, PingsWithoutAllocatingOrBlockingWhenSystemdStopsReading) {
  FakeSystemd systemd("/tmp/" + unique_name("full."));
  setenv("NOTIFY_SOCKET", systemd.path.c_str(), 1);
  SystemdNotifier n;
  std::string error;
  CHECK_TRUE_TEXT(n.open(&error), error.c_str());
  // Nobody reads: the receive queue fills within a few hundred datagrams, then sends are
  // refused at once (EAGAIN) and counted; the loop thread is never held.
  hybridcell::test::CountAllocations allocations;
  for (int i = 0; i < 100000; ++i) n.watchdog();
  allocations.stop();
  LONGS_EQUAL(0, allocations.count());
  CHECK_TRUE(n.failed_sends() > 0);
}
