#pragma once
// The time loop of a DEM scene: owns the particle store, the cell list and
// neighbour list, the contact history, the walls and the rotating bodies, and
// calls the kernels in the order of velocity Verlet. `Model` is the contact
// model the scene composed (kernels/contact_model.hpp); it is fixed for the
// whole loop.
#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "../kernels/cell_list.hpp"
#include "../kernels/contact_history.hpp"
#include "../kernels/contact_model.hpp"
#include "../kernels/force_pass.hpp"
#include "../kernels/integrate.hpp"
#include "../kernels/near_list.hpp"
#include "../kernels/neighbor_list.hpp"
#include "../kernels/pair_forces.hpp"
#include "../kernels/particle_store.hpp"
#include "../kernels/wall_forces.hpp"
#include "../kernels/wall_geometry.hpp"
#include "errors.hpp"
#include "timing.hpp"

namespace mixstress {

template <class T>
using WallGeometry = std::variant<PlaneWall<T>, CylinderInsideWall<T>, DiscPrism<T>, RectanglePrism<T>, ArcBandPrism<T>>;

template <class T>
struct WallPiece {
  std::string name;
  WallGeometry<T> geometry;
  int material = 0;
  int body = -1;  // index of the rotating body it belongs to, -1 = fixed
  WallLoad<T> load;  // of the last force evaluation
};

// A rigid body turning about the z axis at a prescribed rate.
struct RotatingBody {
  std::string name;
  double angle_rad = 0;
  double omega_rad_s = 0;
  double angle_at_build_rad = 0;  // at the last neighbour build (wall candidates)
  double angle_at_near_build_rad = 0;  // at the last near-list build (close wall pieces)
  double reach_m = 0;             // farthest point of its pieces from the axis
};

struct SimulationSettings {
  double dt_s = 0;                 // > 0: given; else dt_fraction_of_contact_time * t_c
  double dt_fraction_of_contact_time = 0.05;
  double max_dt_fraction = 0.2;    // dt above max_dt_fraction * t_c is refused ...
  bool force_dt = false;           // ... unless forced
  double skin_m = 0;               // > 0: given; else 0.1 x largest diameter
  double near_shell_fraction = 0.1;  // near-list shell / skin, in (0, 1] (kernels/near_list.hpp)
  Vec3<double> gravity_m_s2{0, 0, -9.81};
  int history_slots = 16;          // contact history slots per particle (used across rebuilds)
};

struct ContactTimeReport {
  double contact_time_s = 0;  // shortest contact of any pair present
  std::string pair;           // which pair it is
  std::string law;            // which estimate (Model::contact_time_law)
};

template <class T, class Model>
class Simulation {
 public:
  ParticleStore<T> particles;
  PairTable<T, Model> table;
  std::vector<WallPiece<T>> walls;
  std::vector<RotatingBody> bodies;
  SimulationSettings settings;
  KernelTimers timers;

  double time_s = 0;
  std::int64_t step_count = 0;
  std::int64_t pair_contacts = 0;  // of the last force evaluation
  // The largest overlap (m) of any particle-particle or particle-wall
  // contact in the force evaluations since the caller last set it to 0
  // (e.g. over a timed segment: is the stiffness stiff enough?).
  double largest_overlap_m = 0;

  explicit Simulation(int materials) : table(materials) { material_names_.resize(materials); }

  void set_material_name(int m, std::string name) { material_names_.at(m) = std::move(name); }
  const std::string& material_name(int m) const { return material_names_.at(m); }

  // The box no particle may leave (the cell grid spans it).
  void set_domain(Vec3<double> lo, Vec3<double> hi) {
    if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
      throw InputError(fmt::format("domain: upper corner ({}, {}, {}) m must exceed lower corner ({}, {}, {}) m", hi.x, hi.y,
                                   hi.z, lo.x, lo.y, lo.z));
    lo_ = cast<T>(lo);
    hi_ = cast<T>(hi);
    has_domain_ = true;
  }
  Vec3<T> domain_lo() const { return lo_; }
  Vec3<T> domain_hi() const { return hi_; }

