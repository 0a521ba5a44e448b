// firmware/ekf.hpp — the EKF of Sec. 4 (state x,vx,y,vy,z,vz; measurement u,v,d), templated on the scalar.
#pragma once
#include <cstdint>

#include "firmware/fixed.hpp"

namespace hc::fw {

// Units: mm and mm per frame (dt = one frame, so Phi of Eq. (6) has ones off the diagonal),
// u, v, d in pixels. The firmware uses S = Q24; the tests instantiate S = double as the reference.
template <typename S>
struct EkfModel {
  S f_px;            // f / p
  S u0_px, v0_px;
  S bf_mmpx;         // b * f / p
  S q_acc;           // process noise: variance of the acceleration, (mm/frame^2)^2
  S r_u, r_v, r_d;   // measurement noise variances, px^2
  S var_v0;          // initial velocity variance, (mm/frame)^2
  S min_z_mm;        // z is kept at or above this in f(x) and J (a state behind the camera is invalid)
};

template <typename S>
struct EkfState {
  S x[6];     // x, vx, y, vy, z, vz
  S P[6][6];
};

template <typename S>
struct EkfMeas {
  S u, v, d;  // px
};

// Scratch of one update: innovation covariance factors (for gating) and the Jacobian.
template <typename S>
struct EkfInnovation {
  S y[3];              // z - f(x)
  S H[3][6];           // Jacobian of Eq. (9) at x
  S L10, L20, L21;     // S = L D L^T
  S D[3];
  bool ok = false;     // false when S is not positive definite (the track should be dropped)
};

template <typename S>
inline S ekf_max(S a, S b) {
  return a < b ? b : a;
}

// State from one measurement: inverse of Eq. (9); velocity 0 with var_v0; position variances from
// the measurement noise carried through the inverse (first order).
template <typename S>
void ekf_init(const EkfModel<S>& m, const EkfMeas<S>& z, EkfState<S>& s) {
  using O = ScalarOps<S>;
  const S zero = O::zero();
  const S d = ekf_max(z.d, O::from_fraction(1, 4));
  const S zz = m.bf_mmpx / d;
  const S du = z.u - m.u0_px, dv = z.v - m.v0_px;
  for (auto& row : s.P)
    for (auto& e : row) e = zero;
  s.x[0] = zz * du / m.f_px;
  s.x[2] = zz * dv / m.f_px;
  s.x[4] = zz;
  s.x[1] = s.x[3] = s.x[5] = zero;
  const S dz_dd = zz / d;            // |dz/dd| = bf/d^2 = z/d
  const S var_z = dz_dd * dz_dd * m.r_d;
  const S zf = zz / m.f_px;
  const S uf = du / m.f_px, vf = dv / m.f_px;
  s.P[0][0] = zf * zf * m.r_u + uf * uf * var_z;
  s.P[2][2] = zf * zf * m.r_v + vf * vf * var_z;
  s.P[4][4] = var_z;
  s.P[0][4] = s.P[4][0] = uf * var_z;
  s.P[2][4] = s.P[4][2] = vf * var_z;
  s.P[0][2] = s.P[2][0] = uf * vf * var_z;
  s.P[1][1] = s.P[3][3] = s.P[5][5] = m.var_v0;
}

// x <- Phi x, P <- Phi P Phi^T + Q (Eq. (6), white-noise acceleration per axis).
template <typename S>
void ekf_predict(const EkfModel<S>& m, EkfState<S>& s) {
  using O = ScalarOps<S>;
  for (int a = 0; a < 6; a += 2) s.x[a] = s.x[a] + s.x[a + 1];
  // Phi P: row a (position) += row a+1 (velocity).
  for (int a = 0; a < 6; a += 2)
    for (int j = 0; j < 6; ++j) s.P[a][j] = s.P[a][j] + s.P[a + 1][j];
  // (Phi P) Phi^T: column a += column a+1.
  for (int i = 0; i < 6; ++i)
    for (int a = 0; a < 6; a += 2) s.P[i][a] = s.P[i][a] + s.P[i][a + 1];
  const S q_pp = m.q_acc / O::from_int(4), q_pv = m.q_acc / O::from_int(2);
  for (int a = 0; a < 6; a += 2) {
    s.P[a][a] = s.P[a][a] + q_pp;
    s.P[a][a + 1] = s.P[a][a + 1] + q_pv;
    s.P[a + 1][a] = s.P[a + 1][a] + q_pv;
    s.P[a + 1][a + 1] = s.P[a + 1][a + 1] + m.q_acc;
  }
}

// f(x) of Eq. (9): u = x f/z + u0, v = y f/z + v0, d = b f / z.
template <typename S>
EkfMeas<S> ekf_project(const EkfModel<S>& m, const EkfState<S>& s) {
  const S z = ekf_max(s.x[4], m.min_z_mm);
  const S fz = m.f_px / z;
  return {s.x[0] * fz + m.u0_px, s.x[2] * fz + m.v0_px, m.bf_mmpx / z};
}

// The Jacobian of Eq. (9) (Eq. (10) corrected): rows u, v, d; columns x, vx, y, vy, z, vz.
//   du/dx = f/z, du/dz = -x f / z^2;  dv/dy = f/z, dv/dz = -y f / z^2;  dd/dz = -b f / z^2;
// every other entry is 0 (d depends on z alone, and nothing on the velocities).
template <typename S>
void ekf_jacobian(const EkfModel<S>& m, const EkfState<S>& s, S H[3][6]) {
  using O = ScalarOps<S>;
  const S z = ekf_max(s.x[4], m.min_z_mm);
  const S fz = m.f_px / z;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) H[r][c] = O::zero();
  H[0][0] = fz;
  H[0][4] = -(s.x[0] * fz / z);
  H[1][2] = fz;
  H[1][4] = -(s.x[2] * fz / z);
  H[2][4] = -(m.bf_mmpx / z / z);
}

