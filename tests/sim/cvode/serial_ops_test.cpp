// The compiled serial vector kernels (src/sim/cvode/serial_ops) against SUNDIALS'
// own serial implementation: every operation CVODE can call, on random
// vectors, with and without aliasing of the output, must give bit for bit
// the same numbers (so the integrator takes the same steps).
#include "sim/cvode/serial_ops.hpp"

#include <gtest/gtest.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <cstring>
#include <random>
#include <vector>

namespace tra {
namespace {

constexpr int kLen = 7;   // the continuous mode's state; odd, so no loop is a multiple of 2 or 4
constexpr int kVecs = 6;  // vectors per array

class SerialOpsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(SUNContext_Create(nullptr, &ctx_), 0);
    ref_tmpl_ = N_VNew_Serial(kLen, ctx_);
    fast_tmpl_ = N_VNew_Serial(kLen, ctx_);
    ASSERT_EQ(N_VEnableFusedOps_Serial(ref_tmpl_, SUNTRUE), 0);
    ASSERT_EQ(N_VEnableFusedOps_Serial(fast_tmpl_, SUNTRUE), 0);
    UseCompiledSerialOps(fast_tmpl_);
  }
  void TearDown() override {
    for (N_Vector v : owned_) N_VDestroy(v);
    N_VDestroy(ref_tmpl_);
    N_VDestroy(fast_tmpl_);
    SUNContext_Free(&ctx_);
  }

  // A pair of vectors with the same random contents, one of each kind. Some
  // entries are exact zeros, ones and negative.
  struct Pair {
    N_Vector ref, fast;
  };
  Pair Random() {
    Pair p{N_VClone(ref_tmpl_), N_VClone(fast_tmpl_)};
    owned_.push_back(p.ref);
    owned_.push_back(p.fast);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int i = 0; i < kLen; ++i) {
      double x = u(rng_);
      if (i == 2) x = 0.0;
      if (i == 4) x = 1.0;
      NV_Ith_S(p.ref, i) = NV_Ith_S(p.fast, i) = x;
    }
    return p;
  }

  static void ExpectSame(N_Vector ref, N_Vector fast, const char* what) {
    for (int i = 0; i < kLen; ++i) {
      const double a = NV_Ith_S(ref, i), b = NV_Ith_S(fast, i);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << " entry " << i << ": " << a << " vs " << b;
    }
  }
  static void ExpectSame(double a, double b, const char* what) {
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << ": " << a << " vs " << b;
  }

  SUNContext ctx_ = nullptr;
  N_Vector ref_tmpl_ = nullptr, fast_tmpl_ = nullptr;
  std::vector<N_Vector> owned_;
  std::mt19937_64 rng_{12345};
};

TEST_F(SerialOpsTest, ClonesInheritTheKernels) {
  N_Vector c = N_VClone(fast_tmpl_);
  EXPECT_EQ(c->ops->nvlinearsum, fast_tmpl_->ops->nvlinearsum);
  EXPECT_NE(c->ops->nvlinearsum, ref_tmpl_->ops->nvlinearsum);
  EXPECT_EQ(N_VGetVectorID(c), SUNDIALS_NVEC_SERIAL);
  N_VDestroy(c);
}

TEST_F(SerialOpsTest, RefusesANonSerialVector) { EXPECT_THROW(UseCompiledSerialOps(nullptr), std::invalid_argument); }

TEST_F(SerialOpsTest, LinearSumInEveryCaseAndAliasing) {
  const double coeffs[] = {1.0, -1.0, 0.0, 0.37, -2.5};
  for (double a : coeffs) {
    for (double b : coeffs) {
      for (int alias = 0; alias < 3; ++alias) {  // z separate, z = x, z = y
        Pair x = Random(), y = Random(), z = Random();
        Pair& out = alias == 1 ? x : (alias == 2 ? y : z);
        N_VLinearSum(a, x.ref, b, y.ref, out.ref);
        N_VLinearSum(a, x.fast, b, y.fast, out.fast);
        ExpectSame(out.ref, out.fast, "N_VLinearSum");
      }
      // a == -b and a == b with equal magnitudes
      Pair x = Random(), y = Random(), z = Random();
      N_VLinearSum(a, x.ref, -a, y.ref, z.ref);
      N_VLinearSum(a, x.fast, -a, y.fast, z.fast);
      ExpectSame(z.ref, z.fast, "N_VLinearSum a == -b");
      N_VLinearSum(b, x.ref, b, y.ref, z.ref);
      N_VLinearSum(b, x.fast, b, y.fast, z.fast);
      ExpectSame(z.ref, z.fast, "N_VLinearSum a == b");
    }
  }
}

