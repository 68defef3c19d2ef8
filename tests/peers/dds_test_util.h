// What the DDS tests of tests/peers share: a loopback-only transport on the
// test's own domain, and pose estimates stamped as a stage-3 sweep would.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "consensus/messages.h"
#include "peers/dds/dds_transport.h"

namespace cmap::peers::testing {

inline DdsOptions Loopback(int domain) {
  DdsOptions o;
  o.domain_id = domain;
  o.loopback_only = true;
  return o;
}

// Robot `robot` of the team {0, 1, 2} on `domain`; null (and a test
// failure) when the transport cannot be made.
inline std::unique_ptr<DdsTransport> Open(RobotId robot, int domain) {
  auto t = DdsTransport::Create(robot, {0, 1, 2}, Loopback(domain));
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return t.ok() ? std::move(t).value() : nullptr;
}

// Round 1, stage 3, sweep 2, incarnation 1.
inline consensus::Header RefineHeader(RobotId sender) {
  consensus::Header h;
  h.sender = sender;
  h.incarnation = 1;
  h.round = 1;
  h.phase = consensus::Phase::kRefine;
  h.sweep = 2;
  return h;
}

// `n` poses of `sender`, vertex i at (i, 0.5, -1).
inline consensus::PoseEstimates Estimates(RobotId sender, int n = 1) {
  consensus::PoseEstimates m{RefineHeader(sender), {}};
  for (int i = 0; i < n; ++i) {
    m.values.emplace_back(MakeKey(sender, i), Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0.5, -1.0)));
  }
  return m;
}

}  // namespace cmap::peers::testing
