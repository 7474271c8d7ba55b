#pragma once
// Implementation detail of core/src (not installed): G = A^T A and r = A^T y in one sweep over the
// rows of A, two rows at a time (task.cpp's gram_and_projection over a stacked A, and the invariant
// law's pass over its points' two rows of W L_q, invariant_law.cpp).
//
// The two rows of a block are the two lanes of 21 + 6 accumulators, one per entry of G's lower
// triangle and of r, updated with fixed-size (vectorized) products, and added across lanes at the
// end. This fuses the 21 column dot products of G into one sweep that loads each element of A once
// (dynamic-size dot products spend most of their time in their own set-up at small k, and reload A
// 7 times).

#include <Eigen/Core>
#include <utility>

namespace wvs::detail {

class GramSweep {
 public:
  using RowPair = Eigen::Matrix<double, 2, 6>;

  /// Adds the rows of `a` to G and a^T y to r.
  [[gnu::always_inline]] void add(const RowPair& a, const Eigen::Vector2d& y) {
    accumulate(a, std::make_integer_sequence<int, kPairs>{});
    r_lanes_ += a.cwiseProduct(y.replicate<1, 6>());
  }

  /// Adds the rows of `a` to G alone.
  [[gnu::always_inline]] void add(const RowPair& a) { accumulate(a, std::make_integer_sequence<int, kPairs>{}); }

  using Rows = Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 6>>;

  /// Adds rows of A, any number (an odd last row goes in lane 0 beside a zero row), to G and their
  /// A^T y (y: one entry per row) to r.
  [[gnu::always_inline]] void add_rows(const Rows& A, const Eigen::Ref<const Eigen::VectorXd>& y) {
    add_rows_of<true>(A, y.data());
  }

  /// The same to G alone.
  [[gnu::always_inline]] void add_rows(const Rows& A) { add_rows_of<false>(A, nullptr); }

  /// G (both triangles) and r of the rows added so far.
  void finish(Eigen::Matrix<double, 6, 6>& G, Eigen::Matrix<double, 6, 1>& r) const {
    finish(G);
    r = r_lanes_.colwise().sum().transpose();
  }

  /// G alone.
  void finish(Eigen::Matrix<double, 6, 6>& G) const { sum_lanes(G, std::make_integer_sequence<int, kPairs>{}); }

 private:
  static constexpr int kPairs = 21;
  static constexpr int kPairRow[kPairs] = {0, 1, 2, 3, 4, 5, 1, 2, 3, 4, 5, 2, 3, 4, 5, 3, 4, 5, 4, 5, 5};
  static constexpr int kPairCol[kPairs] = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 4, 4, 5};

  template <bool kWithY>
  [[gnu::always_inline]] void add_rows_of(const Rows& A, const double* y) {
    const Eigen::Index k = A.rows();
    Eigen::Index row = 0;
    for (; row + 2 <= k; row += 2) {
      if constexpr (kWithY) {
        add(A.middleRows<2>(row), Eigen::Vector2d(y[row], y[row + 1]));
      } else {
        add(A.middleRows<2>(row));
      }
    }
    if (row == k) return;
    RowPair a = RowPair::Zero();
    a.row(0) = A.row(row);
    if constexpr (kWithY) {
      add(a, Eigen::Vector2d(y[row], 0.0));
    } else {
      add(a);
    }
  }

  template <int... P>
  [[gnu::always_inline]] void accumulate(const RowPair& a, std::integer_sequence<int, P...>) {
    ((lanes_.col(P) += a.col(kPairRow[P]).cwiseProduct(a.col(kPairCol[P]))), ...);
  }

  template <int... P>
  void sum_lanes(Eigen::Matrix<double, 6, 6>& G, std::integer_sequence<int, P...>) const {
    ((G(kPairRow[P], kPairCol[P]) = G(kPairCol[P], kPairRow[P]) = lanes_(0, P) + lanes_(1, P)), ...);
  }

  Eigen::Matrix<double, 2, kPairs> lanes_ = Eigen::Matrix<double, 2, kPairs>::Zero();
  RowPair r_lanes_ = RowPair::Zero();
};

}  // namespace wvs::detail
