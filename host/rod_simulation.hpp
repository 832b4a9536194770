#pragma once
// The time loop of a scene of rods (sphero-cylinders; a sphere is a rod of
// half length 0, so rods and spheres share a scene): velocity Verlet with
// the exact free-rotor drift of the rotation (kernels/rod_integrate.hpp),
// composed of the sphere engine's parts (host/simulation.hpp): the contact
// lists with two points per pair (candidates by bounding spheres, near
// entries by the exact capsule distance, host/contact_lists.hpp), the wall
// pieces and rotating bodies (host/wall_set.hpp), the time-step policy
// (host/time_step_policy.hpp). The passes: host/openmp/rod_force_pass.hpp.
// The same bits on any thread count.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "../kernels/capsule_geometry.hpp"
#include "../kernels/contact_model.hpp"
#include "../kernels/particle_store.hpp"
#include "../kernels/rigid_rotation.hpp"
#include "contact_lists.hpp"
#include "errors.hpp"
#include "load_balance.hpp"
#include "openmp/rod_force_pass.hpp"
#include "rod_point_loads.hpp"
#include "scene_checks.hpp"
#include "time_step_policy.hpp"
#include "timing.hpp"
#include "wall_set.hpp"

namespace mixstress {

template <class T, class Model>
class RodSimulation : public SceneSetup<T> {
  using Setup = SceneSetup<T>;
  using Setup::has_domain_, Setup::hi_, Setup::lo_, Setup::prepared_, Setup::settings_;

 public:
  using Real = T;
  ParticleStore<T> particles;
  PairTable<T, Model> table;
  double time_s = 0;
  std::int64_t step_count = 0;
  std::int64_t pair_contacts = 0;  // touching points of the last force evaluation
  double largest_overlap_m = 0;    // of any point since the caller last set it to 0
  // Wall-clock time per pass (host/timing.hpp's names): kick + drift; sort;
  // neighbour and near lists; pair forces (the master thread's pair phase);
  // gather + walls + closing kick (the rest of the force pass).
  KernelTimers timers;
  // The parallel regime of capsule pairs (capsule_capsule); enter <= 0:
  // parallel_tolerance_for an overlap of 1 % of the smallest cap radius
  // over the longest cylinder.
  ParallelTolerance<T> parallel_tolerance{T(0), T(0)};

  explicit RodSimulation(int materials) : table(materials) { particles.with_orientation = true; }

  // Adds a solid sphero-cylinder: centre x, velocity v, lab angular
  // velocity w, orientation (body -> lab, body z the axis; unit), cap
  // radius, half length of the axis segment (0: a sphere). Checks every
  // value. Returns its id.
  std::int32_t add_rod(Vec3<double> x, Vec3<double> v, Vec3<double> w, Quat<double> orientation, double radius_m, double half_length_m,
                       double density_kg_m3, int material) {
    const std::int32_t id = static_cast<std::int32_t>(particles.size());
    check_new_rod(id, x, v, w, orientation, radius_m, half_length_m, density_kg_m3, material);
    const CapsuleInertia<double> in = capsule_inertia(density_kg_m3, radius_m, half_length_m);
    const Quat<double> q = normalized(orientation);
    typename ParticleStore<T>::Record r;
    r.position = cast<T>(x);
    r.velocity = cast<T>(v);
    r.radius = T(radius_m);
    r.half_length = T(half_length_m);
    r.inv_mass = T(1 / in.mass);
    r.inv_inertia = T(1 / in.perp);
    r.inv_inertia_axial = T(1 / in.axial);
    r.orientation = Quat<T>{T(q.w), T(q.x), T(q.y), T(q.z)};
    r.angular_momentum = lab_angular_momentum(r.orientation, cast<T>(w), r.inv_inertia_axial, r.inv_inertia);
    r.angular_velocity = lab_angular_velocity(r.orientation, r.angular_momentum, r.inv_inertia_axial, r.inv_inertia);
    r.material = material;
    particles.push_back(r);
    prepared_ = false;
    return id;
  }
  std::int32_t add_sphere(Vec3<double> x, Vec3<double> v, Vec3<double> w, double radius_m, double density_kg_m3, int material) {
    return add_rod(x, v, w, Quat<double>{1, 0, 0, 0}, radius_m, 0.0, density_kg_m3, material);
  }

