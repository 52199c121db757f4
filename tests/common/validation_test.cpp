#include "common/validation.hpp"

#include <gtest/gtest.h>

namespace millkin {
namespace {

TEST(FieldErrors, ThrowsAllCollectedErrorsWithPointers) {
  FieldErrors errs;
  EXPECT_NO_THROW(errs.throw_if_any());
  errs.add("/grid/ratio", "must be > 1, got 0.9");
  errs.add("/m0/3", "must be >= 0, got -0.1");
  try {
    errs.throw_if_any();
    FAIL() << "expected ValidationError";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 2u);
    EXPECT_EQ(e.errors()[1].pointer, "/m0/3");
    EXPECT_NE(std::string(e.what()).find("/grid/ratio"), std::string::npos);
  }
}

}  // namespace
}  // namespace millkin
