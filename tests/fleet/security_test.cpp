// DDS Security with Debian's plugins (libdds_security_{auth,ac,crypto}.so): a robot process
// without an identity, or with one from a foreign CA, is never heard by an authenticated
// participant; a robot identity may not publish commands.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "child_process.hpp"
#include "digfleet/fleet/endpoints.hpp"

namespace digfleet::fleet {
namespace {

using Clock = std::chrono::steady_clock;

class Security : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pki() = std::filesystem::temp_directory_path() / ("digfleet-pki-" + std::to_string(::getpid()));
    const std::string cmd =
        std::string("sh ") + DIGFLEET_PKI_SCRIPT + " " + pki().string() + " > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  static std::filesystem::path& pki() {
    static std::filesystem::path dir;
    return dir;
  }
  DdsConfig secure(const std::string& identity, const std::filesystem::path& dir) {
    DdsConfig dds;
    dds.domain = domain;
    dds.partition = "secure";
    dds.security.dir = dir;
    dds.security.identity = identity;
    return dds;
  }
  std::uint32_t domain = 40 + static_cast<std::uint32_t>((::getpid() + 75) % 150);
};

TEST_F(Security, RobotIdentityCannotPublishCommands) {
  Result<Participant> robot = Participant::create(secure("robot", pki()));
  ASSERT_TRUE(robot.ok()) << robot.error().message;
  FleetWriter writer(robot.value());
  FleetCommand c;
  c.command.action = "stop";
  const Status s = writer.write(c);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "dds_create_topic(rt/digfleet/command): Not Allowed By Security");
  RobotState state;
  state.robot_id = "r1";
  EXPECT_TRUE(writer.write(state).ok()) << "a robot may publish its state";
}

TEST_F(Security, OperatorIdentityMayPublishCommands) {
  Result<Participant> op = Participant::create(secure("operator", pki()));
  ASSERT_TRUE(op.ok()) << op.error().message;
  FleetWriter writer(op.value());
  FleetCommand c;
  c.command.action = "stop";
  EXPECT_TRUE(writer.write(c).ok());
}

TEST_F(Security, UnauthenticatedAndForeignParticipantsAreNotHeard) {
  Result<Participant> coordinator = Participant::create(secure("coordinator", pki()));
  ASSERT_TRUE(coordinator.ok()) << coordinator.error().message;
  auto monitor = std::move(FleetMonitor::create(coordinator.value()).value());
  const std::string log_dir = std::filesystem::temp_directory_path().string();
  const auto robot = [&](const std::string& id, const std::string& security) {
    std::vector<std::string> args = {DIGFLEET_FLEET_NODE,
                                     "robot",
                                     "--domain",
                                     std::to_string(domain),
                                     "--partition",
                                     "secure",
                                     "--id",
                                     id,
                                     "--pose",
                                     "3,3,0"};
    if (!security.empty()) args.insert(args.end(), {"--security", security});
    return std::make_unique<testing::ChildProcess>(args, log_dir + "/digfleet-sec-" + id + ".log");
  };
  auto trusted = robot("trusted", pki().string());
  auto anonymous = robot("anonymous", "");
  auto foreign = robot("foreign", (pki() / "rogue").string());
  std::set<std::string> heard;
  const auto end = Clock::now() + std::chrono::seconds(20);
  // Wait for the trusted robot, then listen 3 s more for the others.
  std::optional<Clock::time_point> trusted_at;
  while (Clock::now() < end &&
         (!trusted_at || Clock::now() < *trusted_at + std::chrono::seconds(3))) {
    for (const RobotState& s : monitor->take_states()) heard.insert(s.robot_id);
    if (!trusted_at && heard.count("trusted")) trusted_at = Clock::now();
    monitor->wait(0.05);
  }
  EXPECT_EQ(heard, (std::set<std::string>{"trusted"}));
}

}  // namespace
}  // namespace digfleet::fleet
