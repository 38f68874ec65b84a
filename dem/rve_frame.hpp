// The RVE frame's phase of a DEM step (design.md "RVE frame"): from the frame Q
// and lattice L at the start of a step under the lab grad v, the frame, lattice
// and drift maps at its end. A free function of the state it reads; Rve::advance
// re-bases a thin box first and commits the result (dem/rve.cpp).
#pragma once

#include "dem/lattice.hpp"

namespace talus::dem {

// The axial vector w of a skew W (W y = w × y).
inline Vec3 axial(const Mat3& W) { return Vec3(W(2, 1), W(0, 2), W(1, 0)); }

// One step of the frame and the drift maps of that step. For a lab G constant
// over the step the linear part of the motion, ẋ = c + G x, ċ = −G c, has the
// flow x ← e^{G dt} x + (dt I + G² dt³/6 + …) c, c ← e^{−G dt} c; in the frame
// (x' = Qᵀx, c' = Qᵀc, Q_next = Q R) that is x' ← (I + U dt) x' + dt Rᵀ c'
// (to O(dt³); I + U dt = L_next L⁻¹ keeps the lattice points on the flow
// exactly), c' ← Rᵀ e^{−G' dt} c' (exact: the shear and Coriolis factor of
// −(U' + 2W') c'), and the lab spin is kept: with ω' = Qᵀω − w' the state,
// ω' ← Rᵀ (ω' + w'_0) − w'_1 (w' of the step's start and end frames).
struct FrameStep {
  Mat3 L, Lr, Q, W;  // lattice, imaging lattice and frame after the step; W' at its start
  Vec3 w0, w1;       // axial vectors of W' in the start and end frames
  Mat3 U1, W1;       // U', W' in the end frame (the rates the step's forces are evaluated with)
  Mat3 U;            // lattice rate of the step, (L_next − L) L⁻¹ / dt (upper triangular)
  Mat3 Rt;           // Rᵀ = Q_nextᵀ Q: frame components before → after the step
  Mat3 C;            // Rᵀ e^{−G' dt}: the peculiar velocity map of the drift
};

// exp(±G dt) of the lab grad v over one step: G is constant over an advance()
// call, so they are computed once a call; in a frame Q, exp(±G' dt) = Qᵀ exp(±G dt) Q
// (G' = Qᵀ G Q), which the frame step rotates instead of two matrix exponentials
// a substep. A nilpotent G of square zero (every seed shear) ends the series at I ± G dt.
struct FlowExponentials {
  Mat3 forward = Mat3::Identity();   // exp(G dt)
  Mat3 backward = Mat3::Identity();  // exp(−G dt)
};
FlowExponentials flow_exponentials(const Mat3& grad_v, double dt);

// The step of `dt` (s) from frame Q and lattice L, whose rates under `grad_v`
// (1/s) are U' = `U` and W' = `W` (frame_rates), `e` the exponentials of that
// grad_v and dt; `reduction` the imaging basis of the last neighbour build.
// Pure: the caller checks the box of f.L.
FrameStep step_frame(const Mat3& grad_v, const FlowExponentials& e, const Mat3& Q, const Mat3& L, const Mat3& U,
                     const Mat3& W, const LatticeReduction& reduction, double dt);

}  // namespace talus::dem