TEST_F(SerialOpsTest, ElementwiseOperations) {
  for (double c : {1.0, -1.0, 0.0, 3.25}) {
    for (bool in_place : {false, true}) {
      Pair x = Random(), z = Random();
      Pair& out = in_place ? x : z;
      N_VScale(c, x.ref, out.ref);
      N_VScale(c, x.fast, out.fast);
      ExpectSame(out.ref, out.fast, "N_VScale");
    }
    Pair z = Random();
    N_VConst(c, z.ref);
    N_VConst(c, z.fast);
    ExpectSame(z.ref, z.fast, "N_VConst");
    Pair x = Random(), w = Random();
    N_VAddConst(x.ref, c, w.ref);
    N_VAddConst(x.fast, c, w.fast);
    ExpectSame(w.ref, w.fast, "N_VAddConst");
    N_VCompare(c, x.ref, w.ref);
    N_VCompare(c, x.fast, w.fast);
    ExpectSame(w.ref, w.fast, "N_VCompare");
  }
  Pair x = Random(), y = Random(), z = Random();
  NV_Ith_S(y.ref, 2) = NV_Ith_S(y.fast, 2) = 0.5;  // no division by zero in N_VDiv
  N_VProd(x.ref, y.ref, z.ref);
  N_VProd(x.fast, y.fast, z.fast);
  ExpectSame(z.ref, z.fast, "N_VProd");
  N_VDiv(x.ref, y.ref, z.ref);
  N_VDiv(x.fast, y.fast, z.fast);
  ExpectSame(z.ref, z.fast, "N_VDiv");
  N_VAbs(x.ref, z.ref);
  N_VAbs(x.fast, z.fast);
  ExpectSame(z.ref, z.fast, "N_VAbs");
  N_VInv(y.ref, z.ref);
  N_VInv(y.fast, z.fast);
  ExpectSame(z.ref, z.fast, "N_VInv");
  // InvTest with a zero entry: false, and the other entries inverted.
  Pair zero = Random(), out = Random();
  EXPECT_EQ(N_VInvTest(zero.ref, out.ref), N_VInvTest(zero.fast, out.fast));
  EXPECT_FALSE(N_VInvTest(zero.fast, out.fast));
  ExpectSame(out.ref, out.fast, "N_VInvTest");
}

TEST_F(SerialOpsTest, Reductions) {
  Pair x = Random(), w = Random(), id = Random();
  ExpectSame(N_VDotProd(x.ref, w.ref), N_VDotProd(x.fast, w.fast), "N_VDotProd");
  ExpectSame(N_VMaxNorm(x.ref), N_VMaxNorm(x.fast), "N_VMaxNorm");
  ExpectSame(N_VWrmsNorm(x.ref, w.ref), N_VWrmsNorm(x.fast, w.fast), "N_VWrmsNorm");
  ExpectSame(N_VWrmsNormMask(x.ref, w.ref, id.ref), N_VWrmsNormMask(x.fast, w.fast, id.fast), "N_VWrmsNormMask");
  ExpectSame(N_VMin(x.ref), N_VMin(x.fast), "N_VMin");
  ExpectSame(N_VWL2Norm(x.ref, w.ref), N_VWL2Norm(x.fast, w.fast), "N_VWL2Norm");
  ExpectSame(N_VL1Norm(x.ref), N_VL1Norm(x.fast), "N_VL1Norm");
  ExpectSame(N_VWSqrSumLocal(x.ref, w.ref), N_VWSqrSumLocal(x.fast, w.fast), "N_VWSqrSumLocal");
  ExpectSame(N_VWSqrSumMaskLocal(x.ref, w.ref, id.ref), N_VWSqrSumMaskLocal(x.fast, w.fast, id.fast),
             "N_VWSqrSumMaskLocal");
  // The masked norm must really mask: with an all-negative id it is zero.
  N_VConst(-1.0, id.fast);
  EXPECT_EQ(N_VWrmsNormMask(x.fast, w.fast, id.fast), 0.0);
}

