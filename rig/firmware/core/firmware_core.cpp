#include "rig/firmware/core/firmware_core.hpp"

namespace timerig::rig::firmware {

using protocol::ErrorCode;
using protocol::Frame;
using protocol::MsgType;

namespace {
constexpr uint32_t kReportBatch = 8;
}  // namespace

FirmwareCore::FirmwareCore(Hal& hal, FirmwareVersion version)
    : hal_(hal), version_(version), clock_(hal.counter_bits()), pulses_(hal, clock_) {}

void FirmwareCore::boot() {
  (void)now_ticks();
  send_identify(0);
}

void FirmwareCore::on_rx(const uint8_t* data, size_t length, uint32_t counter_at_arrival) {
  (void)now_ticks();  // keep the extension fresh so the arrival stamp extends correctly
  for (size_t i = 0; i < length; ++i) {
    switch (decoder_.push(data[i])) {
      case protocol::FrameDecoder::Result::pending:
        break;
      case protocol::FrameDecoder::Result::frame:
        handle(decoder_.frame(), counter_at_arrival);
        break;
      case protocol::FrameDecoder::Result::error:
        ++frames_rejected_;
        send_error(decoder_.frame().seq, static_cast<uint8_t>(decoder_.frame().type), decoder_.error());
        break;
    }
  }
}

void FirmwareCore::on_capture(uint8_t channel, uint8_t edge, uint32_t counter) {
  if (channel >= kMaxInputChannels || (input_edges_[channel] & edge) == 0) {
    return;  // capture of this edge is not enabled
  }
  edges_.push(CapturedEdge{counter, channel, edge});
}

void FirmwareCore::on_capture_lost(uint8_t channel, uint32_t count) {
  if (channel >= kMaxInputChannels || input_edges_[channel] == 0) {
    return;
  }
  // Only the capture interrupt writes it; the main loop reads it.
  __atomic_store_n(&capture_lost_, __atomic_load_n(&capture_lost_, __ATOMIC_RELAXED) + count, __ATOMIC_RELAXED);
}

void FirmwareCore::poll() {
  const uint64_t now = now_ticks();
  PulseScheduler::Report reports[kReportBatch];
  report_pulses(reports, pulses_.service(now, reports, kReportBatch));
  drain_edges();
}

void FirmwareCore::handle(const Frame& frame, uint32_t counter_at_arrival) {
  switch (frame.type) {
    case MsgType::hello: {
      protocol::Hello hello{};
      frame.get(hello);
      commands_.clear();  // a new session numbers its commands from the start
      send_identify(hello.nonce);
      break;
    }
    case MsgType::timesync_request:
      handle_timesync(frame, counter_at_arrival);
      break;
    case MsgType::schedule_pulse:
    case MsgType::configure_input:
    case MsgType::set_counter:
      handle_command(frame);
      break;
    case MsgType::status_request:
      send_status();
      break;
    default:
      // A rig -> host message sent to the rig: well-formed, but not ours to answer.
      ++frames_rejected_;
      send_error(frame.seq, static_cast<uint8_t>(frame.type), ErrorCode::unknown_type,
                 static_cast<uint8_t>(frame.type));
      break;
  }
}

void FirmwareCore::handle_timesync(const Frame& frame, uint32_t counter_at_arrival) {
  protocol::TimesyncRequest request{};
  frame.get(request);
  protocol::TimesyncResponse response{};
  response.t1_ns = request.t1_ns;
  response.t2_ticks = clock_.extend(counter_at_arrival);
  response.boot_counter = hal_.boot_counter();
  // T3 as late as possible: the only work left after this read is encoding ~40 bytes.
  response.t3_ticks = now_ticks();
  send(response);
}

void FirmwareCore::handle_command(const Frame& frame) {
  Outcome outcome;
  if (commands_.find(frame, outcome)) {
    ++commands_repeated_;
    send_outcome(frame, outcome);
    return;
  }
  PulseScheduler::Report cancelled[kMaxOutputChannels * kPulsesPerChannel];
  uint32_t cancelled_count = 0;
  switch (frame.type) {
    case MsgType::schedule_pulse:
      outcome = schedule(frame);
      break;
    case MsgType::configure_input:
      outcome = configure_input(frame);
      break;
    default:
      outcome = set_counter(frame, cancelled, cancelled_count);
      break;
  }
  commands_.remember(frame, outcome);
  send_outcome(frame, outcome);
  if (frame.type == MsgType::schedule_pulse) {
    // Arm right away when the channel is idle, so a pulse requested just ahead of time is not late.
    PulseScheduler::Report reports[kReportBatch];
    report_pulses(reports, pulses_.service(now_ticks(), reports, kReportBatch));
  }
  report_pulses(cancelled, cancelled_count);
}

FirmwareCore::Outcome FirmwareCore::schedule(const Frame& frame) {
  protocol::SchedulePulse request{};
  frame.get(request);
  if (request.polarity > static_cast<uint8_t>(protocol::Polarity::active_low)) {
    return {ErrorCode::bad_argument, request.polarity};
  }
  PulseScheduler::Pulse pulse;
  pulse.id = request.pulse_id;
  pulse.at = request.at_ticks;
  pulse.width = request.width_ticks;
  pulse.active_low = request.polarity == static_cast<uint8_t>(protocol::Polarity::active_low);
  const ErrorCode result = pulses_.schedule(request.channel, pulse);
  return {result, result == ErrorCode::none ? 0U : request.channel};
}

FirmwareCore::Outcome FirmwareCore::configure_input(const Frame& frame) {
  protocol::ConfigureInput request{};
  frame.get(request);
  if (request.channel >= hal_.input_channels() || request.channel >= kMaxInputChannels) {
    return {ErrorCode::bad_channel, request.channel};
  }
  if ((request.edges & ~protocol::kEdgesBoth) != 0) {
    return {ErrorCode::bad_argument, request.edges};
  }
  input_edges_[request.channel] = request.edges;
  hal_.configure_capture(request.channel, request.edges);
  return {};
}

FirmwareCore::Outcome FirmwareCore::set_counter(const Frame& frame, PulseScheduler::Report* cancelled,
                                                uint32_t& cancelled_count) {
  protocol::SetCounter request{};
  frame.get(request);
  // Pulses and edges stamped on the old count would land at nonsense times on the new one.
  cancelled_count = pulses_.cancel_all(cancelled, kMaxOutputChannels * kPulsesPerChannel);
  edges_.clear();
  const uint32_t raw = clock_.raw_of(request.ticks);
  hal_.set_counter(raw);
  clock_.set(request.ticks, raw);
  return {};
}

void FirmwareCore::send_identify(uint32_t nonce) {
  protocol::Identify id{};
  hal_.serial(id.serial);
  id.nonce = nonce;
  id.timer_hz = hal_.timer_hz();
  id.boot_counter = hal_.boot_counter();
  id.fw_major = version_.major;
  id.fw_minor = version_.minor;
  id.fw_patch = version_.patch;
  id.counter_bits = hal_.counter_bits();
  id.output_channels = hal_.output_channels() < kMaxOutputChannels ? hal_.output_channels() : kMaxOutputChannels;
  id.input_channels = hal_.input_channels() < kMaxInputChannels ? hal_.input_channels() : kMaxInputChannels;
  id.edge_log_capacity = static_cast<uint16_t>(kEdgeLogCapacity);
  id.clock_source = static_cast<uint8_t>(hal_.clock_source());
  id.now_ticks = now_ticks();
  send(id);
}

void FirmwareCore::send_status() {
  protocol::Status status{};
  status.now_ticks = now_ticks();
  status.boot_counter = hal_.boot_counter();
  status.edges_dropped = edges_dropped();
  status.frames_rejected = frames_rejected_;
  status.pulses_late = pulses_.late_count();
  status.pulses_pending = pulses_.pending();
  status.edges_pending = static_cast<uint16_t>(edges_.size());
  status.capture_lost = capture_lost();
  status.commands_repeated = commands_repeated_;
  status.clock_source = static_cast<uint8_t>(hal_.clock_source());
  send(status);
}

void FirmwareCore::send_outcome(const Frame& request, Outcome outcome) {
  if (outcome.code != ErrorCode::none) {
    send_error(request.seq, static_cast<uint8_t>(request.type), outcome.code, outcome.detail);
    return;
  }
  protocol::Ack ack{};
  ack.request_seq = request.seq;
  ack.request_type = static_cast<uint8_t>(request.type);
  send(ack);
}

void FirmwareCore::send_error(uint16_t seq, uint8_t type, ErrorCode code, uint32_t detail) {
  protocol::Error error{};
  error.request_seq = seq;
  error.request_type = type;
  error.code = static_cast<uint8_t>(code);
  error.detail = detail;
  send(error);
}

void FirmwareCore::report_pulses(const PulseScheduler::Report* reports, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) {
    send(reports[i]);
  }
}

void FirmwareCore::drain_edges() {
  CapturedEdge edge{};
  while (edges_.pop(edge)) {
    protocol::EdgeEvent event{};
    event.stamp_ticks = clock_.extend(edge.raw);
    event.dropped = edges_dropped();
    event.edge_seq = edge_seq_++;
    event.channel = edge.channel;
    event.edge = edge.edge;
    send(event);
  }
}

}  // namespace timerig::rig::firmware
