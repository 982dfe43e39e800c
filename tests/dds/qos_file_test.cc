// Which QoS file a Participant would load (ResolveQosFile).
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/dds/participant.h"

namespace airdrop::dds {
namespace {

class ResolveQosFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE")) {
      saved_ = env;
    }
    unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  }
  void TearDown() override {
    if (saved_) {
      setenv("FASTRTPS_DEFAULT_PROFILES_FILE", saved_->c_str(), 1);
    } else {
      unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
    }
  }
  std::optional<std::string> saved_;
};

TEST_F(ResolveQosFileTest, ExplicitPathWins) {
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", AIRDROP_TEST_QOS_FILE, 1);
  EXPECT_EQ(ResolveQosFile("/etc/hostname"), "/etc/hostname");
}

TEST_F(ResolveQosFileTest, MissingExplicitPathThrowsNamingIt) {
  try {
    (void)ResolveQosFile("/no/such/qos.xml");
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find("/no/such/qos.xml"), std::string::npos);
  }
}

TEST_F(ResolveQosFileTest, EnvironmentVariableIsNext) {
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/etc/hostname", 1);
  EXPECT_EQ(ResolveQosFile(""), "/etc/hostname");
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/no/such/env.xml", 1);
  EXPECT_THROW((void)ResolveQosFile(""), std::runtime_error);
}

TEST_F(ResolveQosFileTest, FallsBackToTheSourceTree) {
  EXPECT_EQ(ResolveQosFile(""), AIRDROP_TEST_QOS_FILE);
}

}  // namespace
}  // namespace airdrop::dds
