#pragma once
// Template bodies for util.h.
#include <type_traits>

namespace flaps::formats::detail {

template <class F>
void forEachNonzero(const MatrixData& d, F&& f) {
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, RealDense> || std::is_same_v<M, ComplexDense>) {
          for (Eigen::Index j = 0; j < m.cols(); ++j)
            for (Eigen::Index i = 0; i < m.rows(); ++i)
              if (m(i, j) != typename M::Scalar(0)) f(i, j, std::complex<double>(m(i, j)));
        } else {
          for (Eigen::Index j = 0; j < m.outerSize(); ++j)
            for (typename M::InnerIterator it(m, j); it; ++it)
              if (it.value() != typename M::Scalar(0))
                f(it.row(), it.col(), std::complex<double>(it.value()));
        }
      },
      d);
}

}  // namespace flaps::formats::detail
