#include "dem/rve_frame.hpp"

namespace talus::dem {

FlowExponentials flow_exponentials(const Mat3& grad_v, double dt) {
  const Mat3 Gdt = grad_v * dt;
  if ((Gdt * Gdt).isZero(0.0)) return {Mat3::Identity() + Gdt, Mat3::Identity() - Gdt};
  return {matrix_exponential(Gdt), matrix_exponential(-Gdt)};
}

FrameStep step_frame(const Mat3& grad_v, const FlowExponentials& e, const Mat3& Q, const Mat3& L, const Mat3& U,
                     const Mat3& W, const LatticeReduction& reduction, double dt) {
  FrameStep f;
  f.W = W;
  f.w0 = axial(W);
  // Upper-triangular G' (W' = 0) or a spin alone (U' = 0): the first-order
  // update is exact (simple shear) or leaves L untouched; otherwise step the
  // lattice and frame exactly (a turning frame makes (I + U'dt) first order).
  const bool turns = !W.isZero(0.0);
  f.U = U;  // in: U' of the step start; out: the lattice rate of the step
  if (!turns || U.isZero(0.0)) {
    f.L = (Mat3::Identity() + dt * U) * L;
    const Mat3 R = turns ? rotation_increment(W, dt) : Mat3::Identity();  // exp(0) = I: the frame stays
    f.Q = turns ? Mat3(Q * R) : Q;
    f.Rt = R.transpose();
  } else {
    exact_frame_step(e.forward, Q, L, dt, f.U, f.Q, f.L);
    f.Rt = f.Q.transpose() * Q;
  }
  f.W1 = W;  // the frame did not turn: its rates are the start's
  if (turns) frame_rates(grad_v, f.Q, f.U1, f.W1);
  else f.U1 = U;
  f.w1 = axial(f.W1);
  f.Lr = reduced_lattice(f.L, reduction);
  // C = Rᵀ e^{−G' dt}. A spin alone: e^{−W' dt} = Rᵀ (Rodrigues, orthogonal; Q, a
  // product of increments, need not be to the last ulp, so it is left out).
  // Otherwise Q_nextᵀ e^{−G dt} Q (Q from the QR: orthonormal); without a turn that is
  // e^{−U' dt}, upper triangular: its lower zeros exact (Q = I: the product with I is exact).
  if (turns && U.isZero(0.0)) {
    f.C = f.Rt * f.Rt;
  } else {
    f.C = f.Q.transpose() * (e.backward * Q);
    if (!turns) f.C(1, 0) = f.C(2, 0) = f.C(2, 1) = 0.0;
  }
  return f;
}

}  // namespace talus::dem