  int add_body(std::string name, double omega_rad_s, double angle_rad = 0) {
    return walls_.add_body(std::move(name), omega_rad_s, angle_rad);
  }
  void add_wall(std::string name, WallGeometry<T> geometry, int material, int body = -1) {
    walls_.add(std::move(name), geometry, material, table.materials, body);
    prepared_ = false;
  }
  const std::vector<WallPiece<T>>& walls() const { return walls_.pieces; }
  std::vector<RotatingBody>& bodies() { return walls_.bodies; }
  WallLoad<T> body_load(int body) const { return walls_.body_load(body); }

  // Shortest contact duration among the pairs that can occur, by the
  // model's estimate at the smallest effective contact mass of each
  // material's rods: the smaller of the normal (rod_normal_contact_mass) and
  // the tangential one (rod_tangential_contact_mass, 2m/7 for a sphere:
  // conservative where the tangential spring is softer).
  ContactTimeReport contact_time() const {
    std::vector<LightestParticle> lightest(table.materials);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double m = 1.0 / double(particles.inv_mass[i]), a = double(particles.half_length[i]), r = double(particles.radius[i]);
      const double ip = 1.0 / double(particles.inv_inertia[i]), ia = 1.0 / double(particles.inv_inertia_axial[i]);
      const double m_c = std::min(rod_normal_contact_mass(m, ip, a), rod_tangential_contact_mass(m, ia, ip, a, r));
      LightestParticle& l = lightest[particles.material[i]];
      if (m_c < l.mass_kg) l = {m_c, r};
    }
    return shortest_contact_time(
        lightest, [&](int a, int b, double m_eff, double r_eff) { return Model::contact_time_s(table.pair(a, b), m_eff, r_eff); },
        [&](int a, int b) { return Model::contact_time_law(table.pair(a, b)); }, [&](int m) { return fmt::format("material {}", m); },
        walls_.pieces);
  }
  double dt() const { return dt_; }

  // Checks the time step, builds the lists and evaluates the forces of the
  // initial state.
  void prepare() {
    configure();
    const std::size_t n = particles.size(), pieces = walls_.pieces.size();
    wall_history_.assign(n * pieces * 2, Vec3<T>{0, 0, 0});
    wall_touching_.assign(n, 0);
    lists_.size_for(particles, n);
    rebuild();
    lists_.reserve_buffers();
    evaluate_forces(ContactClock<T>::first_evaluation(T(dt_)), false);
    prepared_ = true;
  }

