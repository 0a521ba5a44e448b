// tests/unit/tracking/fixed_ekf_test.cpp — Q24 saturation, the corrected Jacobian of Eq. (9), and the fixed-point EKF vs a double reference.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "firmware/ekf.hpp"
#include "firmware/fixed.hpp"

namespace hc::fw {
namespace {

TEST(TrackFixed, ArithmeticRoundsAndSaturates) {
  EXPECT_EQ((Q24::from_int(3) * Q24::from_int(-7)).round_int(), -21);
  EXPECT_NEAR((Q24::from_double(1.5) / Q24::from_double(0.25)).to_double(), 6.0, 1e-6);
  EXPECT_EQ(Q24::from_fraction(40, 4).round_int(), 3);  // 2.5 rounds away from zero
  EXPECT_EQ(Q24::from_fraction(-40, 4).round_int(), -3);
  const Q24 big = Q24::from_int(Q24::kMax >> Q24::kFracBits);
  EXPECT_TRUE((big * big).saturated());
  EXPECT_GT((big * big).raw, 0);
  EXPECT_LT((big * -big).raw, 0);
  EXPECT_TRUE((big + big).saturated());
  EXPECT_TRUE((-big - big).saturated());
  EXPECT_EQ((Q24::from_int(5) / Q24{}).raw, Q24::kMax);   // x/0 saturates toward the sign
  EXPECT_EQ((Q24::from_int(-5) / Q24{}).raw, Q24::kMin);
  EXPECT_EQ((Q24{} / Q24{}).raw, 0);
  EXPECT_TRUE(Q24::from_int(std::int64_t{1} << 50).saturated());
  EXPECT_EQ((-Q24::from_raw(Q24::kMin)).raw, Q24::kMax);
}

EkfModel<double> model_d() {
  EkfModel<double> m;
  m.f_px = 400;
  m.u0_px = 320;
  m.v0_px = 240;
  m.bf_mmpx = 120.0 * 400;
  const double acc = 3000.0 / (30 * 30);
  m.q_acc = acc * acc;
  m.r_u = m.r_v = 1.5 * 1.5;
  m.r_d = 0.25 * 0.25;
  m.var_v0 = (1500.0 / 30) * (1500.0 / 30);
  m.min_z_mm = 300;
  return m;
}

EkfModel<Q24> to_fixed(const EkfModel<double>& d) {
  EkfModel<Q24> m;
  m.f_px = Q24::from_double(d.f_px);
  m.u0_px = Q24::from_double(d.u0_px);
  m.v0_px = Q24::from_double(d.v0_px);
  m.bf_mmpx = Q24::from_double(d.bf_mmpx);
  m.q_acc = Q24::from_double(d.q_acc);
  m.r_u = Q24::from_double(d.r_u);
  m.r_v = Q24::from_double(d.r_v);
  m.r_d = Q24::from_double(d.r_d);
  m.var_v0 = Q24::from_double(d.var_v0);
  m.min_z_mm = Q24::from_double(d.min_z_mm);
  return m;
}

// Eq. (10) as printed is wrong in its third row; ours is derived from Eq. (9). Check every entry
// against central differences of f(x).
TEST(TrackEkf, JacobianMatchesNumericalDerivativeOfEq9) {
  const EkfModel<double> m = model_d();
  const double states[][6] = {{500, 10, -300, 0, 4000, -20}, {-1200, 0, 800, 5, 2500, 0}, {0, 0, 0, 0, 9000, 0}};
  for (const auto& x0 : states) {
    EkfState<double> s{};
    for (int i = 0; i < 6; ++i) s.x[i] = x0[i];
    double H[3][6];
    ekf_jacobian(m, s, H);
    for (int c = 0; c < 6; ++c) {
      const double h = 1e-3;
      EkfState<double> sp = s, sm = s;
      sp.x[c] += h;
      sm.x[c] -= h;
      const EkfMeas<double> fp = ekf_project(m, sp), fm = ekf_project(m, sm);
      const double num[3] = {(fp.u - fm.u) / (2 * h), (fp.v - fm.v) / (2 * h), (fp.d - fm.d) / (2 * h)};
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(H[r][c], num[r], 1e-6 + 1e-6 * std::fabs(num[r])) << r << "," << c;
    }
    EXPECT_EQ(H[2][0], 0.0);  // d does not depend on x or y (the printed Eq. (10) says otherwise)
    EXPECT_EQ(H[2][2], 0.0);
  }
}

EkfMeas<double> observe(const EkfModel<double>& m, double x, double y, double z) {
  return {x * m.f_px / z + m.u0_px, y * m.f_px / z + m.v0_px, m.bf_mmpx / z};
}

// The fixed-point filter and the double reference see the same (quantised) measurements of a
// person wandering in front of the camera for 10,000 frames.
TEST(TrackEkf, FixedPointStaysWithin5mmOfDoubleReferenceOver10000Frames) {
  const EkfModel<double> md = model_d();
  const EkfModel<Q24> mq = to_fixed(md);
  std::mt19937 rng(7);
  std::normal_distribution<double> n_uv(0, 1.5), n_d(0, 0.25), n_acc(0, 2.0);
  double x = 0, y = 200, z = 5000, vx = 20, vy = 0, vz = -15;
  auto quant = [&](double x_, double y_, double z_) {
    EkfMeas<double> t = observe(md, x_, y_, z_);
    // Measurements arrive in 1/16 px, as the labeling stage reports them.
    const std::int64_t u_q4 = std::llround((t.u + n_uv(rng)) * 16), v_q4 = std::llround((t.v + n_uv(rng)) * 16),
                       d_q4 = std::max<std::int64_t>(4, std::llround((t.d + n_d(rng)) * 16));
    return std::array<std::int64_t, 3>{u_q4, v_q4, d_q4};
  };
  auto zq = quant(x, y, z);
  EkfState<double> sd;
  EkfState<Q24> sq;
  ekf_init(md, EkfMeas<double>{zq[0] / 16.0, zq[1] / 16.0, zq[2] / 16.0}, sd);
  ekf_init(mq, EkfMeas<Q24>{Q24::from_fraction(zq[0], 4), Q24::from_fraction(zq[1], 4), Q24::from_fraction(zq[2], 4)},
           sq);
  double max_err = 0, max_track_err = 0;
  for (int k = 0; k < 10000; ++k) {
    vx += n_acc(rng);
    vz += n_acc(rng);
    if (std::fabs(x) > 2000) vx = -0.5 * vx - (x > 0 ? 5 : -5);
    if (z > 8000 || z < 2500) vz = -0.5 * vz + (z < 2500 ? 5 : -5);
    vx = std::clamp(vx, -60.0, 60.0);
    vz = std::clamp(vz, -60.0, 60.0);
    x += vx;
    y += vy;
    z += vz;
    ekf_predict(md, sd);
    ekf_predict(mq, sq);
    if (k % 50 < 45) {  // now and then no measurement: predict only
      zq = quant(x, y, z);
      EkfInnovation<double> id;
      EkfInnovation<Q24> iq;
      ekf_innovate(md, sd, EkfMeas<double>{zq[0] / 16.0, zq[1] / 16.0, zq[2] / 16.0}, id);
      ekf_innovate(mq, sq,
                   EkfMeas<Q24>{Q24::from_fraction(zq[0], 4), Q24::from_fraction(zq[1], 4),
                                Q24::from_fraction(zq[2], 4)},
                   iq);
      ASSERT_TRUE(id.ok);
      ASSERT_TRUE(iq.ok) << "frame " << k;
      EXPECT_NEAR(ekf_mahalanobis2(iq).to_double(), ekf_mahalanobis2(id), 1e-3 + 1e-3 * ekf_mahalanobis2(id));
      ekf_update(sd, id);
      ekf_update(sq, iq);
    }
    for (int i = 0; i < 6; i += 2) {
      ASSERT_FALSE(sq.x[i].saturated());
      max_err = std::max(max_err, std::fabs(sq.x[i].to_double() - sd.x[i]));
    }
    for (int i = 0; i < 6; ++i) ASSERT_GT(sq.P[i][i].raw, 0) << "frame " << k;
    max_track_err = std::max(max_track_err, std::fabs(sd.x[4] - z));
  }
  EXPECT_LE(max_err, 5.0) << "max |fixed - double| position, mm";
  // Not divergent: the reference follows the person (z error at up to 8 m with 0.25 px noise).
  EXPECT_LT(max_track_err, 1000.0);
  RecordProperty("max_fixed_vs_double_mm", std::to_string(max_err));
  std::printf("fixed vs double EKF: max position difference %.4f mm over 10000 frames\n", max_err);
}

}  // namespace
}  // namespace hc::fw
