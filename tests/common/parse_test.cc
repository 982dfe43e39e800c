// The one strict number parser (common/base/parse.h): whole text, the
// type's range, and the messages of the range-checked form.
#include "common/base/parse.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace airdrop {
namespace {

TEST(ParseNumber, TakesTheWholeTextOnly) {
  EXPECT_EQ(ParseNumber<int>("42"), 42);
  EXPECT_EQ(ParseNumber<int>("-7"), -7);
  for (const char* text : {"", " 1", "1 ", "+1", "1x", "0x10", "1.0", "--1"}) {
    EXPECT_FALSE(ParseNumber<int>(text).has_value()) << '"' << text << '"';
  }
  EXPECT_EQ(ParseNumber<double>("2.5e3"), 2500.0);
  EXPECT_FALSE(ParseNumber<double>("2.5 ").has_value());
  EXPECT_FALSE(ParseNumber<double>("0x1p3").has_value());
}

TEST(ParseNumber, RejectsValuesOutsideTheType) {
  EXPECT_EQ(ParseNumber<uint64_t>("18446744073709551615"), std::numeric_limits<uint64_t>::max());
  EXPECT_FALSE(ParseNumber<uint64_t>("18446744073709551616").has_value());
  EXPECT_FALSE(ParseNumber<uint32_t>("-1").has_value());
  EXPECT_FALSE(ParseNumber<int32_t>("2147483648").has_value());
  EXPECT_EQ(ParseNumber<int64_t>("-9223372036854775808"), std::numeric_limits<int64_t>::min());
  EXPECT_FALSE(ParseNumber<float>("1e39").has_value());
}

// --set overrides accept them; flags that want a finite number check that.
TEST(ParseNumber, ReadsInfinityAndNan) {
  EXPECT_TRUE(std::isinf(*ParseNumber<double>("inf")));
  EXPECT_TRUE(std::isinf(*ParseNumber<double>("-inf")));
  EXPECT_TRUE(std::isnan(*ParseNumber<float>("nan")));
}

TEST(ParseNumberIn, SaysWhatIsWrong) {
  EXPECT_EQ(ParseNumberIn<long long>("", 0, 9).status().message(),
            "empty value, expected an integer");
  EXPECT_EQ(ParseNumberIn<long long>("x", 0, 9).status().message(), "not an integer");
  EXPECT_EQ(ParseNumberIn<long long>("10", 0, 9).status().message(), "must be in [0, 9]");
  EXPECT_EQ(*ParseNumberIn<long long>("9", 0, 9), 9);
  EXPECT_EQ(ParseNumberIn<double>("", 0, 1).status().message(), "empty value, expected a number");
  EXPECT_EQ(ParseNumberIn<double>("one", 0, 1).status().message(), "not a number");
  EXPECT_EQ(ParseNumberIn<double>("1.5", 0, 1).status().message(), "must be in [0, 1]");
  EXPECT_EQ(ParseNumberIn<double>("nan", 0, 1).status().message(), "must be in [0, 1]");
  EXPECT_EQ(*ParseNumberIn<double>("0.25", 0, 1), 0.25);
}

}  // namespace
}  // namespace airdrop
