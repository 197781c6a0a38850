#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "digfleet/fleet/allocation.hpp"
#include "digfleet/fleet/dds.hpp"
#include "digfleet/fleet/types.hpp"

namespace digfleet::fleet {
namespace {

Candidate robot(const std::string& id, double x, double y, double yaw = 0.0) {
  return Candidate{id, {x, y, yaw}, 1.0, true, false, 0.0};
}

TEST(BidCost, IsDistanceOverSpeedPlusTurnsOverTurnRate) {
  AllocationConfig config;
  config.turn_rate = 2.0;
  // Facing +x, goal 4 m ahead facing +y: 4 s of driving, pi/2 of turning at the end.
  Candidate r = robot("r1", 0, 0, 0);
  r.max_speed = 2.0;
  EXPECT_NEAR(bid_cost(r, {4, 0, std::numbers::pi / 2}, config), 2.0 + (std::numbers::pi / 2) / 2.0,
              1e-12);
}

TEST(BidCost, BusyRobotPaysPenaltyAndRemainingTime) {
  AllocationConfig config;
  Candidate r = robot("r1", 0, 0, 0);
  const double free_cost = bid_cost(r, {3, 0, 0}, config);
  r.busy = true;
  r.remaining_s = 5.0;
  EXPECT_NEAR(bid_cost(r, {3, 0, 0}, config), free_cost + config.busy_penalty_s + 5.0, 1e-12);
}

TEST(PointedRobot, PicksTheRobotClosestToTheRay) {
  const std::vector<Candidate> robots = {robot("a", 5, 1), robot("b", 5, 0.2), robot("c", -5, 0)};
  EXPECT_EQ(pointed_robot({0, 0, 0}, 0.0, robots), std::optional<std::string>("b"));
}

TEST(PointedRobot, NoneOutsideTheTolerance) {
  const std::vector<Candidate> robots = {robot("a", 0, 5)};
  EXPECT_EQ(pointed_robot({0, 0, 0}, 0.0, robots), std::nullopt);
}

TEST(PointedRobot, IgnoresLostRobots) {
  std::vector<Candidate> robots = {robot("a", 5, 0), robot("b", 8, 0.5)};
  robots[0].alive = false;
  EXPECT_EQ(pointed_robot({0, 0, 0}, 0.0, robots), std::optional<std::string>("b"));
}

TEST(LowestBid, SkipsLostRobotsAndNonFiniteBids) {
  std::vector<Candidate> robots = {robot("a", 0, 0), robot("b", 0, 0), robot("c", 0, 0)};
  robots[0].alive = false;
  const std::vector<double> bids = {1.0, std::numeric_limits<double>::quiet_NaN(), 3.0};
  EXPECT_EQ(lowest_bid(bids, robots), std::optional<size_t>(2));
}

TEST(Validate, RejectsNanPoseNamingTheField) {
  RobotState s;
  s.robot_id = "r1";
  s.pose.x = std::numeric_limits<double>::quiet_NaN();
  const Status v = validate(s);
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.error().message, "robot state 'r1': pose is not finite");
}

TEST(Validate, RejectsBatteryOutOfRange) {
  RobotState s;
  s.robot_id = "r1";
  s.battery = 1.5;
  EXPECT_EQ(validate(s).error().message, "robot state 'r1': battery outside [0, 1]");
}

TEST(Validate, RejectsAssignmentWhosePathTimesDecrease) {
  Assignment a;
  a.robot_id = "r1";
  a.path.points = {{{0, 0, 0}, 1.0, 0.0}, {{1, 0, 0}, 0.5, 0.0}};
  EXPECT_EQ(validate(a).error().message, "assignment for 'r1': path times decrease");
}

TEST(Validate, RejectsCommandWithConfidenceAboveOne) {
  FleetCommand c;
  c.command.action = "approach";
  c.command.confidence = 1.2;
  EXPECT_EQ(validate(c).error().message, "command from 'user': confidence outside [0, 1]");
}

TEST(CycloneConfig, LoopbackUnicastByDefault) {
  const std::string xml = cyclone_config_xml(DdsConfig{});
  EXPECT_NE(xml.find("<NetworkInterface address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
}

TEST(CycloneConfig, InterfaceByNameWhenNotAnAddress) {
  DdsConfig config;
  config.interface = "eth0";
  EXPECT_NE(cyclone_config_xml(config).find("<NetworkInterface name=\"eth0\"/>"),
            std::string::npos);
}

TEST(Participant, RejectsDomainAbove232) {
  DdsConfig config;
  config.domain = 300;
  Result<Participant> p = Participant::create(config);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message, "--domain 300: must be 0..232");
}

TEST(Participant, SecurityWithMissingFilesNamesTheFile) {
  DdsConfig config;
  config.domain = 7;
  config.security.dir = "/nonexistent-pki";
  config.security.identity = "robot";
  Result<Participant> p = Participant::create(config);
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().message,
            "--security /nonexistent-pki: missing /nonexistent-pki/ca_cert.pem (run "
            "fleet/security/make-test-pki.sh)");
}

}  // namespace
}  // namespace digfleet::fleet
