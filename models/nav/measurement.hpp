#pragma once
/// @file measurement.hpp
/// Aiding measurement models of the inertial filters, for any dimension m, and the record of
/// one update. A model is bound to one measurement z (and its geometry: lever arm, mounting)
/// and evaluates, at a state x,
///   ν(x) = z ⊟ h(x)  (the innovation; ⊟ is the measurement space's difference, a NED offset
///                      for a position, the rotation vector log(z h⁻¹) for an attitude)
///   H(x) = ∂ν/∂δx    (δx = estimate − truth, error_state.hpp coordinates)
/// An extended filter linearizes once at its estimate; an unscented filter evaluates ν at
/// each of its sigma-point hypotheses.
///
/// The position, velocity and attitude models (the paper's eq. 28–29 and the third row of
/// eq. 27):
///  - position of a point at lever arm l_b (a GNSS antenna, or the EGI reference point seen
///    from the radar IMU): h = p ⊕ C_b_n l_b; ν = NED offset from h to z;
///    H = [−I, 0, [Cl×], 0, 0, 0, 0] (NED metres).
///  - Earth-relative velocity of that point: h = v + C_b_n (ω_eb_b × l_b),
///    ω_eb_b = ω_ib_b − C_n_b ω_ie_n; H = [0, −I, [C(ω_eb×l)×], 0, −C[l×], 0, −C[l×]diag(ω_ib)].
///    The paper's eq. 29 writes ω_ib − C_n_b ω_in; the Earth-relative velocity of a lever arm
///    needs ω_eb (the two differ by the transport rate, ω_en × Cl ≈ 3e-5 rad/s × |l|).
///  - attitude of a unit mounted with q_m_b (its axes → this IMU's body axes):
///    h = C_b_n C_m_b; ν = log(C_meas hᵀ) (NED rotation vector); H = [0, 0, −I, 0, ...].

#include <Eigen/Core>

#include "core/time.hpp"
#include "nav/nav_state.hpp"

namespace navmc::nav {

/// The largest measurement one update takes (a tightly coupled epoch of 24 satellites'
/// pseudoranges and rates fits); the buffers below hold it without heap allocation.
inline constexpr int kMaxMeasurementDim = 48;
using MeasVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxMeasurementDim, 1>;
using MeasMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeasurementDim,
                              kMaxMeasurementDim>;
using MeasJacobian =
    Eigen::Matrix<double, Eigen::Dynamic, kNumStates, Eigen::ColMajor, kMaxMeasurementDim, kNumStates>;

using Jacobian3 = Eigen::Matrix<double, 3, kNumStates>;

class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;
  virtual int dim() const = 0;
  /// ν(x) into nu (dim() rows).
  virtual void innovation(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu) const = 0;
  /// ν(x) and H(x) into nu (dim() rows) and H (dim() × kNumStates, all of it written).
  virtual void linearize(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu, Eigen::Ref<Eigen::MatrixXd> H) const = 0;
  /// The same model as one of three rows with fixed-size storage, or nullptr.
  virtual const class MeasurementModel3* three_rows() const { return nullptr; }
};

/// A model of three rows, linearized into fixed-size storage (the hot path of the extended
/// filter); the generic linearize() goes through it.
class MeasurementModel3 : public MeasurementModel {
 public:
  int dim() const final { return 3; }
  void innovation(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu) const final { nu = innovation3(x); }
  void linearize(const InsState& x, Eigen::Ref<Eigen::VectorXd> nu, Eigen::Ref<Eigen::MatrixXd> H) const final {
    Vec3 nu3;
    Jacobian3 H3;
    linearize3(x, nu3, H3);
    nu = nu3;
    H = H3;
  }
  const MeasurementModel3* three_rows() const final { return this; }
  virtual Vec3 innovation3(const InsState& x) const = 0;
  /// ν and H (every element written) at x.
  virtual void linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const = 0;
};

/// Position z of the point at lever arm l_b of the estimated body.
class PositionAtLeverArm final : public MeasurementModel3 {
 public:
  PositionAtLeverArm(const Vec3& lever_b, const earth::Lla& z) : lever_b_(lever_b), z_(z) {}
  Vec3 innovation3(const InsState& x) const override;
  void linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const override;

 private:
  Vec3 lever_b_;
  earth::Lla z_;
};

/// Earth-relative velocity z_n of that point; uses the state's corrected ω_ib_b.
class VelocityAtLeverArm final : public MeasurementModel3 {
 public:
  VelocityAtLeverArm(const Vec3& lever_b, const Vec3& z_n) : lever_b_(lever_b), z_n_(z_n) {}
  /// The same with the Jacobian's attitude and scale-factor columns at the angular rate
  /// omega_lin_b (InsEstimator::dynamics_omega_ib_b()) instead of the last IMU step's; the
  /// prediction keeps the step's. On a vibrating station those columns at the instantaneous
  /// rate carry the vibration's rate, which the measurement's vibration noise (ω_vib × l) is
  /// made of: a regressor correlated with the noise, which biases the scale-factor estimate;
  /// the rate's own contribution through them (s_g ω_vib × l: 40 µm/s for 500 ppm, 13 mrad/s
  /// and 6.2 m) is far below the measurement's noise.
  VelocityAtLeverArm(const Vec3& lever_b, const Vec3& z_n, const Vec3& omega_lin_b)
      : lever_b_(lever_b), z_n_(z_n), omega_lin_b_(omega_lin_b), own_rate_(true) {}
  Vec3 innovation3(const InsState& x) const override;
  void linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const override;

 private:
  Vec3 lever_b_;
  Vec3 z_n_;
  Vec3 omega_lin_b_ = Vec3::Zero();
  bool own_rate_ = false;
};

/// Attitude z_q_m_n of a unit whose axes map to this body's by q_m_b.
class AttitudeOfMountedUnit final : public MeasurementModel3 {
 public:
  AttitudeOfMountedUnit(const Quat& q_m_b, const Quat& z_q_m_n) : q_m_b_(q_m_b), z_(z_q_m_n) {}
  Vec3 innovation3(const InsState& x) const override;
  void linearize3(const InsState& x, Vec3& nu, Jacobian3& H) const override;

 private:
  Quat q_m_b_;
  Quat z_;
};

/// The predicted position and velocity of the point at lever arm l_b.
earth::Lla lever_arm_position(const earth::Pva& body, const Vec3& lever_b);
Vec3 lever_arm_velocity(const earth::Pva& body, const Vec3& omega_ib_b, const Vec3& lever_b);

/// One measurement update as the consistency statistics need it.
struct InnovationRecord {
  Ticks t = 0;
  int type = 0;        ///< index into the navigator's measurement types
  int m = 0;           ///< measurement dimension
  MeasVec nu;          ///< innovation (m rows)
  MeasMat S;           ///< its covariance (m × m): H P Hᵀ + R (the unscented filter's from its sigma points)
  double nis = 0.0;    ///< νᵀ S⁻¹ ν
  bool rejected = false;  ///< refused (outside its gate): not applied, and the filter stopped (DivergenceError)
};

}  // namespace navmc::nav