  // Adds a solid sphere; checks every value. Returns its id.
  std::int32_t add_sphere(Vec3<double> x, Vec3<double> v, Vec3<double> w, double radius_m, double density_kg_m3,
                          int material) {
    const std::int32_t id = static_cast<std::int32_t>(particles.size());
    if (!has_domain_) throw InputError("add_sphere: set the domain before adding particles");
    if (!(radius_m > 0) || !std::isfinite(radius_m))
      throw InputError(fmt::format("particle {}: radius {} m must be positive and finite", id, radius_m));
    const double mass = density_kg_m3 * 4.0 / 3.0 * M_PI * radius_m * radius_m * radius_m;
    if (!(mass > 0) || !std::isfinite(mass))
      throw InputError(fmt::format("particle {}: mass {} kg (density {} kg/m^3) must be positive and finite", id, mass,
                                   density_kg_m3));
    if (material < 0 || material >= table.materials)
      throw InputError(fmt::format("particle {}: unknown material {} (the scene has materials 0..{})", id, material,
                                   table.materials - 1));
    if (!is_finite(x) || !is_finite(v) || !is_finite(w))
      throw InputError(fmt::format("particle {}: non-finite state: position ({}, {}, {}) m, velocity ({}, {}, {}) m/s, "
                                   "angular velocity ({}, {}, {}) rad/s",
                                   id, x.x, x.y, x.z, v.x, v.y, v.z, w.x, w.y, w.z));
    if (!inside_domain(cast<T>(x)))
      throw InputError(fmt::format("particle {}: position ({}, {}, {}) m is outside the domain [{}, {}] x [{}, {}] x [{}, {}] m",
                                   id, x.x, x.y, x.z, lo_.x, hi_.x, lo_.y, hi_.y, lo_.z, hi_.z));
    const double inertia = 0.4 * mass * radius_m * radius_m;
    particles.push_back(cast<T>(x), cast<T>(v), cast<T>(w), T(radius_m), T(1 / mass), T(1 / inertia), material);
    prepared_ = false;
    return id;
  }

  int add_body(std::string name, double omega_rad_s, double angle_rad = 0) {
    bodies.push_back({std::move(name), angle_rad, omega_rad_s});
    return static_cast<int>(bodies.size()) - 1;
  }

  void add_wall(std::string name, WallGeometry<T> geometry, int material, int body = -1) {
    if (material < 0 || material >= table.materials)
      throw InputError(fmt::format("wall '{}': unknown material {} (the scene has materials 0..{})", name, material,
                                   table.materials - 1));
    WallPiece<T> w;
    w.name = std::move(name);
    w.geometry = geometry;
    w.material = material;
    w.body = body;
    walls.push_back(std::move(w));
    prepared_ = false;
  }

  // Shortest contact duration among the pairs that can occur: lightest
  // particle of each material (and its radius) against each other material
  // and each wall, by the model's estimate (Model::contact_time_s).
  ContactTimeReport contact_time() const {
    std::vector<double> m_min(table.materials, std::numeric_limits<double>::infinity()), r_of(table.materials, 0.0);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double m = 1.0 / double(particles.inv_mass[i]);
      if (m < m_min[particles.material[i]]) m_min[particles.material[i]] = m, r_of[particles.material[i]] = double(particles.radius[i]);
    }
    ContactTimeReport r;
    r.contact_time_s = std::numeric_limits<double>::infinity();
    auto consider = [&](int a, int b, double m_eff, double r_eff, const std::string& what) {
      const double tc = Model::contact_time_s(table.pair(a, b), m_eff, r_eff);
      if (tc < r.contact_time_s) { r.contact_time_s = tc; r.pair = what; r.law = Model::contact_time_law(table.pair(a, b)); }
    };
    for (int a = 0; a < table.materials; ++a) {
      if (!std::isfinite(m_min[a])) continue;
      for (int b = a; b < table.materials; ++b)
        if (std::isfinite(m_min[b]))
          consider(a, b, m_min[a] * m_min[b] / (m_min[a] + m_min[b]), r_of[a] * r_of[b] / (r_of[a] + r_of[b]),
                   fmt::format("particle-particle ({}-{})", material_name(a), material_name(b)));
      for (const auto& w : walls)
        consider(a, w.material, m_min[a], r_of[a], fmt::format("particle-wall ({}-{}, {})", material_name(a), material_name(w.material), w.name));
    }
    return r;
  }

  double dt() const { return dt_; }
  double skin() const { return double(skin_); }

  // Checks the time step, builds the grid, sorts, builds the neighbour list
  // and evaluates the forces of the initial state.
  void prepare() {
    configure();
    const std::size_t n = particles.size();
    history_.resize(n);
    wall_history_.resize(n * walls.size(), Vec3<T>{0, 0, 0});
    wall_touching_.resize(n, 0);
    size_scratch();
    rebuild();
    reserve_buffers();
    evaluate_forces<FinishEnd::forces>(T(0));
    prepared_ = true;
  }

