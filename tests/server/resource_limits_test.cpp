#include <gtest/gtest.h>

#include "server/resource_limits.hpp"

namespace millkin::server {
namespace {

TEST(ResourceLimits, ParsesTheFlagForm) {
  const auto l = parse_resource_limit("dem-impact:/bed/particles=20000");
  EXPECT_EQ(l.process, "dem-impact");
  EXPECT_EQ(l.pointer, "/bed/particles");
  EXPECT_EQ(l.max, 20000);
  EXPECT_THROW(parse_resource_limit("no-pointer=3"), std::invalid_argument);
  EXPECT_THROW(parse_resource_limit("p:/x=lots"), std::invalid_argument);
  EXPECT_THROW(parse_resource_limit("p:x=3"), std::invalid_argument);
}

TEST(ResourceLimits, CapsNumbersAndSizesWithWildcards) {
  const std::vector<ResourceLimit> limits = {parse_resource_limit("study:/beds/*/particles=100"),
                                             parse_resource_limit("study:/replicates=3"),
                                             parse_resource_limit("other:/replicates=0")};
  const auto spec = nlohmann::json::parse(
      R"({"beds": [{"particles": 50}, {"particles": 101}], "replicates": [1, 2, 3, 4]})");
  FieldErrors errors;
  check_resource_limits(limits, "study", spec, errors);
  try {
    errors.throw_if_any();
    FAIL() << "limits not enforced";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 2u);
    EXPECT_EQ(e.errors()[0].pointer, "/beds/1/particles");
    EXPECT_EQ(e.errors()[0].reason, "must be at most 100 on this server, got 101");
    EXPECT_EQ(e.errors()[1].pointer, "/replicates");
    EXPECT_EQ(e.errors()[1].reason, "may hold at most 3 entries on this server, got 4");
  }
  FieldErrors none;
  check_resource_limits(limits, "study", nlohmann::json::parse(R"({"beds": []})"), none);
  EXPECT_TRUE(none.empty());
}

}  // namespace
}  // namespace millkin::server
