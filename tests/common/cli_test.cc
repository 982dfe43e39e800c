// The flags every program has (common/cli.h): --version, --log-level, and
// errors that name the flag.
#include "common/cli.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <string>
#include <vector>

namespace airdrop::cli {
namespace {

int ParseArgs(FlagParser& parser, std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  int code = -1;
  return parser.Parse(static_cast<int>(argv.size()), argv.data(), &code) ? -1 : code;
}

TEST(Cli, VersionIsTheProjectsAndExitsZero) {
  EXPECT_STREQ(Version(), AIRDROP_TEST_VERSION);
  FlagParser parser("prog", "a test");
  testing::internal::CaptureStdout();
  EXPECT_EQ(ParseArgs(parser, {"prog", "--version"}), 0);
  EXPECT_EQ(testing::internal::GetCapturedStdout(),
            std::string("prog ") + AIRDROP_TEST_VERSION + "\n");
}

TEST(Cli, LogLevelSetsSpdlogAndRejectsUnknownLevels) {
  FlagParser parser("prog", "a test");
  EXPECT_EQ(ParseArgs(parser, {"prog", "--log-level", "warn"}), -1);  // parsed, go on
  EXPECT_EQ(spdlog::get_level(), spdlog::level::warn);
  EXPECT_EQ(ParseArgs(parser, {"prog", "--log-level=error"}), -1);
  EXPECT_EQ(spdlog::get_level(), spdlog::level::err);
  spdlog::set_level(spdlog::level::info);
  testing::internal::CaptureStderr();
  EXPECT_EQ(ParseArgs(parser, {"prog", "--log-level", "loud"}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--log-level"), std::string::npos) << err;
  EXPECT_NE(err.find("'loud'"), std::string::npos) << err;
  EXPECT_FALSE(ParseLogLevel("").ok());
  EXPECT_TRUE(ParseLogLevel("trace").ok());
}

TEST(Cli, HelpListsTheBuiltInFlags) {
  FlagParser parser("prog", "a test");
  const std::string usage = parser.Usage();
  for (const char* flag : {"--help", "--version", "--log-level"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag << " missing from:\n" << usage;
  }
}

}  // namespace
}  // namespace airdrop::cli
