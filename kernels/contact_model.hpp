#pragma once
// Contact force models composed from fixed slots: normal force, normal
// damping, tangential law, rolling resistance. A scene picks the slots once,
// as template arguments, so the pair loop contains only the physics it uses.
// Each slot brings its own parameters (`Params`, what the user gives, SI),
// its derived constants (`Constants<T>`, computed once per material pair by
// `derive`), its pointwise function over the full ContactState (overlap,
// effective radius and mass, normal and tangential relative velocity, the clock),
// its history width (tangential slot: Vec3s kept per contact, 0 or 1), and
// for the normal slot (reading the damping slot's parameters) the contact
// time the time-step policy uses. Slots: linear_slots.hpp, hertz_slots.hpp.
#include <string>

#include "contact_params.hpp"
#include "contact_types.hpp"
#include "hertz_slots.hpp"
#include "linear_slots.hpp"
#include "vec3.hpp"

namespace mixstress {

template <class Normal, class Damping, class Tangential, class Rolling>
struct ContactModel {
  using NormalSlot = Normal;
  static constexpr int history_width = Tangential::history_width;
  static_assert(history_width == 0 || history_width == 1, "the contact history holds one Vec3 per contact");
  static constexpr bool has_history = history_width > 0;

  // Per material pair, what the user gives: one struct per slot.
  struct Params {
    typename Normal::Params normal;
    typename Damping::Params damping;
    typename Tangential::Params tangential;
    typename Rolling::Params rolling;
  };
  // Per material pair, derived once: one struct per slot.
  template <class T>
  struct Constants {
    [[no_unique_address]] typename Normal::template Constants<T> normal;
    [[no_unique_address]] typename Damping::template Constants<T> damping;
    [[no_unique_address]] typename Tangential::template Constants<T> tangential;
    [[no_unique_address]] typename Rolling::template Constants<T> rolling;
  };

  // This model's parameters from another model's with the same slot types
  // (a slot without parameters takes none): the reference model's
  // parameters serve its reductions (SpringDashpot, ...).
  template <class P>
  static Params take(const P& p) {
    return {take_slot_params<typename Normal::Params>(p.normal), take_slot_params<typename Damping::Params>(p.damping),
            take_slot_params<typename Tangential::Params>(p.tangential), take_slot_params<typename Rolling::Params>(p.rolling)};
  }
  template <class T>
  static Constants<T> derive(const Params& p) {
    Constants<T> c;
    c.normal = Normal::template derive<T>(p);
    c.damping = Damping::template derive<T>(p);
    c.tangential = Tangential::template derive<T>(p);
    c.rolling = Rolling::template derive<T>(p);
    return c;
  }
  // Duration of a contact of effective mass m_eff and radius r_eff (the
  // time-step policy takes the shortest of any pair present).
  static double contact_time_s(const Params& p, double m_eff_kg, double r_eff_m) { return Normal::contact_time_s(p, m_eff_kg, r_eff_m); }
  // What that estimate is, for messages ("linear spring-dashpot", "Hertz at 1 m/s impact").
  static std::string contact_time_law(const Params& p) { return Normal::contact_time_law(p); }

  template <class T>
  MIXSTRESS_INLINE static ContactResult<T> evaluate(const Constants<T>& c, const ContactGeometry<T>& g, const ContactKinematics<T>& k,
                                                    ContactClock<T> clock, Vec3<T>& xi) {
    ContactState<T> s;
    s.n = g.normal;
    s.v_n = dot(k.v_rel, s.n);
    s.v_t = k.v_rel - s.v_n * s.n;
    s.overlap = g.overlap;
    s.r_eff = k.r_eff;
    s.sqrt_m_eff = k.sqrt_m_eff;
    s.w_rel = k.w_rel;
    s.inv_inertia_sum = k.inv_inertia_sum;
    s.step_s = clock.step_s;
    s.elapsed_s = clock.elapsed_s;
    const T fn = Normal::force(c.normal, s) + Damping::force(c.damping, s);
    const T fn_abs = std::abs(fn);
    const Vec3<T> ft = Tangential::force(c.tangential, s, fn_abs, xi);
    const Vec3<T> f = fn * s.n + ft;
    const Vec3<T> m_roll = Rolling::torque(c.rolling, s, fn_abs);
    ContactResult<T> r;
    r.force_i = f;
    r.torque_i = cross(g.branch_i, f) + m_roll;
    r.torque_j = cross(g.branch_j, T(-1) * f) - m_roll;
    return r;
  }
};

// The models the scenes use.
using SpringDashpotFrictionRolling = ContactModel<LinearSpring, ViscousDamping, CoulombHistory, RollingConstantTorque>;
using SpringDashpotFriction = ContactModel<LinearSpring, ViscousDamping, CoulombHistory, NoRolling>;
// The agitated bed's `[contact] tangential = "slip"`: the reference model without tangential history.
using SpringDashpotSlipRolling = ContactModel<LinearSpring, ViscousDamping, CoulombSlip, RollingConstantTorque>;
using SpringDashpot = ContactModel<LinearSpring, ViscousDamping, Frictionless, NoRolling>;
using ElasticSpring = ContactModel<LinearSpring, NoDamping, Frictionless, NoRolling>;
using HertzMindlin = ContactModel<HertzNormal, HertzDamping, MindlinHistory, NoRolling>;
// The agitated bed's `[contact] model = "hertz-mindlin"`: with the rolling torque of the linear model.
using HertzMindlinRolling = ContactModel<HertzNormal, HertzDamping, MindlinHistory, RollingConstantTorque>;

// The linear family's parameters (the reference model's; its reductions take them too).
using MaterialPair = SpringDashpotFrictionRolling::Params;

}  // namespace mixstress
