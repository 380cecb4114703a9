#pragma once
// The simulated message pipeline on the simulated clock (mock_pipeline_config.hpp says what it is
// made of): messages measured at a fixed rate pass through the stages, then queue for a single
// shared link that competing traffic also uses under `--conditions loaded`. The sink sees each
// message's measure and publish times, as an adapter would; the truth stays in here.

#include <cstdint>
#include <memory>
#include <optional>

#include "core/sim/sim_world.hpp"
#include "drivers/pipeline/message_pipeline.hpp"
#include "drivers/pipeline/mock/mock_pipeline_config.hpp"

namespace timerig::drivers::pipeline {

class MockLatencyPipeline final : public MessagePipeline {
 public:
  MockLatencyPipeline(sim::SimWorld& world, PipelineConfig config);

  [[nodiscard]] std::string source() const override { return "pipeline"; }
  [[nodiscard]] std::string camera_model() const override { return config_.camera_model; }
  [[nodiscard]] double rate_hz() const override { return config_.rate_hz; }
  /// Schedules measurements from now until `until` (and traffic over the same span); stages leak
  /// and stalls count from now.
  void start(HostTime until, Sink sink, const std::optional<LinkTraffic>& traffic) override;
  void stop() override;
  /// Longer than any stage a bench declares takes.
  [[nodiscard]] Duration in_flight_grace() const override { return seconds(2); }
  [[nodiscard]] PipelineCounters counters() const override {
    return {messages_ - dropped_, dropped_, traffic_messages_};
  }
  [[nodiscard]] nlohmann::json stages() const override;
  [[nodiscard]] nlohmann::json details() const override { return nullptr; }
  [[nodiscard]] std::string summary() const override { return {}; }

  /// Messages measured (published or dropped).
  [[nodiscard]] std::uint64_t messages() const { return messages_; }
  [[nodiscard]] const PipelineConfig& config() const { return config_; }

 private:
  void measure_next();
  void traffic_next();
  void enter_link(HostTime measured);
  [[nodiscard]] Duration stage_latency(const PipelineStage& s);

  sim::SimWorld& world_;
  PipelineConfig config_;
  std::optional<LinkTraffic> traffic_;
  Sink sink_;
  sim::Rng rng_;
  sim::Rng traffic_rng_;
  sim::Rng drop_rng_;
  bool started_once_ = false;
  /// Events already scheduled check this, so nothing reaches the sink after stop().
  std::shared_ptr<bool> running_ = std::make_shared<bool>(false);
  SimTime started_{};
  SimTime until_{};
  SimTime link_free_{};
  std::uint64_t messages_ = 0;
  std::uint64_t traffic_messages_ = 0;
  std::uint64_t dropped_ = 0;
};

/// The bench's simulated pipeline (pipeline_from_bench) on `world`.
std::unique_ptr<MessagePipeline> open_mock_pipeline(sim::SimWorld& world, const config::Bench& bench);

}  // namespace timerig::drivers::pipeline
