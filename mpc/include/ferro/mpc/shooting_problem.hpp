#pragma once
// What the Ipopt adapter (ShootingTnlp) and the real-time solve (RealTimeShooting) need from a
// multiple-shooting optimal-control problem on the coil currents. Layout of the decision vector
// z, per interval k = 0..N-1: u_k (the 5 currents [A]) at stageSize() k, then the state x_{k+1}
// at stageSize() k + 5; x_0 is a parameter. Constraints: stateSize() per interval (the
// dynamics). Only the currents have bounds (± currentLimit()).

#include "ferro/model/types.hpp"

namespace ferro::mpc {

class ShootingProblem {
 public:
  virtual ~ShootingProblem() = default;

  virtual int intervals() const = 0;
  virtual int stateSize() const = 0;
  int stageSize() const { return kNumCoils + stateSize(); }
  int variableCount() const { return stageSize() * intervals(); }
  int constraintCount() const { return stateSize() * intervals(); }
  int controlOffset(int k) const { return stageSize() * k; }
  /// Offset of x_k, k >= 1.
  int stateOffset(int k) const { return stageSize() * (k - 1) + kNumCoils; }
  bool isCurrent(int i) const { return i % stageSize() < kNumCoils; }

  virtual double stepLength(int k) const = 0;
  virtual double currentLimit() const = 0;
  virtual int jacobianNonZeros() const = 0;
  virtual int hessianNonZeros() const = 0;

  /// Overwrites the states in z with the model's rollout of its controls from x_0.
  virtual void rolloutStates(double* z) = 0;
  virtual double objective(const double* z) = 0;
  virtual void objectiveGradient(const double* z, double* gradient) = 0;
  virtual void constraints(const double* z, double* c) = 0;
  virtual void jacobianStructure(int* rows, int* cols) const = 0;
  virtual void jacobianValues(const double* z, double* values) = 0;
  /// Lower triangle of the Lagrangian Hessian σ ∇²J + Σ λ ∇²c.
  virtual void hessianStructure(int* rows, int* cols) const = 0;
  virtual void hessianValues(const double* z, double objective_factor, const double* lambda, double* values) = 0;
};

}  // namespace ferro::mpc
