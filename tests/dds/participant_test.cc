// Participant and endpoint construction failures name what failed.
#include "common/dds/participant.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "common/dds/messages.h"
#include "tests/dds/test_util.h"

namespace airdrop::dds {
namespace {

std::string ErrorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  return "";
}

TEST(Participant, MissingQosFileIsNamed) {
  const testing::TestDomain domain(7);
  const std::string message =
      ErrorOf([&] { Participant participant(domain.id(), "p", "/nonexistent/q.xml"); });
  EXPECT_NE(message.find("/nonexistent/q.xml"), std::string::npos) << message;
}

TEST(Participant, DomainOutOfRangeIsRejected) {
  const std::string message = ErrorOf([] { Participant participant(233, "p"); });
  EXPECT_NE(message.find("233"), std::string::npos) << message;
}

TEST(Participant, MissingProfileIsNamed) {
  const testing::TestDomain domain(8);
  Participant participant(domain.id(), "profile-test");
  const std::string message =
      ErrorOf([&] { TransitionWriter writer(participant, kTransitions.name, "no_such_profile"); });
  EXPECT_NE(message.find("no_such_profile"), std::string::npos) << message;
  // The failed writer released its topic: the participant can still be used.
  TransitionWriter writer(participant, kTransitions);
  EXPECT_EQ(writer.MatchedSubscriptions(), 0);
}

TEST(Participant, WriterAndReaderShareATopicInOneParticipant) {
  const testing::TestDomain domain(9);
  Participant participant(domain.id(), "loopback");
  SampleRequestWriter writer(participant, kSampleRequests);
  SampleRequestReader reader(participant, kSampleRequests);
  ASSERT_TRUE(writer.WaitForMatch(1, std::chrono::seconds(5)));
  msg::SampleRequest request;
  request.request_id(42);
  request.batch_size(256);
  ASSERT_TRUE(writer.Write(request));
  ASSERT_TRUE(reader.Wait(std::chrono::seconds(5)));
  std::vector<msg::SampleRequest> received;
  ASSERT_EQ(reader.Take(received, 8), 1u);
  EXPECT_EQ(received[0].request_id(), 42u);
  EXPECT_EQ(received[0].batch_size(), 256u);
  EXPECT_EQ(reader.MatchedPublications(), 1);
  EXPECT_TRUE(writer.WaitForAcknowledgments(std::chrono::seconds(5)));
}

TEST(Participant, TopicWithAnotherTypeIsRefused) {
  const testing::TestDomain domain(10);
  Participant participant(domain.id(), "types");
  SampleRequestWriter writer(participant, kSampleRequests);
  const std::string message =
      ErrorOf([&] { ControlWriter wrong(participant, kSampleRequests.name, kLosslessProfile); });
  EXPECT_NE(message.find("airdrop::msg::SampleRequest"), std::string::npos) << message;
}

}  // namespace
}  // namespace airdrop::dds