// Innovation, Jacobian and S = H P H^T + R factored as L D L^T.
template <typename S>
void ekf_innovate(const EkfModel<S>& m, const EkfState<S>& s, const EkfMeas<S>& z, EkfInnovation<S>& in) {
  using O = ScalarOps<S>;
  const EkfMeas<S> h = ekf_project(m, s);
  in.y[0] = z.u - h.u;
  in.y[1] = z.v - h.v;
  in.y[2] = z.d - h.d;
  ekf_jacobian(m, s, in.H);
  S HP[3][6];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) {
      S acc = O::zero();
      for (int k = 0; k < 6; ++k) acc = acc + in.H[r][k] * s.P[k][c];
      HP[r][c] = acc;
    }
  S Sm[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      S acc = O::zero();
      for (int k = 0; k < 6; ++k) acc = acc + HP[r][k] * in.H[c][k];
      Sm[r][c] = acc;
    }
  Sm[0][0] = Sm[0][0] + m.r_u;
  Sm[1][1] = Sm[1][1] + m.r_v;
  Sm[2][2] = Sm[2][2] + m.r_d;
  // LDL^T of the symmetric 3x3 (the lower triangle is used).
  in.D[0] = Sm[0][0];
  in.ok = in.D[0] > O::zero();
  if (!in.ok) return;
  in.L10 = Sm[1][0] / in.D[0];
  in.L20 = Sm[2][0] / in.D[0];
  in.D[1] = Sm[1][1] - in.L10 * in.L10 * in.D[0];
  in.ok = in.D[1] > O::zero();
  if (!in.ok) return;
  in.L21 = (Sm[2][1] - in.L20 * in.L10 * in.D[0]) / in.D[1];
  in.D[2] = Sm[2][2] - in.L20 * in.L20 * in.D[0] - in.L21 * in.L21 * in.D[1];
  in.ok = in.D[2] > O::zero();
}

// Solves S out = b with the factored S.
template <typename S>
void ekf_solve(const EkfInnovation<S>& in, const S b[3], S out[3]) {
  // L w = b; D t = w; L^T out = t.
  const S w0 = b[0], w1 = b[1] - in.L10 * w0, w2 = b[2] - in.L20 * w0 - in.L21 * w1;
  const S t0 = w0 / in.D[0], t1 = w1 / in.D[1], t2 = w2 / in.D[2];
  out[2] = t2;
  out[1] = t1 - in.L21 * out[2];
  out[0] = t0 - in.L10 * out[1] - in.L20 * out[2];
}

// Squared Mahalanobis distance of the innovation, y^T S^-1 y.
template <typename S>
S ekf_mahalanobis2(const EkfInnovation<S>& in) {
  const S w0 = in.y[0], w1 = in.y[1] - in.L10 * w0, w2 = in.y[2] - in.L20 * w0 - in.L21 * w1;
  return w0 * w0 / in.D[0] + w1 * w1 / in.D[1] + w2 * w2 / in.D[2];
}

// K = P H^T S^-1; x <- x + K y; P <- P - K (H P), symmetrised.
template <typename S>
void ekf_update(EkfState<S>& s, const EkfInnovation<S>& in) {
  using O = ScalarOps<S>;
  S HP[3][6];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) {
      S acc = O::zero();
      for (int k = 0; k < 6; ++k) acc = acc + in.H[r][k] * s.P[k][c];
      HP[r][c] = acc;
    }
  // K^T = S^-1 (H P): solve column by column of HP (each a 3-vector).
  S Kt[3][6];
  for (int c = 0; c < 6; ++c) {
    const S b[3] = {HP[0][c], HP[1][c], HP[2][c]};
    S sol[3];
    ekf_solve(in, b, sol);
    for (int r = 0; r < 3; ++r) Kt[r][c] = sol[r];
  }
  for (int i = 0; i < 6; ++i) s.x[i] = s.x[i] + Kt[0][i] * in.y[0] + Kt[1][i] * in.y[1] + Kt[2][i] * in.y[2];
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) {
      const S kh = Kt[0][i] * HP[0][j] + Kt[1][i] * HP[1][j] + Kt[2][i] * HP[2][j];
      const S v = s.P[i][j] - kh;
      s.P[i][j] = v;
      s.P[j][i] = v;
    }
}

}  // namespace hc::fw