  // Room in the per-pair arrays for 1/8 more pairs than the neighbour list
  // holds now, so later builds do not reallocate: fresh pages fault in at
  // ~25k cycles per 4 KB on this VM (10-18 ms for the near list's arrays).
  // Done when a run is prepared or resumed; a copy of a simulation (vectors
  // copy their sizes, not their capacities) calls it before it is timed.
  void reserve_buffers() {
    const std::size_t m = nlist_.upper.size(), room = m + m / 8;
    nlist_.reserve(room);
    pair_buffers_.tangential.reserve(room);
    pair_buffers_.touching.reserve(room);
    near_.reserve(room, pair_buffers_);
  }

  // Per-particle contact stress sum_c f (x) l (N m) of the last step, filled
  // only when record_stress was set before the step (sampling steps).
  std::vector<Mat3<T>> contact_stress;
  bool record_stress = false;
  // Time the finish pass's phases block by block into timers.finish_phase_s
  // (a clock read per phase and block, kernels/cycle_clock.hpp; no measurable
  // cost, docs/performance.md).
  bool time_phases = false;

  // One velocity Verlet step. `next_follows`: the caller calls step() again
  // right after this one and reads nothing of the particles in between
  // (the forces' results, loads and contact counts, stay readable); the
  // finish pass then also runs the next step's opening kick and drift,
  // saving a pass over the particles, and the particles are half a step
  // ahead until that next step() (drift_ahead()). The same bits either way
  // (test_determinism). Ignored on a step that records contact stresses
  // (which reads the positions of the step's end).
  void step(bool next_follows = false) {
    if (!prepared_) prepare();
    const T dt = T(dt_);
    const Vec3<T> g = cast<T>(settings.gravity_m_s2);
    DriftStatus ds;
    {
      ScopedTimer t(timers, Kernel::kick_drift);
      ds = drift_ahead_ ? drift_status(particles, ahead_sums_, lo_, hi_) : kick_drift(particles, dt, g, lo_, hi_, kick_split_);
      drift_ahead_ = false;
      if (ds.bad_slot >= 0) report_escape(ds.bad_slot);
    }
    // No particle has moved more than near_travel_m_ since the near list was
    // built, nor more than neighbour_travel_m_ since the neighbour list was
    // (the largest speed of each step times dt, summed).
    const double step_travel_m = dt_ * std::sqrt(double(ds.max_speed2));
    near_travel_m_ += step_travel_m;
    neighbour_travel_m_ += step_travel_m;
    time_s += dt_;
    ++step_count;
    bool walls_moved = false;
    for (auto& b : bodies) {
      b.angle_rad += b.omega_rad_s * dt_;
      walls_moved = walls_moved || std::abs(b.angle_rad - b.angle_at_build_rad) * b.reach_m > 0.5 * double(skin_);
    }
    // A particle-particle gap closes by twice a particle's travel, a
    // particle-wall gap by a particle's plus a wall's.
    double wall_travel_m = 0;
    for (const auto& b : bodies) wall_travel_m = std::max(wall_travel_m, std::abs(b.angle_rad - b.angle_at_near_build_rad) * b.reach_m);
    const double limit = kTravelLimit * double(near_shell_);
    if (neighbour_travel_m_ >= kTravelLimit * double(skin_) || walls_moved) rebuild();
    else if (near_travel_m_ >= limit || near_travel_m_ + wall_travel_m >= 2 * limit) rebuild_near();
    if (next_follows && !record_stress) {
      ahead_sums_ = evaluate_forces<FinishEnd::kick_drift>(dt);
      drift_ahead_ = true;
    } else {
      evaluate_forces<FinishEnd::kick>(dt);
    }
  }