TEST_F(SerialOpsTest, FusedOperations) {
  double c[kVecs] = {1.0, -0.5, 2.0, -1.0, 0.125, 3.0};
  for (int nvec = 1; nvec <= kVecs; ++nvec) {
    for (int mode = 0; mode < 3; ++mode) {  // z separate; z = X[0] with c0 = 1; z = X[0] with c0 != 1
      c[0] = mode == 2 ? 0.75 : 1.0;
      std::vector<Pair> X;
      for (int i = 0; i < nvec; ++i) X.push_back(Random());
      Pair z = mode == 0 ? Random() : X[0];
      std::vector<N_Vector> xr, xf;
      for (const Pair& p : X) {
        xr.push_back(p.ref);
        xf.push_back(p.fast);
      }
      ASSERT_EQ(N_VLinearCombination(nvec, c, xr.data(), z.ref), 0);
      ASSERT_EQ(N_VLinearCombination(nvec, c, xf.data(), z.fast), 0);
      ExpectSame(z.ref, z.fast, "N_VLinearCombination");
    }
    for (bool in_place : {false, true}) {
      Pair x = Random();
      std::vector<Pair> Y, Z;
      std::vector<N_Vector> yr, yf, zr, zf;
      for (int i = 0; i < nvec; ++i) {
        Y.push_back(Random());
        Z.push_back(in_place ? Y.back() : Random());
        yr.push_back(Y.back().ref);
        yf.push_back(Y.back().fast);
        zr.push_back(Z.back().ref);
        zf.push_back(Z.back().fast);
      }
      ASSERT_EQ(N_VScaleAddMulti(nvec, c, x.ref, yr.data(), in_place ? yr.data() : zr.data()), 0);
      ASSERT_EQ(N_VScaleAddMulti(nvec, c, x.fast, yf.data(), in_place ? yf.data() : zf.data()), 0);
      for (int i = 0; i < nvec; ++i) ExpectSame(Z[i].ref, Z[i].fast, "N_VScaleAddMulti");
      double dr[kVecs], df[kVecs];
      ASSERT_EQ(N_VDotProdMulti(nvec, x.ref, yr.data(), dr), 0);
      ASSERT_EQ(N_VDotProdMulti(nvec, x.fast, yf.data(), df), 0);
      for (int i = 0; i < nvec; ++i) ExpectSame(dr[i], df[i], "N_VDotProdMulti");
    }
  }
}

