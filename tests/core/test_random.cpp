#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "incline/core/random.hpp"

namespace incline {
namespace {

TEST(Rng, SameSeedAndStreamSameNumbers) {
  Rng a(42, 7);
  Rng b(42, 7);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next(), b.next());
}

TEST(Rng, StreamsDiffer) {
  Rng a(42, 0);
  Rng b(42, 1);
  int same = 0;
  for (int i = 0; i < 100; ++i) same += a.next() == b.next() ? 1 : 0;
  EXPECT_EQ(same, 0);
}

// Seed 3, 200,000 draws: the sample moments of a correct uniform and normal
// lie well within these tolerances (about 10 standard errors).
TEST(Rng, UniformAndNormalMoments) {
  Rng rng(3);
  const int n = 200000;
  double su = 0.0;
  double sn = 0.0;
  double sn2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double z = rng.normal();
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 0.5, 0.007);
  EXPECT_NEAR(sn / n, 0.0, 0.025);
  EXPECT_NEAR(sn2 / n, 1.0, 0.035);
}

}  // namespace
}  // namespace incline
