#include "pbm/vectorised_serial_ops.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace millkin::pbm {

namespace {

using Vector = Eigen::Map<Eigen::ArrayXd>;

Vector array(N_Vector v) { return {NV_DATA_S(v), static_cast<Eigen::Index>(NV_LENGTH_S(v))}; }  // macros: no library call

void linear_sum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  array(z) = a * array(x) + b * array(y);
}
void constant(sunrealtype c, N_Vector z) { array(z).setConstant(c); }
void product(N_Vector x, N_Vector y, N_Vector z) { array(z) = array(x) * array(y); }
void quotient(N_Vector x, N_Vector y, N_Vector z) { array(z) = array(x) / array(y); }
void scale(sunrealtype c, N_Vector x, N_Vector z) { array(z) = c * array(x); }
void absolute(N_Vector x, N_Vector z) { array(z) = array(x).abs(); }
void inverse(N_Vector x, N_Vector z) { array(z) = array(x).inverse(); }
void add_constant(N_Vector x, sunrealtype b, N_Vector z) { array(z) = array(x) + b; }
sunrealtype max_norm(N_Vector x) { return array(x).abs().maxCoeff(); }
sunrealtype weighted_square_sum(N_Vector x, N_Vector w) { return (array(x) * array(w)).square().sum(); }
sunrealtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(NV_LENGTH_S(x)));
}

// z = sum_i c_i X_i; z may be X_0 (as in SUNDIALS' own implementation, never another X_i).
int linear_combination(int n, sunrealtype* c, N_Vector* X, N_Vector z) {
  Vector out = array(z);
  if (X[0] == z) out *= c[0];
  else out = c[0] * array(X[0]);
  for (int i = 1; i < n; ++i) out += c[i] * array(X[i]);
  return 0;
}

// Z_i = a_i x + Y_i; Z_i may be Y_i.
int scale_add_multi(int n, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const Vector xs = array(x);
  for (int i = 0; i < n; ++i) array(Z[i]) = a[i] * xs + array(Y[i]);
  return 0;
}

}  // namespace

void use_vectorised_serial_ops(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
}

}  // namespace millkin::pbm
