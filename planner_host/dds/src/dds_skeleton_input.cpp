#include "hybridcell/dds_input/dds_skeleton_input.hpp"

#include <stdexcept>

#include "hybridcell/dds/clock_topic.hpp"
#include "hybridcell/dds/time_msg.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/protocol/clock.hpp"

namespace hybridcell::dds_input {

struct DdsSkeletonInput::Impl {
  explicit Impl(std::uint32_t domain) : participant(domain) {}
  dds::Participant participant;
  std::vector<dds_entity_t> readers;
  std::vector<std::uint32_t> alive_writers;  // per reader, the last liveliness status
  dds_entity_t clock_request = 0;
  std::vector<dds_entity_t> clock_replies;  // per sensor
  std::vector<ClockEstimator> clocks;       // per sensor
  std::uint32_t clock_seq = 0;
  std::uint64_t next_clock_us = 0;
  // Wakes the thread as soon as any reader holds a sample: frames go on at once and a clock
  // reply's t4 is taken on arrival, not up to a poll period late (that would bias the offset).
  dds_entity_t waitset = 0;
  hw::SkeletonUdpSender forward;
};

const char* to_string(SensorHealth h) {
  switch (h) {
    case SensorHealth::kWaiting:
      return "waiting";
    case SensorHealth::kAlive:
      return "alive";
    case SensorHealth::kDeadlineMissed:
      return "deadline_missed";
    case SensorHealth::kLivelinessLost:
      return "liveliness_lost";
  }
  return "?";
}

DdsSkeletonInput::DdsSkeletonInput(DdsSkeletonInputConfig config, HealthObserver on_health)
    : config_(std::move(config)), on_health_(std::move(on_health)) {
  for (const std::uint16_t id : config_.sensors) {
    if (id < 1 || id > 16)
      throw std::runtime_error("dds input: sensor id " + std::to_string(id) + " not in 1..16");
    DdsSensorStatus s;
    s.sensor_id = id;
    status_.push_back(s);
  }
}

DdsSkeletonInput::~DdsSkeletonInput() { stop(); }

void DdsSkeletonInput::start() {
  if (thread_.joinable()) return;
  auto impl = std::make_unique<Impl>(config_.domain_id);
  for (const std::uint16_t id : config_.sensors) {
    const dds_entity_t topic = dds::create_skeleton_topic(impl->participant.handle(), id);
    impl->readers.push_back(
        dds::create_skeleton_reader(impl->participant.handle(), topic, config_.qos));
    impl->alive_writers.push_back(0);
    impl->clock_replies.push_back(dds::create_clock_reply_reader(impl->participant.handle(), id));
    impl->clocks.emplace_back(config_.clock);
  }
  impl->clock_request = dds::create_clock_request_writer(impl->participant.handle());
  impl->waitset = dds::check(dds_create_waitset(impl->participant.handle()), "dds_create_waitset");
  for (std::size_t i = 0; i < impl->readers.size(); ++i) {
    for (const dds_entity_t r : {impl->readers[i], impl->clock_replies[i]}) {
      const dds_entity_t cond =
          dds::check(dds_create_readcondition(r, DDS_ANY_STATE), "dds_create_readcondition");
      dds::check(dds_waitset_attach(impl->waitset, cond, 0), "dds_waitset_attach");
    }
  }
  if (impl->forward.open(config_.forward_address, config_.forward_port) != hw::StreamStatus::kOk) {
    throw std::runtime_error("dds input: cannot open the forward socket to " +
                             config_.forward_address + ":" + std::to_string(config_.forward_port));
  }
  impl_ = std::move(impl);
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void DdsSkeletonInput::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  impl_.reset();
}

std::vector<DdsSensorStatus> DdsSkeletonInput::status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

void DdsSkeletonInput::set_health(std::size_t i, SensorHealth h, std::uint64_t now_us) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_[i].health == h) return;
    status_[i].health = h;
  }
  if (on_health_) on_health_(status_[i].sensor_id, h, now_us);
}