  // `steps` steps, each but the last fused with the next one's drift.
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step(s + 1 < steps);
  }

  // The particles are half a step ahead of time_s (step(true) was the last
  // call): their positions and velocities are not those of a step's end.
  bool drift_ahead() const { return drift_ahead_; }

  // Total load of the walls of a body (or of one wall piece).
  WallLoad<T> body_load(int body) const {
    WallLoad<T> l;
    for (const auto& w : walls)
      if (w.body == body) l += w.load;
    return l;
  }
  std::int64_t wall_contacts() const {
    std::int64_t c = 0;
    for (const auto& w : walls) c += w.load.contacts;
    return c;
  }

  double kinetic_energy() const {
    std::vector<double> scratch;
    const auto& p = particles;
    return deterministic_sum<double>(static_cast<std::int64_t>(p.size()), scratch, [&](std::int64_t i) {
      return 0.5 * norm2(cast<double>(p.velocity[i])) / double(p.inv_mass[i]) +
             0.5 * norm2(cast<double>(p.angular_velocity[i])) / double(p.inv_inertia[i]);
    });
  }

  // Where a contact is deepest: what the overlap guard reports.
  struct DeepestContact {
    double overlap_m = 0, relative = 0;  // relative: over the smaller radius of the pair
    std::int32_t id = -1;                // the particle's persistent id (-1: no contact)
    std::string partner;                 // "particle 17" or a wall's name
    Vec3<double> position_m{};           // the particle's centre
  };
  // The deepest particle-particle or particle-wall contact of the particles'
  // current positions (a diagnostic scan, not per step).
  DeepestContact deepest_contact() const {
    const auto& p = particles;
    DeepestContact d;
    auto keep = [&](std::int64_t i, double overlap, double smaller_radius, auto&& partner) {
      if (overlap > d.overlap_m) d = {overlap, overlap / smaller_radius, p.id[i], partner(), cast<double>(p.position[i])};
    };
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(p.size()); ++i) {
      for (std::int32_t e = nlist_.upper_offset[i]; e < nlist_.upper_offset[i + 1]; ++e) {
        const std::int32_t j = nlist_.upper[e];
        ContactGeometry<T> g;
        if (sphere_sphere_contact(p.position[i], p.radius[i], p.position[j], p.radius[j], g))
          keep(i, double(g.overlap), double(std::min(p.radius[i], p.radius[j])), [&] { return fmt::format("particle {}", p.id[j]); });
      }
      for (const auto& w : walls) {
        const RigidMotionZ<T> m = motion_of(w);
        std::visit([&](const auto& geo) {
          Vec3<T> nb; T ov;
          if (geo.contact(rotate_z(p.position[i], m.cos_theta, -m.sin_theta), p.radius[i], nb, ov))
            keep(i, double(ov), double(p.radius[i]), [&] { return w.name; });
        }, w.geometry);
      }
    }
    return d;
  }

  // Refuses a state half a step ahead (before it is saved or read as a whole).
  void require_step_end() const {
    if (drift_ahead_) throw std::logic_error("the state is read half a step ahead (step(true) must be followed by step())");
  }

  // Every piece of state an exact restart needs, by name; saving and loading
  // walk the same list. `v.array(name, vector, width)` with width the number
  // of entries per particle; `v.scalar(name, value)`.
  template <class V>
  void visit_state(V& v) {
    require_step_end();
    v.scalar("state/time_s", time_s);
    v.scalar("state/step_count", step_count);
    particles.for_each_named_field([&](const char* name, auto& field) { v.array(std::string("particles/") + name, field, 1); });
    history_.slots = settings.history_slots;
    v.array("history/count", history_.count, 1);
    v.array("history/partner", history_.partner, history_.slots);
    v.array("history/tangential", history_.tangential, history_.slots);
    v.array("walls/tangential", wall_history_, walls.size());
    v.array("walls/touching", wall_touching_, 1);
    v.array("neighbour/position_at_build", position_at_build_, 1);
    // Absent in files of earlier versions (which tested the displacement):
    // then bounded on resume by the largest displacement since the build.
    if (!v.optional_scalar("neighbour/travel_m", neighbour_travel_m_)) neighbour_travel_m_ = -1;
    if (!v.optional_scalar("diagnostics/largest_overlap_m", largest_overlap_m)) largest_overlap_m = 0;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      v.scalar(fmt::format("bodies/{}/angle_rad", b), bodies[b].angle_rad);
      v.scalar(fmt::format("bodies/{}/omega_rad_s", b), bodies[b].omega_rad_s);
      v.scalar(fmt::format("bodies/{}/angle_at_build_rad", b), bodies[b].angle_at_build_rad);
    }
  }

  // After visit_state has loaded a saved state into a scene built the same
  // way: rebuild the cell and neighbour lists exactly as they were at the last
  // build (from the positions of that build, which are already in sorted
  // order, so the sort is the identity), keeping the loaded forces.
  void resume_loaded_state() {
    configure();
    size_scratch();
    sort_.sort(grid_, position_at_build_);
    for (std::size_t k = 0; k < sort_.order.size(); ++k)
      if (sort_.order[k] != static_cast<std::int32_t>(k))
        throw InputError("saved state is inconsistent: its particles are not in cell order of their last neighbour build");
    near_.invalidate();
    nlist_.build(grid_, sort_, position_at_build_, particles.radius, particles.id, skin_);
    refill_pair_buffers();
    if (neighbour_travel_m_ < 0) {
      // A file without the travel bound: a gap closes by at most the
      // displacements since the build, so the largest one is a bound.
      double moved2 = 0;
      for (std::size_t i = 0; i < particles.size(); ++i)
        moved2 = std::max(moved2, norm2(cast<double>(particles.position[i]) - cast<double>(position_at_build_[i])));
      neighbour_travel_m_ = std::sqrt(moved2);
    }
    // Wall candidates as at the last build: positions and angles of then.
    std::vector<Vec3<T>> now = particles.position;
    std::vector<double> angles;
    for (auto& b : bodies) { angles.push_back(b.angle_rad); b.angle_rad = b.angle_at_build_rad; }
    particles.position = position_at_build_;
    mark_near();
    particles.position = now;
    for (std::size_t k = 0; k < bodies.size(); ++k) bodies[k].angle_rad = angles[k];
    mark_close();
    balance_blocks();
    reserve_buffers();
    prepared_ = true;
  }

  const NeighborList& neighbor_list() const { return nlist_; }
  const CellGrid<T>& cell_grid() const { return grid_; }
  // Of the particles present, m (what largest_overlap_m is reported against).
  double smallest_radius_m() const {
    return particles.radius.empty() ? 0.0 : double(*std::min_element(particles.radius.begin(), particles.radius.end()));
  }
  const NearList<T>& near_list() const { return near_; }
  double near_shell() const { return double(near_shell_); }
  // Bound on any particle's displacement since the neighbour build, m.
  double neighbour_travel_m() const { return neighbour_travel_m_; }
  const ContactHistory<T>& history() const { return history_; }
  const ContactTimeReport& contact_time_report() const { return contact_time_; }

  RigidMotionZ<T> motion_of(const WallPiece<T>& w) const {
    RigidMotionZ<T> m;
    if (w.body >= 0) {
      const RotatingBody& b = bodies[w.body];
      m.cos_theta = T(std::cos(b.angle_rad));
      m.sin_theta = T(std::sin(b.angle_rad));
      m.omega_rad_s = T(b.omega_rad_s);
    }
    return m;
  }

  // What prepare() and resume_loaded_state() share: input checks, contact
  // time and time step (refused above the stability limit unless forced),
  // skin, cell grid, wall groups.
  void configure() {
    if (particles.size() == 0) throw InputError("the scene has no particles");
    if (settings.history_slots < 1 || settings.history_slots > 64)
      throw InputError(fmt::format("history slots {} out of range [1, 64]", settings.history_slots));
    if (walls.size() > std::size_t(kMaxWallPieces))
      throw InputError(fmt::format("the scene has {} wall pieces; at most {} are supported", walls.size(), kMaxWallPieces));
    const ContactTimeReport tc = contact_time();
    contact_time_ = tc;
    dt_ = settings.dt_s > 0 ? settings.dt_s : settings.dt_fraction_of_contact_time * tc.contact_time_s;
    if (!(dt_ > 0) || !std::isfinite(dt_)) throw InputError(fmt::format("time step {} s must be positive", dt_));
    const double limit = settings.max_dt_fraction * tc.contact_time_s;
    if (dt_ > limit && !settings.force_dt)
      throw InputError(fmt::format("time step {:.4g} s exceeds the stability limit {:.4g} s = {} x contact time {:.4g} s ({}) of the "
                                   "{} pair (dt/t_c = {:.3f}); choose a smaller dt or force it",
                                   dt_, limit, settings.max_dt_fraction, tc.contact_time_s, tc.law, tc.pair, dt_ / tc.contact_time_s));
    T r_max = 0;
    for (T r : particles.radius) r_max = std::max(r_max, r);
    skin_ = settings.skin_m > 0 ? T(settings.skin_m) : T(0.2) * r_max;
    if (!(settings.near_shell_fraction > 0 && settings.near_shell_fraction <= 1))
      throw InputError(fmt::format("near-list shell fraction {} out of range (0, 1]", settings.near_shell_fraction));
    near_shell_ = T(settings.near_shell_fraction) * skin_;
    grid_ = CellGrid<T>::make(lo_, hi_, T(2) * r_max + skin_);
    history_.slots = settings.history_slots;
    group_walls();
  }

  // Moves the pairs' history into the per-particle slots (before a sort, or
  // before the state is saved).
  void stash_pair_history() {
    near_.put_back(pair_buffers_);
    if constexpr (Model::has_history) {
      if (nlist_.upper_offset.empty()) return;
      const std::int64_t bad = stash_history(nlist_, pair_buffers_.tangential, particles.id, history_);
      if (bad >= 0)
        throw RunError(fmt::format("contact history overflow: particle {} has more than {} contacts with larger-id partners "
                                   "(raise the history slots)",
                                   particles.id[bad], history_.slots));
    }
  }

  // Sorts particles by cell and rebuilds the neighbour list.
  void rebuild() {
    {
      ScopedTimer t(timers, Kernel::sort);
      stash_pair_history();
      near_.invalidate();
      sort_.sort(grid_, particles.position);
      particles.for_each_field([&](auto& field) { permute(field); });
      // The rows by the counts and masks before those are permuted.
      const auto used_slots = [&](std::int32_t i) { return history_.count[i]; };
      permute_gather_rows(history_.partner, history_.slots, sort_.order, scratch_partner_, used_slots);
      permute_gather_rows(history_.tangential, history_.slots, sort_.order, scratch_tangential_, used_slots);
      permute_gather(history_.count, sort_.order, scratch_i32_);
      if (!walls.empty()) {
        const std::size_t pieces = walls.size();
        permute_gather_rows(wall_history_, pieces, sort_.order, scratch_wall_history_,
                            [&](std::int32_t i) { return wall_touching_[i] != 0 ? pieces : std::size_t(0); });
        permute_gather(wall_touching_, sort_.order, scratch_u32_);
      }
    }
    ScopedTimer t(timers, Kernel::neighbor);
    nlist_.build(grid_, sort_, particles.position, particles.radius, particles.id, skin_);
    refill_pair_buffers();
    position_at_build_ = particles.position;
    neighbour_travel_m_ = 0;
    mark_near();
    mark_close();
    balance_blocks();
  }

  // The near list from the neighbour list, for the positions now.
  void rebuild_near() {
    ScopedTimer t(timers, Kernel::neighbor);
    near_.put_back(pair_buffers_, &kick_split_);
    build_near();
    mark_close();
    balance_blocks();
  }

 private:
  template <class X>
  void permute(std::vector<X>& v) {
    if constexpr (std::is_same_v<X, Vec3<T>>) permute_gather(v, sort_.order, scratch_vec_);
    else if constexpr (std::is_same_v<X, T>) permute_gather(v, sort_.order, scratch_real_);
    else if constexpr (std::is_same_v<X, std::int32_t>) permute_gather(v, sort_.order, scratch_i32_);
    else if constexpr (std::is_same_v<X, Quat<T>>) permute_gather(v, sort_.order, scratch_quat_);
    else static_assert(sizeof(X) == 0, "no scratch buffer for this field type");
  }

  // The sort's scratch arrays at their sizes before the first step: their
  // pages faulted in on the first rebuild of a run cost ~50 M cycles on this
  // VM (24 ms, 1.4 % of a 5000-step benchmark), more than ten later rebuilds.
  void size_scratch() {
    const std::size_t n = particles.size();
    scratch_vec_.resize(n);
    scratch_real_.resize(n);
    scratch_i32_.resize(n);
    scratch_u32_.resize(n);
    if (particles.oriented()) scratch_quat_.resize(n);
    scratch_partner_.resize(history_.partner.size());
    scratch_tangential_.resize(history_.tangential.size());
    scratch_wall_history_.resize(wall_history_.size());
  }

  // After a neighbour build: the per-pair buffers for the new entries (history
  // restored from the slots) and the near list.
  void refill_pair_buffers() {
    pair_buffers_.fit(nlist_);
    if constexpr (Model::has_history)
      restore_history(nlist_, particles.id, history_, pair_buffers_.tangential, pair_buffers_.touching);
    else
      std::fill(pair_buffers_.touching.begin(), pair_buffers_.touching.end(), std::uint8_t(0));
    build_near();
  }

  void build_near() {
    near_.build(nlist_, particles, near_shell_, pair_buffers_, &kick_split_);
    near_travel_m_ = 0;
  }

  bool inside_domain(Vec3<T> x) const {
    return x.x >= lo_.x && x.x <= hi_.x && x.y >= lo_.y && x.y <= hi_.y && x.z >= lo_.z && x.z <= hi_.z;
  }

  [[noreturn]] void report_escape(std::int64_t slot) const {
    const Vec3<T> x = particles.position[slot], v = particles.velocity[slot];
    throw RunError(fmt::format("particle {} left the domain at t = {:.6g} s (step {}): position ({:.6g}, {:.6g}, {:.6g}) m, "
                               "velocity ({:.6g}, {:.6g}, {:.6g}) m/s; domain [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] x [{:.6g}, "
                               "{:.6g}] m",
                               particles.id[slot], time_s + dt_, step_count + 1, x.x, x.y, x.z, v.x, v.y, v.z, lo_.x, hi_.x,
                               lo_.y, hi_.y, lo_.z, hi_.z));
  }

  // Pair pass, then the fused gather + walls (+ closing kick) pass, in one
  // parallel region (force_pass.hpp). The kernel timers get the master
  // thread's two phases.
  // Returns the drift's sums of FinishEnd::kick_drift.
  template <FinishEnd End>
  DriftSums evaluate_forces(T dt) {
    RigidMotionZ<T> motion[kMaxWallPieces];
    WallLoad<T> load[kMaxWallPieces];
    for (std::size_t k = 0; k < walls.size(); ++k) motion[k] = motion_of(walls[k]);
    wall_lanes_.resize(std::size_t(omp_get_max_threads()));
    WallPass<T> pass{&wall_groups_, static_cast<int>(walls.size()), motion, wall_history_.data(), wall_touching_.data(),
                     wall_close_.data(), wall_lanes_.data()};
    if (record_stress) {
      contact_stress.assign(particles.size(), Mat3<T>{});
      pass.stress = contact_stress.data();
    }
    const ForcePassTimes ft = force_pass<Model, End>(particles, near_, table, pair_buffers_, pass, dt, cast<T>(settings.gravity_m_s2),
                                                     lo_, hi_, wall_block_loads_, load, pair_split_, finish_split_,
                                                     time_phases ? &phase_ticks_ : nullptr);
    pair_contacts = ft.contacts;
    timers.seconds[static_cast<int>(Kernel::pair_forces)] += ft.pair_s;
    timers.seconds[static_cast<int>(Kernel::finish)] += ft.finish_s;
    if (time_phases && ft.region_ticks > 0) {
      // Ticks to seconds by the region's own length on both clocks.
      const double s_per_tick = (ft.pair_s + ft.finish_s) / double(ft.region_ticks) / double(ft.team);
      const std::uint64_t ticks[] = {ft.finish_ticks.gather, ft.finish_ticks.walls, ft.finish_ticks.end};
      for (int k = 0; k < static_cast<int>(FinishPhase::count); ++k) timers.finish_phase_s[k] += double(ticks[k]) * s_per_tick;
    }
    kick_split_.follow(finish_split_);
    largest_overlap_m = std::max(largest_overlap_m, ft.largest_pair_overlap_m);
    for (std::size_t k = 0; k < walls.size(); ++k) {
      walls[k].load = load[k];
      largest_overlap_m = std::max(largest_overlap_m, double(load[k].largest_overlap_m));
    }
    if (record_stress) add_pair_contact_stress(particles, nlist_, near_, pair_buffers_, contact_stress.data());
    return ft.drift;
  }

  template <class G>
  static T reach_of(const G& geo) {
    if constexpr (requires { geo.bound_radius; }) return geo.bound_radius;
    else return T(0);
  }

  // Wall pieces within reach of each particle, for the walls' positions now.
  void mark_near() {
    RigidMotionZ<T> motion[kMaxWallPieces];
    for (std::size_t k = 0; k < walls.size(); ++k) motion[k] = motion_of(walls[k]);
    mark_near_walls(particles, wall_groups_, motion, skin_, wall_near_);
    for (auto& b : bodies) b.angle_at_build_rad = b.angle_rad;
  }

  // Of those, the pieces within the near shell now: the wall pass tests only
  // these (valid while a particle's and a wall's travel stay below the shell).
  void mark_close() {
    RigidMotionZ<T> motion[kMaxWallPieces];
    for (std::size_t k = 0; k < walls.size(); ++k) motion[k] = motion_of(walls[k]);
    mark_near_walls(particles, wall_groups_, motion, near_shell_, wall_close_, wall_near_.data());
    for (auto& b : bodies) b.angle_at_near_build_rad = b.angle_rad;
  }

  // The threads' first ranges of blocks for the pair and finish passes,
  // balanced by the estimated work of each block (weights: cycles per item
  // fitted to cycles per thread measured on two threads, docs/performance.md):
  // the pair pass tests every near entry (4) and lists, copies, evaluates
  // and scatters every contact (100); the finish pass adds every partner
  // share (8), tests every close wall piece (70) and kicks every particle
  // (15). Results do not depend on it.
  void balance_blocks() {
    const std::int64_t n = static_cast<std::int64_t>(particles.size());
    const std::int64_t blocks = pair_block_count(n);
    const int threads = omp_get_max_threads();
    // Seeded once (again only if the thread count changed); from then on the
    // passes' own times move the boundaries (block_split.hpp), also across
    // near builds and sorts.
    if (pair_split_.fits(blocks, threads) && finish_split_.fits(blocks, threads)) return;
    std::vector<double> pair_cost(blocks, 1.0), finish_cost(blocks, 1.0);  // per block, estimated cycles
    for (std::int64_t b = 0; b < blocks; ++b) {
      const std::int64_t first = b * kPairBlock, last = std::min(n, first + kPairBlock);
      double touching = 0, close = 0;
      for (std::int32_t q = near_.upper_offset[first]; q < near_.upper_offset[last]; ++q) touching += pair_buffers_.near_touching[q];
      for (std::int64_t i = first; i < last; ++i) close += std::popcount(wall_close_[i]);
      pair_cost[b] += 4.0 * (near_.upper_offset[last] - near_.upper_offset[first]) + 100.0 * touching;
      finish_cost[b] += 8.0 * (near_.lower_offset[last] - near_.lower_offset[first]) + 70.0 * close + 15.0 * double(last - first);
    }
    pair_split_.balance(pair_cost, threads);
    finish_split_.balance(finish_cost, threads);
  }

  // Sorts the pieces into the per-type arrays the wall kernel loops over, and
  // finds how far each rotating body reaches from the axis.
  void group_walls() {
    for (auto& b : bodies) {
      b.reach_m = 0;
      for (const auto& w : walls)
        if (w.body == static_cast<int>(&b - bodies.data()))
          std::visit([&](const auto& geo) { b.reach_m = std::max(b.reach_m, double(reach_of(geo))); }, w.geometry);
    }
    std::apply([](auto&... g) { (g.clear(), ...); }, wall_groups_);
    for (std::size_t k = 0; k < walls.size(); ++k) {
      std::visit([&](const auto& geo) {
        using G = std::decay_t<decltype(geo)>;
        std::get<std::vector<PlacedWall<T, G>>>(wall_groups_).push_back({geo, static_cast<int>(k), walls[k].material});
      }, walls[k].geometry);
    }
  }

  std::vector<std::string> material_names_;
  Vec3<T> lo_{0, 0, 0}, hi_{0, 0, 0};
  bool has_domain_ = false, prepared_ = false;
  bool drift_ahead_ = false;  // the last step ran the next one's opening kick and drift (step(true))
  DriftSums ahead_sums_;      // that drift's checks
  double dt_ = 0;
  T skin_ = 0;
  ContactTimeReport contact_time_;
  CellGrid<T> grid_;
  CellSort sort_;
  NeighborList nlist_;
  NearList<T> near_;
  std::vector<FinishPhaseTicks> phase_ticks_;  // per thread, with time_phases
  T near_shell_ = 0;            // m
  double near_travel_m_ = 0;       // bound on any particle's displacement since the near build
  double neighbour_travel_m_ = 0;  // the same since the neighbour build
  // Rebuild the near list when a particle may have moved this fraction of
  // the shell, the neighbour list this fraction of the skin (half of it
  // closes a gap; the rest is margin for rounding).
  static constexpr double kTravelLimit = 0.45;
  ContactHistory<T> history_;
  PairBuffers<T> pair_buffers_;
  std::vector<Vec3<T>> position_at_build_;
  std::vector<Vec3<T>> scratch_vec_;
  std::vector<T> scratch_real_;
  std::vector<std::int32_t> scratch_i32_;
  std::vector<Quat<T>> scratch_quat_;
  // One scratch per array size: a shared one would be reallocated (and its
  // pages faulted in) at every switch between sizes (measured: 10 ms per
  // rebuild instead of 3).
  std::vector<std::int32_t> scratch_partner_;
  std::vector<Vec3<T>> scratch_tangential_, scratch_wall_history_;
  WallGroups<T> wall_groups_;
  std::vector<Vec3<T>> wall_history_;  // n x pieces, m
  std::vector<std::uint32_t> wall_touching_;  // n, bit k: touching piece k
  std::vector<std::uint32_t> wall_near_;      // n, bit k: piece k within reach since the last build
  std::vector<WallLaneStorage<T>> wall_lanes_;  // per thread
  std::vector<std::uint32_t> wall_close_;     // n, bit k: piece k within the near shell since the near build
  std::vector<std::uint32_t> scratch_u32_;
  std::vector<WallLoad<T>> wall_block_loads_;
  BlockSplit pair_split_, finish_split_;
  BlockSplit kick_split_;  // the finish pass's ranges (kick + drift runs each block on the core that finished it)
};

}  // namespace mixstress
