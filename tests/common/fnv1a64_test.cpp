// FNV-1a 64 (engine/common/fnv1a64.hpp) against the published test vectors (Fowler, Noll, Vo: the FNV test
// suite, e.g. draft-eastlake-fnv's appendix), so a wrong offset basis or prime cannot pass.
#include "common/fnv1a64.hpp"

#include <gtest/gtest.h>

namespace millkin {
namespace {

TEST(Fnv1a64, PublishedTestVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);  // the offset basis itself, 14695981039346656037
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("b"), 0xaf63df4c8601f1a5ULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64_hex("foobar"), "85944171f73967e8");
  EXPECT_EQ(kFnv1a64OffsetBasis, 14695981039346656037ULL);
  EXPECT_EQ(kFnv1a64Prime, 1099511628211ULL);
}

TEST(Fnv1a64, UpdatingInPiecesIsHashingTheWhole) {
  Fnv1a64 h;
  h.update("foo");
  h.update("");
  h.update("bar");
  EXPECT_EQ(h.value(), fnv1a64("foobar"));
  EXPECT_EQ(h.hex(), fnv1a64_hex("foobar"));
  // Bytes above 0x7f enter as unsigned (a signed char would be sign-extended before the xor).
  EXPECT_EQ(fnv1a64("\xff"), (kFnv1a64OffsetBasis ^ 0xffULL) * kFnv1a64Prime);
}

static_assert(fnv1a64("a") == 0xaf63dc4c8601ec8cULL, "constexpr FNV-1a");

}  // namespace
}  // namespace millkin
