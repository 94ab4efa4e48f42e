#include "graph/hungarian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "core/rng.h"

namespace nerp::graph {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The best assignment by enumeration, ranked as hungarian() promises: fewest forbidden pairs
// first, then least finite cost.
struct Best {
  int forbidden = std::numeric_limits<int>::max();
  double cost = kInf;
};

// Assigns every row of `a` (rows <= cols) to a distinct column, recursively.
//   a: (n, m), n <= m
void enumerate(const MatD& a, int row, std::vector<char>& used, int forbidden, double cost,
               Best& best) {
  if (row == a.rows()) {
    if (forbidden < best.forbidden || (forbidden == best.forbidden && cost < best.cost)) {
      best.forbidden = forbidden;
      best.cost = cost;
    }
    return;
  }
  for (int c = 0; c < a.cols(); ++c) {
    if (used[c]) continue;
    used[c] = 1;
    const double x = a(row, c);
    if (std::isinf(x)) {
      enumerate(a, row + 1, used, forbidden + 1, cost, best);
    } else {
      enumerate(a, row + 1, used, forbidden, cost + x, best);
    }
    used[c] = 0;
  }
}

Best brute_force(const MatD& cost) {
  const MatD a = cost.rows() <= cost.cols() ? cost : MatD(cost.transpose());
  std::vector<char> used(a.cols(), 0);
  Best best;
  enumerate(a, 0, used, 0, 0.0, best);
  return best;
}

// Structural promises that hold whatever the costs.
void expect_consistent(const MatD& cost, const Assignment& as) {
  ASSERT_EQ(as.row_to_col.size(), static_cast<std::size_t>(cost.rows()));
  ASSERT_EQ(as.col_to_row.size(), static_cast<std::size_t>(cost.cols()));
  double sum = 0;
  for (int r = 0; r < cost.rows(); ++r) {
    const int c = as.row_to_col[r];
    if (c < 0) continue;
    ASSERT_LT(c, cost.cols());
    EXPECT_EQ(as.col_to_row[c], r);
    EXPECT_TRUE(std::isfinite(cost(r, c))) << "forbidden pair returned";
    sum += cost(r, c);
  }
  for (int c = 0; c < cost.cols(); ++c) {
    if (as.col_to_row[c] >= 0) {
      EXPECT_EQ(as.row_to_col[as.col_to_row[c]], c);
    }
  }
  EXPECT_NEAR(as.cost, sum, 1e-9 * (1 + std::abs(sum)));
}

enum class Kind { kUniform, kTies, kLarge, kForbidden };

MatD random_costs(Rng& rng, int rows, int cols, Kind kind) {
  MatD m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      switch (kind) {
        case Kind::kUniform:
          m(r, c) = rng.uniform(-1, 1);
          break;
        case Kind::kTies:
          m(r, c) = static_cast<double>(rng.below(3));
          break;
        case Kind::kLarge:
          m(r, c) = rng.bernoulli(0.3) ? 1e9 + static_cast<double>(rng.below(5))
                                       : static_cast<double>(rng.below(10));
          break;
        case Kind::kForbidden:
          m(r, c) = rng.bernoulli(0.4) ? kInf : static_cast<double>(rng.below(4));
          break;
      }
    }
  }
  return m;
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
  Rng rng = Rng(7).split("hungarian");
  int cases = 0;
  for (Kind kind : {Kind::kUniform, Kind::kTies, Kind::kLarge, Kind::kForbidden}) {
    for (int rows = 1; rows <= 7; ++rows) {
      for (int cols = 1; cols <= 7; ++cols) {
        // Square 7x7 enumeration is 5040 leaves; keep the whole test well under a second.
        const int reps = (rows == 7 && cols == 7) ? 4 : 12;
        for (int rep = 0; rep < reps; ++rep, ++cases) {
          const MatD cost = random_costs(rng, rows, cols, kind);
          const Assignment as = hungarian(cost);
          const Best best = brute_force(cost);
          SCOPED_TRACE("kind " + std::to_string(static_cast<int>(kind)) + " size " +
                       shape_str(cost) + " rep " + std::to_string(rep));
          expect_consistent(cost, as);
          EXPECT_EQ(as.num_assigned(), std::min(rows, cols) - best.forbidden);
          EXPECT_NEAR(as.cost, best.cost, 1e-9 * (1 + std::abs(best.cost)));
        }
      }
    }
  }
  EXPECT_GT(cases, 2000);
}

TEST(Hungarian, RectangularAssignsTheSmallerSideFully) {
  MatD cost(2, 4);
  cost << 5, 1, 9, 9,  //
      9, 9, 9, 2;
  const Assignment as = hungarian(cost);
  EXPECT_EQ(as.row_to_col, (std::vector<int>{1, 3}));
  EXPECT_EQ(as.col_to_row, (std::vector<int>{-1, 0, -1, 1}));
  EXPECT_DOUBLE_EQ(as.cost, 3);

  const Assignment tall = hungarian(MatD(cost.transpose()));
  EXPECT_EQ(tall.row_to_col, (std::vector<int>{-1, 0, -1, 1}));
  EXPECT_DOUBLE_EQ(tall.cost, 3);
}

TEST(Hungarian, ForbiddenPairsAreLeftUnassignedNotTradedForCost) {
  // Row 1 can only go to column 0. Taking (1, 0) costs 100 but keeps both rows matched; the
  // cheaper (0, 0) alone would match one row only.
  MatD cost(2, 2);
  cost << 0, 100,  //
      100, kInf;
  Assignment as = hungarian(cost);
  EXPECT_EQ(as.row_to_col, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(as.cost, 200);

  cost << 1, kInf,  //
      2, kInf;
  as = hungarian(cost);
  EXPECT_EQ(as.num_assigned(), 1);
  EXPECT_EQ(as.row_to_col, (std::vector<int>{0, -1}));
  EXPECT_EQ(as.col_to_row, (std::vector<int>{0, -1}));

  cost.setConstant(kInf);
  as = hungarian(cost);
  EXPECT_EQ(as.num_assigned(), 0);
  EXPECT_EQ(as.cost, 0);
}

TEST(Hungarian, EmptySidesGiveEmptyAssignments) {
  EXPECT_EQ(hungarian(MatD(0, 0)).num_assigned(), 0);
  const Assignment as = hungarian(MatD(0, 3));
  EXPECT_EQ(as.col_to_row, (std::vector<int>{-1, -1, -1}));
  EXPECT_EQ(hungarian(MatD(2, 0)).row_to_col, (std::vector<int>{-1, -1}));
}

TEST(Hungarian, RejectsNanAndMinusInfinity) {
  MatD cost = MatD::Zero(2, 3);
  cost(1, 2) = std::numeric_limits<double>::quiet_NaN();
  try {
    hungarian(cost);
    FAIL() << "expected nerp::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cost(2, 3) entry (1, 2)"), std::string::npos) << e.what();
  }
  cost(1, 2) = -kInf;
  EXPECT_THROW(hungarian(cost), Error);
}

}  // namespace
}  // namespace nerp::graph
