// kuka_sim: a process-sized stand-in for the KR C4 controller. It serves the Modbus map
// (libmodbus server, up to max_modbus_clients at once), sends and receives the CAN frames on a
// SocketCAN interface, accepts motion jobs on the XML channel, and runs ControllerModel at the
// controller cycle. Faults are injected on request (in-process with inject(), or with a
// <Fault .../> message on the motion channel) for the reliability tests.
//
// Threads: one controller cycle thread (absolute deadlines), one Modbus server thread, one CAN
// receive thread (if can_interface is set), one motion-channel thread. All public functions
// are thread-safe. Ports 0 pick free ports (see modbus_port()/motion_port() after start()).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/sim/controller_model.hpp"
#include "hybridcell/sim/eki_config.hpp"

struct _modbus;
struct _modbus_mapping_t;

namespace hybridcell::sim {

// KukaSimConfig::motion_port: take INTERNAL/PORT of the EthernetKRL file.
inline constexpr int kMotionPortFromEki = -2;

struct KukaSimConfig {
  ControllerConfig controller;
  std::string modbus_address = "127.0.0.1";
  int modbus_port = 1502;  // -1: no Modbus server
  int max_modbus_clients = 8;
  // The only address whose Modbus clients may write the command block (safety_mcu's); others
  // may read the state (diagnostics) and get exception 01 for any write. "any": no restriction.
  std::string command_peer = "127.0.0.1";
  int modbus_unit_id = 1;  // requests for any other unit are not answered
  std::string can_interface;                 // empty: no CAN
  // The motion channel's EthernetKRL file, the one the KR C4 loads (kuka/EthernetKRL/): its
  // port, its BUFFSIZE (longest message) and BUFFERING (most points a job) limits, and its
  // element paths, which must declare every field the codec uses (check_codec_paths), else
  // start() fails naming the file and the element.
  std::string eki_config_file = default_eki_config_file();
  int motion_port = kMotionPortFromEki;  // -1: no motion channel; 0: a free port
  // A client whose queued output has not drained for this long, or has grown past
  // motion_max_pending_bytes, is dropped; the others are never made to wait for it.
  double motion_send_timeout_s = 1.0;
  std::size_t motion_max_pending_bytes = std::size_t{1} << 20;
  int motion_socket_buffer_bytes = 0;        // > 0: SO_SNDBUF of each client socket (tests)
  std::string log_path;                      // empty: stdout; "-": no log
  // Per-cycle trace for verify_safety (format: sim/verify/include/hybridcell/verify/kuka_trace.hpp):
  // CLOCK_MONOTONIC time, q, qd, requested stop category, stop state, drives. Empty: none.
  // Written from the cycle thread: one ~170-byte fprintf a cycle into a 1 MiB stdio buffer, so
  // the cycle makes a write() call about every 6000 cycles; closed (flushed) by stop().
  std::string trace_path;
  double log_period_s = 0.5;  // periodic state line (plus one on every stop-state change)
  // The X11 safe stop input, simulated: a value file safety_mcu's hardwired_stop_file writes
  // ("0" = open circuit = STOP 0, "1" = closed). Read every cycle; a file that does not exist
  // (yet) counts as closed, a simulation shortcut (a real open circuit is a stop). Empty: none.
  std::string x11_file;
  // While a job runs, its status with the measured joint positions goes to every motion client
  // this often (like a controller's cyclic position report), besides every state change: the
  // host follows the robot's progress along its plan from it.
  double motion_status_period_s = 0.02;
  int rt_priority = 0;        // > 0: SCHED_FIFO for the bus and cycle threads (a real
                              // controller's bus stack is real-time); refusal is logged
};

enum class Fault : std::uint8_t {
  kNone,
  kStall,
  kSlow,
  kWrongCrc,
  kDisconnect,
  kFreeze,
  kCounterJump,
  kBusOff,
  // Controller behaviour (ControllerModel's BehaviourFault, controller_model.hpp).
  kIgnoreStop2,
  kNoBrake,
  kSlowBrake,
  kQdZero,
  kFreezeState,
  kIgnoreOverride
};
// Parses "stall", "slow", ..., "ignore_stop2", "no_brake", "slow_brake", "qd_zero",
// "freeze_state", "ignore_override", "none"; false for an unknown name.
bool parse_fault(const std::string& name, Fault* out);
const char* to_string(Fault f);

class KukaSim {
 public:
  using Clock = std::chrono::steady_clock;
  // Called from the server threads each time a valid command block arrives (before it is
  // applied), with the arrival time. For benchmarks; must be quick.
  using CommandObserver = std::function<void(const safety::StopCommand&, Clock::time_point)>;

