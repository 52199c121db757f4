#include "pbm/sensitivity_equations.hpp"

namespace millkin::pbm {

bool sensitivity_rhs(const Problem& p, const RhsParameterDerivatives& derivatives, const Eigen::VectorXd& m,
                     const std::vector<const double*>& s, const std::vector<double*>& sdot, SensitivityWorkspace& w) {
  const Eigen::Index n = m.size();
  w.state.prepare(p, m);
  derivatives.evaluate(m, w.state, w.dg, w.dbg);
  w.inner.resize(n);
  for (std::size_t j = 0; j < s.size(); ++j) {
    const auto col = static_cast<Eigen::Index>(j);
    w.state.apply(Eigen::Map<const Eigen::VectorXd>(s[j], n), w.inner);
    w.inner += w.dg.col(col);
    apply_b_minus_identity(p, w.inner, sdot[j]);
    Eigen::Map<Eigen::VectorXd>(sdot[j], n) += w.dbg.col(col);
  }
  return w.state.floor_hit;
}

Eigen::MatrixXd rhs_parameter_derivatives(const Problem& p, const RhsParameterDerivatives& derivatives,
                                          const Eigen::VectorXd& m) {
  JacobianInner state;
  state.prepare(p, m);
  Eigen::MatrixXd dg, dbg;
  derivatives.evaluate(m, state, dg, dbg);
  Eigen::MatrixXd dfdp = dbg;
  Eigen::VectorXd column(m.size());
  for (Eigen::Index j = 0; j < dg.cols(); ++j) {
    apply_b_minus_identity(p, dg.col(j), column.data());
    dfdp.col(j) += column;
  }
  return dfdp;
}

}  // namespace millkin::pbm