  // One step; with `record`, the point loads of its force evaluation are
  // recorded first (host/rod_point_loads.hpp), the step itself unchanged.
  void step(RodPointLoads<T>* record = nullptr) {
    if (!prepared_) prepare();
    const T dt = T(dt_);
    RodDriftSums ds;
    {
      ScopedTimer t(timers, Kernel::kick_drift);
      ds = rod_kick_drift(view(particles), std::int64_t(particles.size()), dt, cast<T>(settings_.gravity_m_s2), lo_, hi_,
                          team_.finish_split);
    }
    if (ds.outside > 0) report_escape();
    time_s += dt_;
    ++step_count;
    const bool walls_moved = walls_.turn(dt_, double(lists_.skin()));
    using Due = typename ContactLists<T, true>::Due;
    const Due due = lists_.travel(dt_ * ds.max_point_speed, walls_moved, walls_.travel_since_near_build_m());
    if (due == Due::neighbour) rebuild();
    else if (due == Due::near) rebuild_near();
    if (record) record_point_loads(ContactClock<T>::step(dt), *record);
    evaluate_forces(ContactClock<T>::step(dt), true);
  }
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step();
  }

  // Translational and rotational, J.
  double kinetic_energy() const {
    double e = 0;
    for (std::size_t i = 0; i < particles.size(); ++i)
      e += 0.5 * norm2(cast<double>(particles.velocity[i])) / double(particles.inv_mass[i]) +
           double(rotational_energy(particles.orientation[i], particles.angular_momentum[i], particles.inv_inertia_axial[i],
                                    particles.inv_inertia[i]));
    return e;
  }

  // Slot of the particle with persistent id `id` (the lists sort them).
  std::int64_t slot_of(std::int32_t id) const {
    for (std::size_t i = 0; i < particles.size(); ++i)
      if (particles.id[i] == id) return std::int64_t(i);
    throw std::out_of_range(fmt::format("no particle with id {}", id));
  }

  // Every piece of state an exact restart needs, by name (the particles'
  // fields with the orientation and angular momentum, the pairs' history
  // per point, keyed by partner id * 2 + point, and the walls' per
  // particle, piece and point); saving and loading walk the same list, as
  // Simulation::visit_state (host/state_file.hpp). The two-point mode of a
  // pair is not state of its own: it is read from the pair's touching
  // flags (kernels/rod_pair_pass.hpp), which are not saved either but
  // restored from the history where a point's spring is not zero, as at
  // every neighbour rebuild. So a touching point whose spring is exactly
  // zero (no friction, or no tangential motion yet) resumes as not
  // touching: exact unless such a pair is between the parallel regime's
  // entering and leaving tolerances at the save.
  template <class V>
  void visit_state(V& v) {
    v.scalar("state/time_s", time_s);
    v.scalar("state/step_count", step_count);
    particles.for_each_named_field([&](const char* name, auto& field) { v.array(std::string("particles/") + name, field, 1); });
    lists_.visit_state(v, settings_.history_slots);
    if (!v.optional_scalar("diagnostics/largest_overlap_m", largest_overlap_m)) largest_overlap_m = 0;
    v.array("rod_walls/tangential", wall_history_, 2 * walls_.pieces.size());
    v.array("rod_walls/touching", wall_touching_, 1);
    walls_.visit_bodies(v);
    walls_.visit_loads(v);
    if (!v.optional_scalar("diagnostics/pair_contacts", pair_contacts)) pair_contacts = 0;
  }
  // What save_state writes: the pairs' history moved into the per-particle
  // slots, then every array.
  template <class V>
  void save_to(V& v) {
    lists_.stash_pair_history(particles);
    visit_state(v);
  }
  // Every step ends at a step's end (no step runs the next one's drift):
  // there for save_state, which asks.
  void require_step_end() const {}
  // After visit_state has loaded a saved state into a scene built the same
  // way: the lists exactly as they were at the last build, keeping the
  // loaded forces and the walls' history.
  void resume_loaded_state() {
    configure();
    lists_.size_for(particles, 0);
    lists_.rebuild_as_saved(particles, walls_, nullptr);
    fill_rod_pair_scalars(particles, pair_scalars_);
    lists_.reserve_buffers();
    prepared_ = true;
  }

  const NearList<T>& near_list() const { return lists_.near_list(); }
  const NeighborList& neighbor_list() const { return lists_.neighbor_list(); }

 private:
  void check_new_rod(std::int32_t id, Vec3<double> x, Vec3<double> v, Vec3<double> w, Quat<double> q, double radius_m, double half_length_m,
                     double density_kg_m3, int material) const {
    if (!(half_length_m >= 0) || !std::isfinite(half_length_m))
      throw InputError(fmt::format("particle {}: half length {} m must be >= 0 and finite", id, half_length_m));
    const double mass = capsule_inertia(density_kg_m3, radius_m, half_length_m).mass;
    check_new_particle("add_rod", id, x, v, w, radius_m, mass, density_kg_m3, material, table.materials, has_domain_, lo_, hi_);
    // A rod that cannot lie in the domain in any orientation along an axis
    // (the rod mixer refuses one longer than the vessel's radius).
    const double length_m = 2 * (half_length_m + radius_m);
    const double extent_m = std::min({double(hi_.x - lo_.x), double(hi_.y - lo_.y), double(hi_.z - lo_.z)});
    if (length_m > extent_m)
      throw InputError(
          fmt::format("particle {}: rod length {:.6g} m (2 (half length + radius)) exceeds the domain's smallest extent {:.6g} m", id,
                      length_m, extent_m));
    const double q_norm = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!(std::abs(q_norm - 1) <= kUnitTolerance))
      throw InputError(
          fmt::format("particle {}: orientation ({}, {}, {}, {}) has norm {}, not a unit quaternion (| |q| - 1 | must be <= {})", id, q.w,
                      q.x, q.y, q.z, q_norm, kUnitTolerance));
  }
  static constexpr double kUnitTolerance = 1e-9;

  void configure() {
    if (particles.size() == 0) throw InputError("the scene has no particles");
    check_list_settings(settings_, 2);
    contact_time_ = contact_time();
    dt_ = choose_time_step(settings_, contact_time_);
    T bound_max = 0, r_max = 0, r_min = std::numeric_limits<T>::max(), a_max = 0;
    for (std::size_t i = 0; i < particles.size(); ++i) {
      bound_max = std::max(bound_max, particles.radius[i] + particles.half_length[i]);
      r_max = std::max(r_max, particles.radius[i]);
      r_min = std::min(r_min, particles.radius[i]);
      a_max = std::max(a_max, particles.half_length[i]);
    }
    check_precision(lo_, hi_, r_min);
    if (!(parallel_tolerance.enter > 0))
      parallel_tolerance = a_max > 0 ? parallel_tolerance_for(T(0.01) * r_min, T(2) * a_max) : ParallelTolerance<T>{T(0), T(0)};
    // Twice the spheres' default skin (0.4 r): the travel bound is of the
    // rods' ends, which a turning rod moves faster than its centre, so the
    // lists of an AR 3 bed at the spheres' skin were rebuilt ten times as
    // often and cost twice what the wider lists add to the pair pass
    // (docs/performance.md, rods).
    const T skin_m = settings_.skin_m > 0 ? T(settings_.skin_m) : T(0.4) * r_max;
    lists_.configure(lo_, hi_, bound_max, skin_m, T(settings_.near_shell_fraction) * skin_m, settings_.history_slots, 2);
    walls_.configure(particles.size(), false);  // the rods' wall history is wall_history_
  }

  void rebuild() {
    {
      ScopedTimer t(timers, Kernel::sort);
      lists_.sort(particles, walls_);
      const std::vector<std::int32_t>& order = lists_.sort_order();
      const std::size_t width = 2 * walls_.pieces.size();
      permute_gather_rows(wall_history_, width, order, scratch_history_,
                          [&](std::int32_t i) { return wall_touching_[i] != 0 ? width : std::size_t(0); });
      permute_gather(wall_touching_, order, scratch_touching_);
    }
    ScopedTimer t(timers, Kernel::neighbor);
    lists_.build(particles, walls_, nullptr);
    fill_rod_pair_scalars(particles, pair_scalars_);
  }
  void rebuild_near() {
    ScopedTimer t(timers, Kernel::neighbor);
    lists_.rebuild_near(particles, walls_, nullptr);
  }

  RodPairArgs<T, Model> pair_args(ContactClock<T> clock) {
    const NearList<T>& near = lists_.near_list();
    const RodLaneSource<T> entries{view(particles),     pair_scalars_.data(), view(lists_.buffers()), near.owner.data(),
                                   near.partner.data(), near.share.data(),    table.materials};
    return {entries, near.upper_offset.data(), table.constants.data(), parallel_tolerance, clock};
  }
  RodWallArgs<T, Model> wall_args(ContactClock<T> clock, const WallPass<T>& pass, const RigidMotionZ<T>* motion) {
    return {view(particles),
            pass.groups,
            static_cast<int>(walls_.pieces.size()),
            motion,
            wall_history_.data(),
            wall_touching_.data(),
            walls_.close().data(),
            table.constants.data(),
            table.materials,
            clock};
  }
  void record_point_loads(ContactClock<T> clock, RodPointLoads<T>& out) {
    RigidMotionZ<T> motion[kMaxWallPieces];
    const WallPass<T> pass = walls_.pass(motion);
    const NearList<T>& near = lists_.near_list();
    record_rod_point_loads(pair_args(clock), near.upper_offset[particles.size()], wall_args(clock, pass, motion),
                           std::int64_t(particles.size()), out);
  }

  void evaluate_forces(ContactClock<T> clock, bool closing_kick) {
    RigidMotionZ<T> motion[kMaxWallPieces];
    WallLoad<T> load[kMaxWallPieces];
    const WallPass<T> pass = walls_.pass(motion);
    const NearList<T>& near = lists_.near_list();
    // The threads' first ranges, by the work of each block (again only if
    // the thread count changed).
    seed_block_ranges(std::int64_t(particles.size()), near, lists_.buffers(), walls_.close(), omp_get_max_threads(), team_.pair_split,
                      team_.finish_split);
    const RodPairArgs<T, Model> pairs = pair_args(clock);
    const RodWallArgs<T, Model> walls = wall_args(clock, pass, motion);
    const RodPairSums s =
        rod_force_pass(pairs, near, walls, team_, load, closing_kick, T(0.5) * clock.step_s, cast<T>(settings_.gravity_m_s2),
                       std::int64_t(particles.size()), &timers.seconds[static_cast<int>(Kernel::pair_forces)],
                       &timers.seconds[static_cast<int>(Kernel::finish)]);
    pair_contacts = s.contacts;
    largest_overlap_m = std::max(largest_overlap_m, s.largest_overlap_m);
    for (std::size_t k = 0; k < walls_.pieces.size(); ++k) {
      walls_.pieces[k].load = load[k];
      largest_overlap_m = std::max(largest_overlap_m, double(load[k].largest_overlap_m));
    }
  }

  [[noreturn]] void report_escape() const {
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const Vec3<T> x = particles.position[i];
      if (!inside_box(x, lo_, hi_) || !is_finite(x) || !is_finite(particles.angular_velocity[i]))
        throw RunError(fmt::format("rod {} left the domain or is not finite at t = {:.6g} s (step {}): position ({:.6g}, {:.6g}, {:.6g}) m",
                                   particles.id[i], time_s + dt_, step_count + 1, x.x, x.y, x.z));
    }
    throw RunError("a rod's state is not finite");
  }

  double dt_ = 0;
  ContactTimeReport contact_time_;
  // With history whatever the law: a rod pair's touching flags are state
  // (the two-point regime), kept across rebuilds (stash_history_rows).
  ContactLists<T, true> lists_;
  WallSet<T> walls_;
  std::vector<Vec3<T>> wall_history_;            // n x pieces x 2, m: w xi per point (kernels/rod_contact.hpp)
  std::vector<std::uint64_t> wall_touching_;     // n, bit 2 piece + k
  RodPassTeam<T> team_;                          // the passes' lanes, loads and threads' ranges
  std::vector<RodPairScalars<T>> pair_scalars_;  // per particle, refilled after every sort
  std::vector<Vec3<T>> scratch_history_;
  std::vector<std::uint64_t> scratch_touching_;
};

}  // namespace mixstress
