// Security checks of issue 9 that no other suite covers (docs/reliability.md cites the rest):
// only the configured peer writes kuka_sim's command block, only the configured Modbus unit is
// answered, and nothing that arrives over a network clears a latched FAULT of safety_mcu: only
// the local reset input does.
#include <arpa/inet.h>
#include <errno.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <string>

#include "cell_rig.hpp"
#include "fake_host.hpp"
#include "hybridcell/hw/fieldbus_map.hpp"
#include "hybridcell/hw/modbus_link.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/protocol/udp.hpp"
#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace hw = hybridcell::hw;
namespace protocol = hybridcell::protocol;
namespace safety = hybridcell::safety;

namespace {

// A Modbus TCP client connecting from `source` (any 127/8 address is loopback).
modbus_t* client_from(const char* source, int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  inet_pton(AF_INET, source, &a.sin_addr);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    if (fd >= 0) close(fd);
    return nullptr;
  }
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", port);
  modbus_set_socket(ctx, fd);
  modbus_set_slave(ctx, 1);
  modbus_set_response_timeout(ctx, 0, 200'000);
  return ctx;
}

void free_client(modbus_t* ctx) {
  modbus_close(ctx);
  modbus_free(ctx);
}

// A command block that releases both stops, with a valid CRC: what an intruder would write.
hw::modbus_map::CommandBlock release_block(std::uint16_t heartbeat) {
  safety::StopCommand cmd;
  cmd.safety_stop_1 = false;
  cmd.safety_stop_2 = false;
  cmd.override_pct = 100;
  cmd.heartbeat = heartbeat;
  hw::modbus_map::CommandBlock b{};
  hw::modbus_map::encode_command(cmd, &b);
  return b;
}

bool robot_ever_released(const CellRig& rig) {
  for (const RobotEvent& e : rig.robot()) {
    if (e.stop == "none") return true;
  }
  return false;
}

}  // namespace

TEST_GROUP(FieldbusPeers){};

// No host data: safety_mcu holds the robot in stop 2. A client from another address reads the
// state but its "release everything" write is refused and never reaches the controller.
TEST(FieldbusPeers, KukaSimRefusesCommandWritesFromAnyAddressButTheConfiguredPeer) {
  CellRig rig({false, {}, false, {}});
  sleep_ms(800);
  modbus_t* intruder = client_from("127.0.0.2", rig.modbus_port());
  CHECK_TRUE_TEXT(intruder != nullptr, "cannot connect from 127.0.0.2");
  std::array<std::uint16_t, hw::modbus_map::kStateCount> state{};
  LONGS_EQUAL(hw::modbus_map::kStateCount,
              modbus_read_input_registers(intruder, 0, hw::modbus_map::kStateCount, state.data()));
  int refused = 0;
  for (std::uint16_t hb = 1; hb <= 50; ++hb) {
    const auto b = release_block(static_cast<std::uint16_t>(hb * 7));
    if (modbus_write_registers(intruder, 0, hw::modbus_map::kCommandCount, b.data()) < 0 &&
        errno == EMBXILFUN) {
      ++refused;
    }
    sleep_ms(2);
  }
  free_client(intruder);
  sleep_ms(50);
  LONGS_EQUAL(50, refused);
  CHECK_FALSE_TEXT(robot_ever_released(rig), "an intruder's write released the robot");
  CHECK_TRUE(rig.mode_now() != "RUN");
  STRCMP_CONTAINS("event=modbus_client peer=127.0.0.2 writes=refused",
                  slurp(rig.dir() + "/kuka_sim.log").c_str());
}

TEST(FieldbusPeers, ALinkConfiguredForAnotherUnitNeverReadsTheController) {
  CellRig rig({false, {}, false, {}});
  hw::ModbusLinkConfig c;
  c.port = static_cast<std::uint16_t>(rig.modbus_port());
  c.unit_id = 7;  // kuka_sim answers unit 1 only
  hw::ModbusLink link(c);
  CHECK(link.configure() == hw::LinkStatus::kOk);
  CHECK(link.activate() == hw::LinkStatus::kOk);
  int ok = 0, answered = 0;
  for (int i = 0; i < 100; ++i) {
    safety::RobotState st;
    const hw::LinkStatus s = link.read(mono_us(), &st);
    if (s == hw::LinkStatus::kOk) ++ok;
    if (s != hw::LinkStatus::kDisconnected && s != hw::LinkStatus::kTimeout) ++answered;
    sleep_ms(4);
  }
  LONGS_EQUAL(0, ok);
  LONGS_EQUAL(0, answered);
}

TEST_GROUP(LocalReset){};

// A FAULT latched by corrupted frames stays latched while genuine frames flow again and while
// frames of every kind the network could carry arrive (a SafetyStatus claiming RUN, a heartbeat,
// a new session); only the local reset input clears it.
TEST(LocalReset, NoNetworkMessageClearsALatchedFaultOnlyTheLocalResetInputDoes) {
  CellRig rig({true, {"--corrupt", "1", "--seed", "404"}, true, {}});
  CHECK_TRUE(rig.reach_run(20000));
  const std::uint64_t t0 = mono_us();
  rig.toggle_impairment();
  const ModeEvent f = rig.wait_mode(t0, [](const ModeEvent& e) { return e.mode == "FAULT"; }, 1500);
  rig.toggle_impairment();
  CHECK_TRUE(f.t_us != 0);

  protocol::UdpConfig uc;  // reaches safety_mcu through the relay, as the host would
  uc.bind_port = 0;
  uc.peer_port = static_cast<std::uint16_t>(rig.proxy_port());
  FrameSender other(uc, test_key(), 1'000'000);
  for (int i = 0; i < 30; ++i) {  // 1.5 s with the genuine host sending good frames as well
    protocol::SafetyStatus claim;
    claim.mode = protocol::SafetyMode::kRun;
    claim.speed_override_pct = 100;
    CHECK(other.send(claim, 42));
    protocol::Heartbeat hb;
    hb.counter = static_cast<std::uint32_t>(i);
    hb.sender_state = 0;
    CHECK(other.send(hb, 0x5EED + static_cast<std::uint64_t>(i)));
    sleep_ms(50);
  }
  for (const ModeEvent& e : rig.modes()) {
    if (e.t_us > f.t_us) CHECK_EQUAL_TEXT(std::string("FAULT"), e.mode, "left FAULT unreset");
  }
  CHECK_EQUAL(std::string("FAULT"), rig.mode_now());
  const std::uint64_t t1 = mono_us();
  rig.local_reset();
  const ModeEvent s = rig.wait_mode(t1, [](const ModeEvent& e) { return e.mode != "FAULT"; }, 1000);
  CHECK_TRUE_TEXT(s.t_us != 0, "the local reset did not clear the FAULT");
  CHECK_EQUAL(std::string("STOP"), s.mode);  // then the hold time in STOP
  CHECK_TRUE(rig.reach_run(5000));
  CHECK_TRUE(rig.robot_released());
}
