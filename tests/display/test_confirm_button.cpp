// The physical "Done" button: ConfirmButton against a Modbus TCP I/O module (a libmodbus server
// the test starts, modbus_io_module.hpp) whose discrete input the test switches.
#include <chrono>
#include <memory>
#include <stdexcept>
#include <thread>

#include "hybridcell/display/confirm_button.hpp"
#include "modbus_io_module.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
using test::ModbusIoModule;
using namespace std::chrono_literals;

namespace {

// Polls `done` every 10 ms for up to 10 s (generous: the machine may be loaded).
template <typename F>
bool eventually(F done) {
  for (int i = 0; i < 1000; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

ConfirmButtonConfig config_for(std::uint16_t port, int input = 2) {
  ConfirmButtonConfig c;
  c.host = "127.0.0.1";
  c.port = port;
  c.discrete_input = input;
  c.poll_period_s = 0.01;
  c.reconnect_period_s = 0.1;
  c.log = [](std::string_view) {};
  return c;
}

}  // namespace

TEST_GROUP(ConfirmButton) {
  std::unique_ptr<ModbusIoModule> module;
  std::unique_ptr<ConfirmButton> button;
  void setup() override { module = std::make_unique<ModbusIoModule>(); }
  void teardown() override {
    button.reset();
    module.reset();
  }
  // Waits until the button has read the input `reads` more times (so it saw the current level).
  void let_it_read(std::uint64_t reads = 3) {
    const auto target = button->counters().reads + reads;
    CHECK_TRUE(eventually([&] { return button->counters().reads >= target; }));
  }
  void start(const ConfirmButtonConfig& c, std::uint64_t reads = 3) {
    button = std::make_unique<ConfirmButton>(c);
    CHECK_TRUE(eventually([&] { return button->counters().connected; }));
    let_it_read(reads);
  }
  // Releases the button until it is seen released, presses it, and waits for press number `n`.
  void release_and_press(std::uint64_t n) {
    module->set_input(2, false);
    let_it_read();
    module->set_input(2, true);
    CHECK_TRUE(eventually([&] { return button->counters().presses == n; }));
  }
};

TEST(ConfirmButton, ReportsOnePressPerRisingEdgeOfTheInput) {
  start(config_for(module->port()));
  LONGS_EQUAL(0, button->counters().presses);
  module->set_input(2, true);
  CHECK_TRUE(eventually([&] { return button->counters().presses == 1; }));
  let_it_read(10);  // held down: still one press
  LONGS_EQUAL(1, button->counters().presses);
  release_and_press(2);
}

TEST(ConfirmButton, CallsOnPressForEachPress) {
  std::atomic<int> calls{0};
  auto c = config_for(module->port());
  c.on_press = [&calls] { ++calls; };
  start(c);
  module->set_input(2, true);
  CHECK_TRUE(eventually([&] { return calls == 1; }));
}

TEST(ConfirmButton, TakesAButtonAlreadyHeldWhenTheLinkComesUpForNoPress) {
  module->set_input(2, true);
  start(config_for(module->port()), 10);
  LONGS_EQUAL(0, button->counters().presses);
  release_and_press(1);
}

TEST(ConfirmButton, ReportsNothingWhileTheModuleIsDownAndResumesWhenItReturns) {
  const std::uint16_t port = module->port();
  module.reset();  // nobody listens on the port now
  button = std::make_unique<ConfirmButton>(config_for(port));
  CHECK_TRUE(eventually([&] { return button->counters().errors >= 2; }));
  CHECK_FALSE(button->counters().connected);
  module = std::make_unique<ModbusIoModule>(8, port);
  CHECK_TRUE(eventually([&] { return button->counters().connected; }));
  let_it_read();
  module->set_input(2, true);
  CHECK_TRUE(eventually([&] { return button->counters().presses == 1; }));
}

TEST(ConfirmButton, CountsAnInputTheModuleDoesNotHaveAsAnErrorNotAPress) {
  button = std::make_unique<ConfirmButton>(config_for(module->port(), 40));  // module has 8
  CHECK_TRUE(eventually([&] { return button->counters().errors >= 2; }));
  LONGS_EQUAL(0, button->counters().presses);
  LONGS_EQUAL(0, button->counters().reads);
}

TEST(ConfirmButton, RefusesAConfigThatCannotWork) {
  auto c = config_for(502);
  c.host.clear();
  CHECK_THROWS(std::invalid_argument, ConfirmButton{c});
  c = config_for(502);
  c.unit_id = 0;
  CHECK_THROWS(std::invalid_argument, ConfirmButton{c});
  c = config_for(502);
  c.poll_period_s = 0;
  CHECK_THROWS(std::invalid_argument, ConfirmButton{c});
}
