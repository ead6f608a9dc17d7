// Shared geometry of one contact, computed once per contact and step and handed to every
// sub-model kernel. Body i is the one the normal points to; j is the other body or a wall.
#pragma once

#include <cstddef>
#include <vector>

#include "dem/math.h"

namespace demcal::dem {

struct ContactGeometry {
  Vec3 n;              ///< unit normal from j to i (unit: dimensionless)
  double delta = 0;    ///< normal overlap, > 0 in contact (unit: m)
  double R_star = 0;   ///< 1/R* = 1/R_i + 1/R_j of the touching sub-spheres (unit: m)
  double r_i = 0;      ///< radius of the touching sub-sphere of i (unit: m)
  double r_j = 0;      ///< radius of the touching sub-sphere of j, 0 for a wall (unit: m)
  double m_star = 0;   ///< 1/m* = 1/m_i + 1/m_j of the bodies (unit: kg)
  Vec3 v_rel;          ///< velocity of i relative to j at the contact point (unit: m/s)
  const Vec3* w_i = nullptr;  ///< angular velocity of i (unit: rad/s)
  const Vec3* w_j = nullptr;  ///< angular velocity of j, zero for a wall (unit: rad/s)
  double lever_i = 0;  ///< rolling lever arm r_con of i (unit: m)
  double lever_j = 0;  ///< rolling lever arm r_con of j, 0 for a wall (unit: m)
  double inv_I_i = 0;  ///< 1 / smallest principal inertia of i, for the no-reversal guard (unit: 1/(kg m^2))
  double inv_I_j = 0;  ///< same for j, 0 for a wall (unit: 1/(kg m^2))
  double I_roll = 0;   ///< EPSD rolling inertia [(I_i+m_i r_i²)⁻¹ + (I_j+m_j r_j²)⁻¹]⁻¹ (unit: kg m^2)

  Vec3 w_rel() const { return *w_i - *w_j; }  ///< ω_i − ω_j (unit: rad/s)
  Vec3 w_sum() const { return *w_i + *w_j; }  ///< ω_i + ω_j (unit: rad/s)
};

/// The angular velocity of a wall, for ContactGeometry::w_j (walls translate only).
inline const Vec3 kWallOmega = Vec3::Zero();

/// Per-contact state carried from step to step (the contact "history").
struct ContactHistory {
  Vec3 delta_t = Vec3::Zero();  ///< tangential spring elongation (unit: m)
  Vec3 m_roll = Vec3::Zero();   ///< EPSD rolling spring torque on i (unit: N m)
};

/// The histories of a world's contact slots in flat storage: every slot's tangential elongation
/// in one array, and the rolling spring torques in a second one only where some interaction
/// keeps one (SubModelInfo::keeps_spring_torque); without it a slot is 24 bytes, not 48, and a
/// large pile's steps read and write half the history memory.
class HistoryStore {
 public:
  /// Whether the slots keep ContactHistory::m_roll (else it is zero wherever it is read).
  void keep_spring_torque(bool on) { spring_ = on; }
  bool keeps_spring_torque() const { return spring_; }
  std::size_t size() const { return delta_t_.size(); }
  void assign(std::size_t n) {
    delta_t_.assign(n, Vec3::Zero());
    m_roll_.assign(spring_ ? n : 0, Vec3::Zero());
  }
  /// n slots; new ones hold no defined value until set.
  void resize(std::size_t n) {
    delta_t_.resize(n);
    if (spring_) m_roll_.resize(n);
  }
  void reserve(std::size_t n) {
    delta_t_.reserve(n);
    if (spring_) m_roll_.reserve(n);
  }
  void swap(HistoryStore& o) {
    delta_t_.swap(o.delta_t_);
    m_roll_.swap(o.m_roll_);
    std::swap(spring_, o.spring_);
  }
  ContactHistory get(std::size_t k) const { return {delta_t_[k], spring_ ? m_roll_[k] : Vec3::Zero()}; }
  void set(std::size_t k, const ContactHistory& h) {
    delta_t_[k] = h.delta_t;
    if (spring_) m_roll_[k] = h.m_roll;
  }
  void reset(std::size_t k) { set(k, ContactHistory{}); }
  /// The slot seen from its other side: both quantities are taken on i and change sign.
  void flip(std::size_t k) {
    delta_t_[k] = -delta_t_[k];
    if (spring_) m_roll_[k] = -m_roll_[k];
  }
  /// Slots [dst, dst + n) = `from`'s [src, src + n) (same spring setting).
  void copy(const HistoryStore& from, std::size_t src, std::size_t dst, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      delta_t_[dst + k] = from.delta_t_[src + k];
      if (spring_) m_roll_[dst + k] = from.m_roll_[src + k];
    }
  }
  /// Storage like `o`'s: its spring setting and size (the values are not copied).
  void shape_like(const HistoryStore& o) {
    spring_ = o.spring_;
    delta_t_.resize(o.size());
    m_roll_.resize(spring_ ? o.size() : 0);
  }
  /// Slot k = old slot order[k], with `scratch` as the other buffer.
  void permute(const std::vector<int>& order, HistoryStore& scratch) {
    scratch.shape_like(*this);
    for (std::size_t k = 0; k < order.size(); ++k) scratch.copy(*this, order[k], k, 1);
    swap(scratch);
  }
  /// The elongations as three doubles a slot, for the four-lane kernels (lanes.h).
  double* delta_t_data() { return reinterpret_cast<double*>(delta_t_.data()); }

 private:
  std::vector<Vec3> delta_t_, m_roll_;
  bool spring_ = false;
};

/// What a contact does to its two bodies; torques of the contact force about the centres of
/// mass are added by the caller, which knows the contact point.
struct ContactResult {
  Vec3 force;          ///< total contact force on i (on j: −force) (unit: N)
  Vec3 torque_roll_i;  ///< rolling-resistance torque on i (unit: N m)
  Vec3 torque_roll_j;  ///< rolling-resistance torque on j (unit: N m)
  double F_n_elastic;  ///< Hertz elastic normal force, ≥ 0 (unit: N)
};

}  // namespace demcal::dem