TEST_F(SerialOpsTest, VectorArrayOperations) {
  double c[kVecs] = {1.0, -0.5, 2.0, -1.0, 0.125, 3.0};
  for (int nvec = 1; nvec <= kVecs; ++nvec) {
    auto make = [&](std::vector<N_Vector>& r, std::vector<N_Vector>& f) {
      for (int i = 0; i < nvec; ++i) {
        Pair p = Random();
        r.push_back(p.ref);
        f.push_back(p.fast);
      }
    };
    std::vector<N_Vector> xr, xf, yr, yf, zr, zf, wr, wf;
    make(xr, xf);
    make(yr, yf);
    make(zr, zf);
    make(wr, wf);
    for (double a : {1.0, -1.0, 0.3}) {
      for (double b : {1.0, -1.0, 0.3, -0.3}) {
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, xr.data(), b, yr.data(), zr.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, xf.data(), b, yf.data(), zf.data()), 0);
        for (int i = 0; i < nvec; ++i) ExpectSame(zr[i], zf[i], "N_VLinearSumVectorArray");
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, xr.data(), b, yr.data(), yr.data()), 0);
        ASSERT_EQ(N_VLinearSumVectorArray(nvec, a, xf.data(), b, yf.data(), yf.data()), 0);
        for (int i = 0; i < nvec; ++i) ExpectSame(yr[i], yf[i], "N_VLinearSumVectorArray (Z = Y)");
      }
    }
    ASSERT_EQ(N_VScaleVectorArray(nvec, c, xr.data(), zr.data()), 0);
    ASSERT_EQ(N_VScaleVectorArray(nvec, c, xf.data(), zf.data()), 0);
    for (int i = 0; i < nvec; ++i) ExpectSame(zr[i], zf[i], "N_VScaleVectorArray");
    ASSERT_EQ(N_VScaleVectorArray(nvec, c, xr.data(), xr.data()), 0);
    ASSERT_EQ(N_VScaleVectorArray(nvec, c, xf.data(), xf.data()), 0);
    for (int i = 0; i < nvec; ++i) ExpectSame(xr[i], xf[i], "N_VScaleVectorArray (in place)");
    ASSERT_EQ(N_VConstVectorArray(nvec, -0.25, wr.data()), 0);
    ASSERT_EQ(N_VConstVectorArray(nvec, -0.25, wf.data()), 0);
    for (int i = 0; i < nvec; ++i) ExpectSame(wr[i], wf[i], "N_VConstVectorArray");
    double nr[kVecs], nf[kVecs];
    ASSERT_EQ(N_VWrmsNormVectorArray(nvec, xr.data(), yr.data(), nr), 0);
    ASSERT_EQ(N_VWrmsNormVectorArray(nvec, xf.data(), yf.data(), nf), 0);
    for (int i = 0; i < nvec; ++i) ExpectSame(nr[i], nf[i], "N_VWrmsNormVectorArray");
    ASSERT_EQ(N_VWrmsNormMaskVectorArray(nvec, xr.data(), yr.data(), zr[0], nr), 0);
    ASSERT_EQ(N_VWrmsNormMaskVectorArray(nvec, xf.data(), yf.data(), zf[0], nf), 0);
    for (int i = 0; i < nvec; ++i) ExpectSame(nr[i], nf[i], "N_VWrmsNormMaskVectorArray");

    // Sums over nsum arrays of nvec vectors.
    for (int nsum = 1; nsum <= 3; ++nsum) {
      std::vector<std::vector<N_Vector>> Yr(nsum), Yf(nsum), Zr(nsum), Zf(nsum);
      std::vector<N_Vector*> pyr, pyf, pzr, pzf;
      for (int j = 0; j < nsum; ++j) {
        make(Yr[j], Yf[j]);
        make(Zr[j], Zf[j]);
        pyr.push_back(Yr[j].data());
        pyf.push_back(Yf[j].data());
        pzr.push_back(Zr[j].data());
        pzf.push_back(Zf[j].data());
      }
      ASSERT_EQ(N_VScaleAddMultiVectorArray(nvec, nsum, c, xr.data(), pyr.data(), pzr.data()), 0);
      ASSERT_EQ(N_VScaleAddMultiVectorArray(nvec, nsum, c, xf.data(), pyf.data(), pzf.data()), 0);
      for (int j = 0; j < nsum; ++j)
        for (int i = 0; i < nvec; ++i) ExpectSame(Zr[j][i], Zf[j][i], "N_VScaleAddMultiVectorArray");
      ASSERT_EQ(N_VScaleAddMultiVectorArray(nvec, nsum, c, xr.data(), pyr.data(), pyr.data()), 0);
      ASSERT_EQ(N_VScaleAddMultiVectorArray(nvec, nsum, c, xf.data(), pyf.data(), pyf.data()), 0);
      for (int j = 0; j < nsum; ++j)
        for (int i = 0; i < nvec; ++i) ExpectSame(Yr[j][i], Yf[j][i], "N_VScaleAddMultiVectorArray (Z = Y)");
      ASSERT_EQ(N_VLinearCombinationVectorArray(nvec, nsum, c, pyr.data(), zr.data()), 0);
      ASSERT_EQ(N_VLinearCombinationVectorArray(nvec, nsum, c, pyf.data(), zf.data()), 0);
      for (int i = 0; i < nvec; ++i) ExpectSame(zr[i], zf[i], "N_VLinearCombinationVectorArray");
    }
  }
}

}  // namespace
}  // namespace tra
