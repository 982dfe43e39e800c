// Status and StatusOr (common/base/status.h): codes and messages, the
// macros that pass errors up, and StatusOr's access checks (reading a
// StatusOr that holds an error aborts naming the error, in release builds
// too).
#include "common/base/status.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

namespace airdrop {
namespace {

StatusOr<int> Parse(bool good) {
  if (good) return 7;
  return Status::Error("no number here");
}

TEST(Status, OkHasCodeOkAndSaysOk) {
  const Status ok = Status::Ok();
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.code(), StatusCode::kOk);
  EXPECT_EQ(ok.message(), "ok");
  EXPECT_EQ(Status().code(), StatusCode::kOk);
}

TEST(Status, ErrorIsTheGenericInvalidArgument) {
  const Status s = Status::Error("replay.capacity must be > 0");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "replay.capacity must be > 0");
}

TEST(Status, EachConstructorGivesItsCodeAndKeepsTheMessage) {
  const std::vector<std::pair<Status, StatusCode>> cases = {
      {Status::InvalidArgument("m"), StatusCode::kInvalidArgument},
      {Status::NotFound("m"), StatusCode::kNotFound},
      {Status::OutOfRange("m"), StatusCode::kOutOfRange},
      {Status::FailedPrecondition("m"), StatusCode::kFailedPrecondition},
      {Status::PermissionDenied("m"), StatusCode::kPermissionDenied},
      {Status::ResourceExhausted("m"), StatusCode::kResourceExhausted},
      {Status::DataLoss("m"), StatusCode::kDataLoss},
      {Status::Internal("m"), StatusCode::kInternal},
      {Status::FromCode(StatusCode::kDataLoss, "m"), StatusCode::kDataLoss},
  };
  for (const auto& [status, code] : cases) {
    EXPECT_FALSE(status.ok()) << StatusCodeName(code);
    EXPECT_EQ(status.code(), code) << StatusCodeName(code);
    EXPECT_EQ(status.message(), "m") << StatusCodeName(code);
  }
  EXPECT_TRUE(Status::NotFound("m").IsNotFound());
  EXPECT_FALSE(Status::DataLoss("m").IsNotFound());
  EXPECT_TRUE(Status::DataLoss("m").IsDataLoss());
  EXPECT_FALSE(Status::Ok().IsDataLoss());
}

TEST(Status, AnEmptyMessageIsStillAnError) {
  const Status s = Status::NotFound("");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "");
}

TEST(Status, EveryCodeHasItsOwnName) {
  std::set<std::string> names;
  for (const StatusCode code :
       {StatusCode::kOk, StatusCode::kInvalidArgument, StatusCode::kNotFound,
        StatusCode::kOutOfRange, StatusCode::kFailedPrecondition, StatusCode::kPermissionDenied,
        StatusCode::kResourceExhausted, StatusCode::kDataLoss, StatusCode::kInternal}) {
    names.insert(StatusCodeName(code));
  }
  EXPECT_EQ(names.size(), 9U);
  EXPECT_STREQ(StatusCodeName(StatusCode::kDataLoss), "data loss");
}

TEST(Status, WithPrefixKeepsTheCode) {
  const Status s = Status::DataLoss("checksum mismatch").WithPrefix("replay checkpoint: ");
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_EQ(s.message(), "replay checkpoint: checksum mismatch");
  EXPECT_TRUE(Status::Ok().WithPrefix("context: ").ok());
  EXPECT_EQ(Status::Ok().WithPrefix("context: ").message(), "ok");
}

TEST(StatusDeathTest, FromCodeRefusesOk) {
  EXPECT_DEATH((void)Status::FromCode(StatusCode::kOk, "not an error"), "FromCode\\(kOk");
}

Status Counted(const Status& step, int* ran) {
  ++*ran;
  return step;
}

// Runs each step in order through AIRDROP_RETURN_IF_ERROR, counting them.
Status RunSteps(const std::vector<Status>& steps, int* ran) {
  for (const Status& step : steps) {
    AIRDROP_RETURN_IF_ERROR(Counted(step, ran));
  }
  return Status::Ok();
}

TEST(ReturnIfError, ReturnsTheFirstErrorAndRunsNothingAfterIt) {
  int ran = 0;
  const Status s =
      RunSteps({Status::Ok(), Status::NotFound("second"), Status::Internal("third")}, &ran);
  EXPECT_EQ(ran, 2);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_EQ(s.message(), "second");
}

TEST(ReturnIfError, GoesOnPastOk) {
  int ran = 0;
  EXPECT_TRUE(RunSteps({Status::Ok(), Status::Ok()}, &ran).ok());
  EXPECT_EQ(ran, 2);
}

StatusOr<int> TwiceUnless(const Status& check, int value) {
  AIRDROP_RETURN_IF_ERROR(check);
  return 2 * value;
}

TEST(ReturnIfError, ReturnsFromAFunctionOfStatusOr) {
  EXPECT_EQ(*TwiceUnless(Status::Ok(), 4), 8);
  const auto failed = TwiceUnless(Status::OutOfRange("too few"), 4);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kOutOfRange);
}

StatusOr<int> ParsedPlusOne(bool good, int* reached_end) {
  AIRDROP_ASSIGN_OR_RETURN(const int parsed, Parse(good));
  ++*reached_end;
  return parsed + 1;
}

TEST(AssignOrReturn, AssignsTheValueOrReturnsTheError) {
  int reached_end = 0;
  EXPECT_EQ(*ParsedPlusOne(true, &reached_end), 8);
  EXPECT_EQ(reached_end, 1);
  const auto failed = ParsedPlusOne(false, &reached_end);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().message(), "no number here");
  EXPECT_EQ(reached_end, 1);
}

Status AppendBoth(std::string* out) {
  AIRDROP_ASSIGN_OR_RETURN(*out, StatusOr<std::string>(std::string("a")));
  AIRDROP_ASSIGN_OR_RETURN(std::string second, StatusOr<std::string>(std::string("b")));
  *out += second;
  return Status::Ok();
}

TEST(AssignOrReturn, AssignsToAnExistingVariableAndTwiceInOneFunction) {
  std::string out;
  ASSERT_TRUE(AppendBoth(&out).ok());
  EXPECT_EQ(out, "ab");
}

TEST(StatusOr, HoldsAValueOrAnError) {
  const auto good = Parse(true);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 7);
  EXPECT_EQ(good.value(), 7);
  const auto bad = Parse(false);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "no number here");
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

TEST(StatusOrDeathTest, ReadingAnErrorAbortsNamingIt) {
  const auto bad = Parse(false);
  EXPECT_DEATH((void)*bad, "StatusOr has no value: no number here");
  EXPECT_DEATH((void)bad.value(), "no number here");
  const StatusOr<std::string> lost = Status::DataLoss("file is truncated");
  EXPECT_DEATH((void)lost.value(), "StatusOr has no value: file is truncated");
}

TEST(StatusOrDeathTest, AnOkStatusIsNotAnError) {
  EXPECT_DEATH((void)StatusOr<std::string>(Status::Ok()), "constructed from an ok Status");
}

}  // namespace
}  // namespace airdrop
