// A simulated dataset for a test that cannot go on without one.
#pragma once

#include <gtest/gtest.h>

#include <utility>

#include "tcpcal/sim/simulation.h"

namespace tcpcal::testing {

// Simulate(options), failing the test (with the status) when it does not succeed.
inline SimulatedDataset SimulateOrDie(const SimulationOptions& options) {
  StatusOr<SimulatedDataset> ds = Simulate(options);
  EXPECT_TRUE(ds.ok()) << ds.status().ToString();
  return std::move(ds).value();
}

}  // namespace tcpcal::testing
