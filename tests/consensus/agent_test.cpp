// Agent::Create and Agent::AddSeparator refuse the same separators, by the same check
// (issue 18: Create used to take a separator's information unchecked).
#include "consensus/agent.h"

#include <gtest/gtest.h>

#include <cmath>

#include "consensus/in_process_bus.h"

namespace cmap::consensus {
namespace {

// Robot 0 with two vertices and an odometry edge; `separator` joins a0 to b0 when given.
RobotSubgraph TwoPoses() {
  RobotSubgraph sub;
  sub.robot = 0;
  EXPECT_TRUE(sub.inner.AddPose(MakeKey(0, 0), Pose3()).ok());
  EXPECT_TRUE(sub.inner.AddPose(MakeKey(0, 1), Pose3(Eigen::Quaterniond::Identity(), {1, 0, 0})).ok());
  PoseConstraint odometry;
  odometry.from = MakeKey(0, 0);
  odometry.to = MakeKey(0, 1);
  odometry.T_from_to = Pose3(Eigen::Quaterniond::Identity(), {1, 0, 0});
  EXPECT_TRUE(sub.inner.AddConstraint(odometry).ok());
  return sub;
}

PoseConstraint Separator() {
  PoseConstraint c;
  c.from = MakeKey(0, 1);
  c.to = MakeKey(1, 0);
  c.T_from_to = Pose3(Eigen::Quaterniond::Identity(), {2, 0, 0});
  c.kind = ConstraintKind::kSeparator;
  return c;
}

// Create with `separator` in the subgraph, and AddSeparator on an agent made without it,
// both refuse it with a message containing `reason`.
void ExpectBothRefuse(const PoseConstraint& separator, const std::string& reason) {
  InProcessBus bus({0, 1});
  RobotSubgraph with = TwoPoses();
  with.separators.push_back(separator);
  auto created = Agent::Create(with, AgentOptions(), bus.Endpoint(0));
  ASSERT_FALSE(created.ok()) << "Create accepted a separator with " << reason;
  EXPECT_EQ(created.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(created.status().message().find(reason), std::string::npos) << created.status().message();

  auto agent = Agent::Create(TwoPoses(), AgentOptions(), bus.Endpoint(0));
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  const Status added = (*agent)->AddSeparator(separator);
  EXPECT_EQ(added.message(), created.status().message());
  EXPECT_TRUE((*agent)->problem().separators.empty());
}

TEST(Agent, CreateAcceptsAValidSeparator) {
  InProcessBus bus({0, 1});
  RobotSubgraph sub = TwoPoses();
  sub.separators.push_back(Separator());
  auto agent = Agent::Create(sub, AgentOptions(), bus.Endpoint(0));
  ASSERT_TRUE(agent.ok()) << agent.status().ToString();
  EXPECT_EQ((*agent)->problem().separators.size(), 1u);
}

TEST(Agent, CreateRefusesAnIndefiniteInformationAsAddSeparatorDoes) {
  PoseConstraint c = Separator();
  c.information(4, 4) = -1.0;
  ExpectBothRefuse(c, "positive definite");
}

TEST(Agent, CreateRefusesANonFiniteInformationAsAddSeparatorDoes) {
  PoseConstraint c = Separator();
  c.information(0, 0) = std::nan("");
  ExpectBothRefuse(c, "non-finite");
}

TEST(Agent, CreateRefusesANonFinitePoseAsAddSeparatorDoes) {
  PoseConstraint c = Separator();
  c.T_from_to.translation.x() = INFINITY;
  ExpectBothRefuse(c, "separator a1->b0");
}

TEST(Agent, CreateRefusesASeparatorOfNoOtherRobotAsAddSeparatorDoes) {
  PoseConstraint c = Separator();
  c.to = MakeKey(0, 0);  // both ends own
  ExpectBothRefuse(c, "must join one vertex of robot 0");
  c.to = kEnuBaseKey;
  ExpectBothRefuse(c, "unknown robot");
}

}  // namespace
}  // namespace cmap::consensus
