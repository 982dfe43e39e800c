// StatusOr's access checks (common/base/status.h): reading a StatusOr that holds
// an error aborts naming the error, in release builds too.
#include "common/base/status.h"

#include <gtest/gtest.h>

#include <string>

namespace airdrop {
namespace {

StatusOr<int> Parse(bool good) {
  if (good) return 7;
  return Status::Error("no number here");
}

TEST(StatusOr, HoldsAValueOrAnError) {
  const auto good = Parse(true);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 7);
  EXPECT_EQ(good.value(), 7);
  const auto bad = Parse(false);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "no number here");
}

TEST(StatusOrDeathTest, ReadingAnErrorAbortsNamingIt) {
  const auto bad = Parse(false);
  EXPECT_DEATH((void)*bad, "StatusOr has no value: no number here");
  EXPECT_DEATH((void)bad.value(), "no number here");
}

TEST(StatusOrDeathTest, AnOkStatusIsNotAnError) {
  EXPECT_DEATH((void)StatusOr<std::string>(Status::Ok()), "constructed from an ok Status");
}

}  // namespace
}  // namespace airdrop
