#include "sim/cvode/serial_ops.hpp"

#include <nvector/nvector_serial.h>

#include <cmath>
#include <stdexcept>

// The kernels follow the serial N_Vector of SUNDIALS 6.4 case by case: the
// same special cases (a linear sum with a == b is b (x + y), not a x + b y),
// the same loop order in every reduction. Only the compiled code differs.

namespace tra {
namespace {

inline sunindextype Len(N_Vector v) { return NV_LENGTH_S(v); }
inline realtype* Data(N_Vector v) { return NV_DATA_S(v); }

// z = a x + b y, with the serial implementation's special cases.
void LinearSumKernel(realtype a, const realtype* x, realtype b, const realtype* y, realtype* z, sunindextype n,
                     bool z_is_x, bool z_is_y) {
  // y <- a x + y and x <- b y + x (BLAS axpy)
  auto axpy = [n](realtype c, const realtype* u, realtype* w) {
    if (c == 1.0) {
      for (sunindextype i = 0; i < n; ++i) w[i] += u[i];
    } else if (c == -1.0) {
      for (sunindextype i = 0; i < n; ++i) w[i] -= u[i];
    } else {
      for (sunindextype i = 0; i < n; ++i) w[i] += c * u[i];
    }
  };
  if (b == 1.0 && z_is_y) return axpy(a, x, z);
  if (a == 1.0 && z_is_x) return axpy(b, y, z);
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i] + y[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i] - y[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = y[i] - x[i];
    return;
  }
  if (a == 1.0 || b == 1.0) {  // z = c v1 + v2
    const realtype c = a == 1.0 ? b : a;
    const realtype* v1 = a == 1.0 ? y : x;
    const realtype* v2 = a == 1.0 ? x : y;
    for (sunindextype i = 0; i < n; ++i) z[i] = c * v1[i] + v2[i];
    return;
  }
  if (a == -1.0 || b == -1.0) {  // z = c v1 - v2
    const realtype c = a == -1.0 ? b : a;
    const realtype* v1 = a == -1.0 ? y : x;
    const realtype* v2 = a == -1.0 ? x : y;
    for (sunindextype i = 0; i < n; ++i) z[i] = c * v1[i] - v2[i];
    return;
  }
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) z[i] = a * x[i] + b * y[i];
}

void LinearSum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  LinearSumKernel(a, Data(x), b, Data(y), Data(z), Len(x), z == x, z == y);
}

void Const(realtype c, N_Vector z) {
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(z); i < n; ++i) zd[i] = c;
}

void Prod(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void Div(N_Vector x, N_Vector y, N_Vector z) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void ScaleKernel(realtype c, const realtype* xd, realtype* zd, sunindextype n) {
  if (xd == zd) {
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c;
  } else if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void Scale(realtype c, N_Vector x, N_Vector z) { ScaleKernel(c, Data(x), Data(z), Len(x)); }

void Abs(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void Inv(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void AddConst(N_Vector x, realtype b, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = xd[i] + b;
}

realtype DotProd(N_Vector x, N_Vector y) {
  const realtype *xd = Data(x), *yd = Data(y);
  realtype sum = 0.0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

realtype MaxNorm(N_Vector x) {
  const realtype* xd = Data(x);
  realtype max = 0.0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i)
    if (std::fabs(xd[i]) > max) max = std::fabs(xd[i]);
  return max;
}

realtype WSqrSum(N_Vector x, N_Vector w) {
  const realtype *xd = Data(x), *wd = Data(w);
  realtype sum = 0.0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) {
    const realtype p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

realtype WSqrSumMask(N_Vector x, N_Vector w, N_Vector id) {
  const realtype *xd = Data(x), *wd = Data(w), *idd = Data(id);
  realtype sum = 0.0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) {
    if (idd[i] > 0.0) {
      const realtype p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

realtype WrmsNorm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w) / static_cast<realtype>(Len(x))); }

realtype WrmsNormMask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(WSqrSumMask(x, w, id) / static_cast<realtype>(Len(x)));
}

realtype Min(N_Vector x) {
  const realtype* xd = Data(x);
  realtype min = xd[0];
  for (sunindextype i = 1, n = Len(x); i < n; ++i)
    if (xd[i] < min) min = xd[i];
  return min;
}

realtype WL2Norm(N_Vector x, N_Vector w) { return std::sqrt(WSqrSum(x, w)); }

realtype L1Norm(N_Vector x) {
  const realtype* xd = Data(x);
  realtype sum = 0.0;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) sum += std::fabs(xd[i]);
  return sum;
}

void Compare(realtype c, N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  for (sunindextype i = 0, n = Len(x); i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}

booleantype InvTest(N_Vector x, N_Vector z) {
  const realtype* xd = Data(x);
  realtype* zd = Data(z);
  booleantype no_zero = SUNTRUE;
  for (sunindextype i = 0, n = Len(x); i < n; ++i) {
    if (xd[i] == 0.0) {
      no_zero = SUNFALSE;
    } else {
      zd[i] = 1.0 / xd[i];
    }
  }
  return no_zero;
}

// ---- fused operations

int LinearCombination(int nvec, realtype* c, N_Vector* X, N_Vector z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    Scale(c[0], X[0], z);
    return 0;
  }
  if (nvec == 2) {
    LinearSum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = Len(z);
  realtype* zd = Data(z);
  if (X[0] == z) {
    if (c[0] != 1.0)
      for (sunindextype j = 0; j < n; ++j) zd[j] *= c[0];
  } else {
    const realtype* xd = Data(X[0]);
    for (sunindextype j = 0; j < n; ++j) zd[j] = c[0] * xd[j];
  }
  for (int i = 1; i < nvec; ++i) {
    const realtype* xd = Data(X[i]);
    const realtype ci = c[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] += ci * xd[j];
  }
  return 0;
}

int ScaleAddMulti(int nvec, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    LinearSum(a[0], x, 1.0, Y[0], Z[0]);
    return 0;
  }
  const sunindextype n = Len(x);
  const realtype* xd = Data(x);
  for (int i = 0; i < nvec; ++i) {
    const realtype* yd = Data(Y[i]);
    realtype* zd = Data(Z[i]);
    const realtype ai = a[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] = ai * xd[j] + yd[j];
  }
  return 0;
}

int DotProdMulti(int nvec, N_Vector x, N_Vector* Y, realtype* dots) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) dots[i] = DotProd(x, Y[i]);
  return 0;
}

