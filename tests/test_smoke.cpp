#include <gtest/gtest.h>
#include "unfold/common/error.hpp"
TEST(Error, FormatsContext) { EXPECT_STREQ(unfold::Error("a.off", "bad").what(), "a.off: bad"); }
