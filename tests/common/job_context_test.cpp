#include "common/job_context.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace millkin {
namespace {

TEST(JobContext, SubContextMapsOntoParentRange) {
  std::vector<double> seen;
  JobContext root([&](double f, std::string_view) { seen.push_back(f); }, nullptr);
  JobContext half = root.sub(0.5, 1.0);
  half.report(0.0);
  half.report(0.5);
  half.sub(0.5, 1.0).report(1.0);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_DOUBLE_EQ(seen[0], 0.5);
  EXPECT_DOUBLE_EQ(seen[1], 0.75);
  EXPECT_DOUBLE_EQ(seen[2], 1.0);
}

TEST(JobContext, CancelFlagIsObserved) {
  std::atomic<bool> flag{false};
  JobContext ctx(nullptr, &flag);
  EXPECT_NO_THROW(ctx.throw_if_cancelled());
  flag = true;
  EXPECT_TRUE(ctx.sub(0.1, 0.2).cancelled());
  EXPECT_THROW(ctx.throw_if_cancelled(), Cancelled);
}

}  // namespace
}  // namespace millkin