// ---- vector array operations

int LinearSumVectorArray(int nvec, realtype a, N_Vector* X, realtype b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  // The array form tests the aliasing of the arrays, not of their members.
  const bool single = nvec == 1;
  for (int i = 0; i < nvec; ++i)
    LinearSumKernel(a, Data(X[i]), b, Data(Y[i]), Data(Z[i]), Len(X[i]), single ? Z[0] == X[0] : Z == X,
                    single ? Z[0] == Y[0] : Z == Y);
  return 0;
}

int ScaleVectorArray(int nvec, realtype* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    Scale(c[0], X[0], Z[0]);
    return 0;
  }
  const sunindextype n = Len(Z[0]);
  for (int i = 0; i < nvec; ++i) {
    const realtype* xd = Data(X[i]);
    realtype* zd = Data(Z[i]);
    const realtype ci = c[i];
    if (X == Z) {
      for (sunindextype j = 0; j < n; ++j) zd[j] *= ci;
    } else {
      for (sunindextype j = 0; j < n; ++j) zd[j] = ci * xd[j];
    }
  }
  return 0;
}

int ConstVectorArray(int nvec, realtype c, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) Const(c, Z[i]);
  return 0;
}

int WrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, realtype* nrm) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) nrm[i] = WrmsNorm(X[i], W[i]);
  return 0;
}

int WrmsNormMaskVectorArray(int nvec, N_Vector* X, N_Vector* W, N_Vector id, realtype* nrm) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) nrm[i] = WrmsNormMask(X[i], W[i], id);
  return 0;
}

int ScaleAddMultiVectorArray(int nvec, int nsum, realtype* a, N_Vector* X, N_Vector** Y, N_Vector** Z) {
  if (nvec < 1 || nsum < 1) return -1;
  // Every special case of the serial implementation computes a x + y
  // (addition commutes exactly), aliased or not.
  for (int i = 0; i < nvec; ++i) {
    const realtype* xd = Data(X[i]);
    const sunindextype n = Len(X[i]);
    for (int j = 0; j < nsum; ++j) {
      const realtype* yd = Data(Y[j][i]);
      realtype* zd = Data(Z[j][i]);
      const realtype aj = a[j];
      for (sunindextype k = 0; k < n; ++k) zd[k] = aj * xd[k] + yd[k];
    }
  }
  return 0;
}

int LinearCombinationVectorArray(int nvec, int nsum, realtype* c, N_Vector** X, N_Vector* Z) {
  if (nvec < 1 || nsum < 1) return -1;
  N_Vector column[64];
  if (nsum > 64) return -1;
  for (int i = 0; i < nvec; ++i) {
    for (int j = 0; j < nsum; ++j) column[j] = X[j][i];
    LinearCombination(nsum, c, column, Z[i]);
  }
  return 0;
}

}  // namespace

void UseCompiledSerialOps(N_Vector v) {
  if (!v || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL)
    throw std::invalid_argument("UseCompiledSerialOps needs a serial N_Vector");
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = &LinearSum;
  ops->nvconst = &Const;
  ops->nvprod = &Prod;
  ops->nvdiv = &Div;
  ops->nvscale = &Scale;
  ops->nvabs = &Abs;
  ops->nvinv = &Inv;
  ops->nvaddconst = &AddConst;
  ops->nvdotprod = &DotProd;
  ops->nvmaxnorm = &MaxNorm;
  ops->nvwrmsnorm = &WrmsNorm;
  ops->nvwrmsnormmask = &WrmsNormMask;
  ops->nvmin = &Min;
  ops->nvwl2norm = &WL2Norm;
  ops->nvl1norm = &L1Norm;
  ops->nvcompare = &Compare;
  ops->nvinvtest = &InvTest;
  ops->nvlinearcombination = &LinearCombination;
  ops->nvscaleaddmulti = &ScaleAddMulti;
  ops->nvdotprodmulti = &DotProdMulti;
  ops->nvlinearsumvectorarray = &LinearSumVectorArray;
  ops->nvscalevectorarray = &ScaleVectorArray;
  ops->nvconstvectorarray = &ConstVectorArray;
  ops->nvwrmsnormvectorarray = &WrmsNormVectorArray;
  ops->nvwrmsnormmaskvectorarray = &WrmsNormMaskVectorArray;
  ops->nvscaleaddmultivectorarray = &ScaleAddMultiVectorArray;
  ops->nvlinearcombinationvectorarray = &LinearCombinationVectorArray;
  // The local reductions (used by MPI-aware callers) on one process.
  ops->nvdotprodlocal = &DotProd;
  ops->nvmaxnormlocal = &MaxNorm;
  ops->nvminlocal = &Min;
  ops->nvl1normlocal = &L1Norm;
  ops->nvinvtestlocal = &InvTest;
  ops->nvwsqrsumlocal = &WSqrSum;
  ops->nvwsqrsummasklocal = &WSqrSumMask;
}

}  // namespace tra