  KukaSim(const KukaSimConfig& config, const safety::RobotModel& robot);
  ~KukaSim();
  KukaSim(const KukaSim&) = delete;
  KukaSim& operator=(const KukaSim&) = delete;

  void set_observer(CommandObserver observer) { observer_ = std::move(observer); }
  // Opens the sockets and starts the threads. False with `*error` naming what failed.
  [[nodiscard]] bool start(std::string* error);
  void stop();

  int modbus_port() const { return modbus_port_; }
  int motion_port() const { return motion_port_; }

  // kSlow: `ms` is the added response delay, until kNone. Others: `ms` is how long the fault
  // lasts (0 = until kNone); kCounterJump and kBusOff act once. A bus fault and a behaviour
  // fault (kIgnoreStop2 ... kIgnoreOverride) can be active together, one of each kind at a time;
  // kNone clears both.
  void inject(Fault fault, std::uint32_t ms);
  // The state as published (behaviour faults applied; bus faults act on the wire only).
  hw::ControllerReport report() const;
  BehaviourFault behaviour_fault() const;
  hw::MotionStatus submit(const hw::MotionJob& job);
  std::uint64_t commands_received() const { return commands_.load(); }
  std::uint64_t bad_commands() const { return bad_commands_.load(); }
  // Modbus writes refused because the client is not the command peer.
  std::uint64_t rejected_writes() const { return rejected_writes_.load(); }
  // Motion clients dropped because they did not read their status lines in time.
  std::uint64_t slow_motion_clients_dropped() const { return slow_motion_clients_dropped_.load(); }

 private:
  struct ActiveFault {
    Fault kind = Fault::kNone;
    std::uint32_t ms = 0;
    Clock::time_point until{};
  };
  ActiveFault fault_now() const;
  void accept_command(const safety::StopCommand& cmd, bool valid);
  void cycle_loop();
  bool x11_input_open() const;  // config_.x11_file reads "0"
  void log_line(const hw::ControllerReport& r, const char* why);
  void late_line(Clock::time_point now, Clock::duration late);  // "event=late": a delayed cycle
  void trace_line(const hw::ControllerReport& r, int requested, Clock::time_point now);

  bool start_modbus(std::string* error);
  void modbus_loop();
  void publish_modbus(const hw::ControllerReport& r, bool wrong_crc);
  bool start_can(std::string* error);
  void can_loop();
  void publish_can(const hw::ControllerReport& r, bool wrong_crc);
  void send_can_error(std::uint32_t err_bits);
  void close_modbus();
  void close_can();
  void close_motion();
  static constexpr std::uint32_t kCanErrBusOff = 0x40;      // CAN_ERR_BUSOFF
  static constexpr std::uint32_t kCanErrRestarted = 0x100;  // CAN_ERR_RESTARTED
  bool start_motion(std::string* error);
  void motion_loop();
  // The reply to one line from a motion client; none for a fault request.
  std::optional<hw::MotionStatus> answer(const std::string& line);

  KukaSimConfig config_;
  mutable std::mutex model_mutex_;
  ControllerModel model_;
  CommandObserver observer_;
  std::atomic<bool> running_{false};
  std::vector<std::thread> threads_;
  std::FILE* log_ = nullptr;
  std::FILE* trace_ = nullptr;
  safety::StopState logged_stop_ = safety::StopState::kNone;
  Clock::time_point start_time_{};

  mutable std::mutex fault_mutex_;
  ActiveFault fault_;
  std::atomic<int> counter_jumps_pending_{0};
  std::atomic<int> bus_off_pending_{0};
  std::int64_t heartbeat_offset_ = 0;
  bool frozen_valid_ = false;
  hw::ControllerReport frozen_;

  // Modbus
  std::mutex mapping_mutex_;
  _modbus* mb_ctx_ = nullptr;
  _modbus_mapping_t* mapping_ = nullptr;
  int mb_listen_ = -1;
  int modbus_port_ = -1;
  std::atomic<bool> drop_modbus_clients_{false};

  // CAN
  int can_fd_ = -1;
  std::uint8_t can_tx_counter_ = 0;
  Clock::time_point can_restart_at_ = Clock::time_point::max();
  bool have_can_rx_counter_ = false;
  std::uint8_t can_rx_counter_ = 0;

  // Motion channel
  int motion_listen_ = -1;
  int motion_port_ = -1;
  std::mutex events_mutex_;
  std::vector<hw::MotionStatus> pending_events_;
  EkiConfig eki_;
  std::atomic<std::uint64_t> slow_motion_clients_dropped_{0};

  std::atomic<std::uint64_t> commands_{0};
  std::atomic<std::uint64_t> bad_commands_{0};
  std::atomic<std::uint64_t> rejected_writes_{0};
};

}  // namespace hybridcell::sim
