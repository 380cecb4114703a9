#pragma once
// Names of the wires of the simulated world, so that mocks written apart connect to each other:
// the sim rig drives "rig.out<N>" from its output channel N and timestamps edges of "rig.in<N>" on
// its input channel N; a mock GPS drives "gps.pps"; a bench wires one to the other by naming the
// channel in the device's section (`led: {driver: rig, channel: 0}`).

#include <string>

namespace timerig::sim {

inline std::string rig_output_line(int channel) { return "rig.out" + std::to_string(channel); }
inline std::string rig_input_line(int channel) { return "rig.in" + std::to_string(channel); }
inline const std::string kGpsPpsLine = "gps.pps";

}  // namespace timerig::sim