void DdsSkeletonInput::poll_reader(std::size_t i, std::uint64_t now_us) {
  constexpr std::size_t kBatch = 8;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  const dds_entity_t reader = impl_->readers[i];
  const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);  // loaned samples
  if (n <= 0) return;
  // Invalid-data samples only announce an instance change (a writer unregistered or gone):
  // they are no sign of life.
  bool any_data = false;
  for (dds_return_t k = 0; k < n; ++k) {
    if (!infos[k].valid_data) continue;
    any_data = true;
    const auto& sample = *static_cast<const dds::SkeletonSample*>(samples[k]);
    std::uint64_t capture_us = dds::stamp_us(sample);
    const ClockVerdict v = config_.correct_clocks
                               ? impl_->clocks[i].to_host(capture_us, now_us, &capture_us)
                               : ClockVerdict::kOk;
    hw::SkeletonFrame frame;
    const bool ok = v == ClockVerdict::kOk &&
                    dds::from_sample(sample, status_[i].sensor_id, capture_us, &frame) ==
                        dds::SampleCheck::kOk &&
                    impl_->forward.send(frame) == hw::StreamStatus::kOk;
    std::lock_guard<std::mutex> lock(mutex_);
    if (v != ClockVerdict::kOk) ++status_[i].clock_refused;
    if (ok) {
      ++status_[i].frames;
      status_[i].last_frame_us = now_us;
    } else {
      ++status_[i].refused;
    }
  }
  (void)dds_return_loan(reader, samples, n);
  if (any_data) set_health(i, SensorHealth::kAlive, now_us);
}

void DdsSkeletonInput::poll_health(std::size_t i, std::uint64_t now_us) {
  const dds_entity_t reader = impl_->readers[i];
  dds_requested_deadline_missed_status_t deadline{};
  if (dds_get_requested_deadline_missed_status(reader, &deadline) == DDS_RETCODE_OK &&
      deadline.total_count_change > 0) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++status_[i].deadline_missed;
    }
    // A lost writer outranks a late one: keep the worse state.
    if (status_[i].health != SensorHealth::kLivelinessLost)
      set_health(i, SensorHealth::kDeadlineMissed, now_us);
  }
  dds_liveliness_changed_status_t live{};
  if (dds_get_liveliness_changed_status(reader, &live) == DDS_RETCODE_OK) {
    if (live.alive_count == 0 && impl_->alive_writers[i] > 0) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++status_[i].liveliness_lost;
      }
      set_health(i, SensorHealth::kLivelinessLost, now_us);
    }
    impl_->alive_writers[i] = live.alive_count;
  }
}

void DdsSkeletonInput::send_clock_request(std::uint64_t now_us) {
  char frame_id[] = "host";
  dds::ClockRequest rq{};
  rq.seq = ++impl_->clock_seq;
  rq.header.frame_id = frame_id;
  rq.header.stamp = dds::to_time_msg(protocol::monotonic_us());  // t1, as late as possible
  (void)dds_write(impl_->clock_request, &rq);
  impl_->next_clock_us = now_us + static_cast<std::uint64_t>(config_.clock_period_s * 1e6);
}

void DdsSkeletonInput::poll_clock(std::size_t i, std::uint64_t now_us) {
  constexpr std::size_t kBatch = 8;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  const dds_entity_t reader = impl_->clock_replies[i];
  const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
  if (n <= 0) return;
  const std::uint64_t t4 = protocol::monotonic_us();
  for (dds_return_t k = 0; k < n; ++k) {
    if (!infos[k].valid_data) continue;
    const auto& r = *static_cast<const dds::ClockReply*>(samples[k]);
    if (r.sensor_id != status_[i].sensor_id) continue;
    if (!impl_->clocks[i].add(dds::from_time_msg(r.request_stamp),
                              dds::from_time_msg(r.receive_stamp),
                              dds::from_time_msg(r.header.stamp), t4)) {
      continue;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    ++status_[i].clock_exchanges;
    status_[i].clock = impl_->clocks[i].estimate(now_us);
  }
  (void)dds_return_loan(reader, samples, n);
}

void DdsSkeletonInput::run() {
  const auto period = static_cast<dds_duration_t>(config_.poll_period_s * 1e9);
  while (!stop_) {
    (void)dds_waitset_wait(impl_->waitset, nullptr, 0, period);
    const std::uint64_t now_us = protocol::monotonic_us();
    if (now_us >= impl_->next_clock_us) send_clock_request(now_us);
    for (std::size_t i = 0; i < impl_->readers.size(); ++i) {
      poll_clock(i, now_us);
      poll_reader(i, now_us);
      poll_health(i, now_us);
    }
  }
}

}  // namespace hybridcell::dds_input
