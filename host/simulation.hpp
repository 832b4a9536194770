#pragma once
// The time loop of a DEM scene: velocity Verlet over the particle store, the
// contact lists (host/contact_lists.hpp), the walls and rotating bodies
// (host/wall_set.hpp), with the time step from host/time_step_policy.hpp.
// `Model` is the contact model the scene composed (kernels/contact_model.hpp);
// it is fixed for the whole loop. The force evaluation itself is the
// execution layer host/openmp/force_pass.hpp (OpenMP threads over blocks).
#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "../kernels/contact_model.hpp"
#include "openmp/force_pass.hpp"
#include "openmp/contact_stress.hpp"
#include "openmp/kick_drift.hpp"
#include "../kernels/integrate.hpp"
#include "../kernels/pair_forces.hpp"
#include "../kernels/particle_store.hpp"
#include "contact_lists.hpp"
#include "diagnostics.hpp"
#include "errors.hpp"
#include "half_vessel.hpp"
#include "load_balance.hpp"
#include "scene_checks.hpp"
#include "time_step_policy.hpp"
#include "timing.hpp"
#include "wall_set.hpp"

namespace mixstress {

// What the caller does right after a step, declared before it. Only when
// nothing reads the particles in between does the step's finish pass also
// run the next step's opening kick and drift (one pass over the particles
// instead of two; the same bits either way, test_determinism).
struct StepUse {
  bool read_particles = true;  // positions or velocities are read after the step (force results always may be)
  bool record_stress = false;  // fill contact_stress with this step's per-particle contact stresses
};

template <class T, class Model>
class Simulation : public SceneSetup<T> {
  using Setup = SceneSetup<T>;
  using Setup::has_domain_, Setup::hi_, Setup::lo_, Setup::prepared_, Setup::settings_;

 public:
  using Real = T;
  ParticleStore<T> particles;
  PairTable<T, Model> table;
  KernelTimers timers;

  double time_s = 0;
  std::int64_t step_count = 0;
  std::int64_t pair_contacts = 0;        // of the last force evaluation
  std::int64_t image_pair_contacts = 0;  // of those, with an image (a half vessel's pairs across the seam)
  // The largest overlap (m) of any particle-particle or particle-wall
  // contact in the force evaluations since the caller last set it to 0
  // (e.g. over a timed segment: is the stiffness stiff enough?).
  double largest_overlap_m = 0;
  // Per-particle contact stress sum_c f (x) l (N m) of the last step that
  // asked for it (StepUse::record_stress).
  std::vector<Mat3<T>> contact_stress;
  // With it, the other estimators' sums (kernels/stress_estimators.hpp), the
  // per-face one in this basis (the measurement cells').
  std::vector<StressAlternatives<T>> contact_stress_alternatives;
  FaceBasis<T> stress_face_basis{};
  // Time the finish pass's phases block by block into timers.finish_phase_s
  // (a clock read per phase and block, host/openmp/cycle_clock.hpp; no
  // measurable cost, docs/performance.md).
  bool time_phases = false;

  explicit Simulation(int materials) : table(materials) { material_names_.resize(materials); }

  void set_material_name(int m, std::string name) { material_names_.at(m) = std::move(name); }
  const std::string& material_name(int m) const { return material_names_.at(m); }

  // Adds a solid sphere; checks every value. Returns its id.
  std::int32_t add_sphere(Vec3<double> x, Vec3<double> v, Vec3<double> w, double radius_m, double density_kg_m3, int material) {
    const std::int32_t id = static_cast<std::int32_t>(particles.size());
    const double mass = density_kg_m3 * 4.0 / 3.0 * M_PI * radius_m * radius_m * radius_m;
    check_new_particle("add_sphere", id, x, v, w, radius_m, mass, density_kg_m3, material, table.materials, has_domain_, lo_, hi_);
    const double inertia = 0.4 * mass * radius_m * radius_m;
    typename ParticleStore<T>::Record r;
    r.position = cast<T>(x);
    r.velocity = cast<T>(v);
    r.angular_velocity = cast<T>(w);
    r.radius = T(radius_m);
    r.inv_mass = T(1 / mass);
    r.inv_inertia = T(1 / inertia);
    r.material = material;
    particles.push_back(r);
    prepared_ = false;
    return id;
  }

  int add_body(std::string name, double omega_rad_s, double angle_rad = 0) {
    return walls_.add_body(std::move(name), omega_rad_s, angle_rad);
  }

  void add_wall(std::string name, WallGeometry<T> geometry, int material, int body = -1) {
    walls_.add(std::move(name), geometry, material, table.materials, body);
    prepared_ = false;
  }
  const std::vector<WallPiece<T>>& walls() const { return walls_.pieces; }
  // The bodies' rates may be changed between steps (a ramp); their angles
  // are state.
  std::vector<RotatingBody>& bodies() { return walls_.bodies; }
  const std::vector<RotatingBody>& bodies() const { return walls_.bodies; }
  RigidMotionZ<T> motion_of(const WallPiece<T>& w) const { return walls_.motion_of(w); }

  // Shortest contact duration among the pairs that can occur, by the
  // model's estimate (Model::contact_time_s).
  ContactTimeReport contact_time() const {
    std::vector<LightestParticle> lightest(table.materials);
    for (std::size_t i = 0; i < particles.size(); ++i) {
      const double m = 1.0 / double(particles.inv_mass[i]);
      LightestParticle& l = lightest[particles.material[i]];
      if (m < l.mass_kg) l = {m, double(particles.radius[i])};
    }
    return shortest_contact_time(
        lightest, [&](int a, int b, double m_eff, double r_eff) { return Model::contact_time_s(table.pair(a, b), m_eff, r_eff); },
        [&](int a, int b) { return Model::contact_time_law(table.pair(a, b)); },
        [&](int m) -> const std::string& { return material_name(m); }, walls_.pieces);
  }

  double dt() const { return dt_; }
  double skin() const { return double(lists_.skin()); }

  // Simulates half of a scene that is the same after half a turn about z
  // (host/half_turn.hpp); set before the simulation is prepared. The walls'
  // loads and the particles' sums are then the half's: a full vessel's are
  // twice them.
  void set_half_turn_periodic(HalfTurnPeriodic h) {
    if (prepared_) throw std::logic_error("the half-turn periodic boundary is set before the simulation is prepared");
    half_.request = std::move(h);
    half_.on = true;
  }
  bool half_turn_periodic() const { return half_.on; }
  // The touching particle pairs of the whole vessel at the last force
  // evaluation: a half's twice, less its pairs across the seam (each of
  // those is counted by both of its particles, one with the other's image).
  std::int64_t vessel_pair_contacts() const { return half_.on ? 2 * pair_contacts - image_pair_contacts : pair_contacts; }
  // The images of the last neighbour build (particles within reach of the seam).
  std::size_t image_count() const { return half_.on ? half_.images.count() : 0; }
  // Particles turned back into the half at the neighbour builds so far.
  std::int64_t seam_crossings() const { return half_.crossings; }

  // Checks the time step, builds the grid, sorts, builds the neighbour list
  // and evaluates the forces of the initial state.
  void prepare() {
    configure();
    lists_.size_for(particles, particles.size());
    rebuild();
    lists_.reserve_buffers();
    // The forces before the first step: the springs have not grown (no step
    // came before), the rolling torque is limited by the coming step.
    evaluate_forces<FinishEnd::forces>(ContactClock<T>::first_evaluation(T(dt_)), false);
    prepared_ = true;
  }

  // Room in the per-pair arrays for more pairs than now (see ContactLists);
  // a copy of a simulation (vectors copy their sizes, not their capacities)
  // calls it before it is timed.
  void reserve_buffers() { lists_.reserve_buffers(); }

  // One velocity Verlet step; `use` says what the caller reads after it.
  void step(StepUse use = {}) {
    if (!prepared_) prepare();
    const T dt = T(dt_);
    DriftStatus ds;
    {
      ScopedTimer t(timers, Kernel::kick_drift);
      ds = drift_ahead_ ? drift_status(particles, ahead_sums_, lo_, hi_)
                        : kick_drift(particles, dt, cast<T>(settings_.gravity_m_s2), lo_, hi_, kick_split_);
      drift_ahead_ = false;
      if (ds.bad_slot >= 0) this->report_escape(particles, ds.bad_slot, time_s + dt_, step_count + 1);
    }
    time_s += dt_;
    ++step_count;
    // No particle has moved more than the lists' travel bounds since they
    // were built (the largest speed of each step times dt, summed).
    const bool walls_moved = walls_.turn(dt_, double(lists_.skin()));
    using Due = typename ContactLists<T, Model::has_history>::Due;
    const Due due = lists_.travel(dt_ * std::sqrt(double(ds.max_speed2)), walls_moved, walls_.travel_since_near_build_m());
    if (due == Due::neighbour) rebuild();
    else if (due == Due::near) rebuild_near();
    if (!use.read_particles && !use.record_stress) {
      ahead_sums_ = evaluate_forces<FinishEnd::kick_drift>(ContactClock<T>::step(dt), false);
      drift_ahead_ = true;
    } else {
      evaluate_forces<FinishEnd::kick>(ContactClock<T>::step(dt), use.record_stress);
    }
  }

  // `steps` steps, each but the last fused with the next one's drift.
  void run(std::int64_t steps) {
    for (std::int64_t s = 0; s < steps; ++s) step({.read_particles = s + 1 == steps});
  }

  // The particles are half a step ahead of time_s (the last step was told
  // nothing reads them): their positions and velocities are not those of a
  // step's end.
  bool drift_ahead() const { return drift_ahead_; }
  // Refuses a state half a step ahead (before it is saved or read as a whole).
  void require_step_end() const {
    if (drift_ahead_)
      throw std::logic_error("the state is read half a step ahead (a step said nothing reads it must be followed by another)");
  }

  // Total load of the walls of a body (-1: the fixed walls).
  WallLoad<T> body_load(int body) const { return walls_.body_load(body); }
  std::int64_t wall_contacts() const { return walls_.contacts(); }
  double kinetic_energy() const { return mixstress::kinetic_energy(*this); }
  DeepestContact deepest_contact() const {
    if (!half_.on) return mixstress::deepest_contact(*this, particles);
    ParticleStore<T> with_images = particles;
    half_.images.append(with_images, particles.size());
    return mixstress::deepest_contact(*this, with_images);
  }

  // Every piece of state an exact restart needs, by name; saving and loading
  // walk the same list. `v.array(name, vector, width)` with width the number
  // of entries per particle; `v.scalar(name, value)`. Saving stashes the
  // pairs' history into the per-particle slots first.
  template <class V>
  void visit_state(V& v) {
    require_step_end();
    v.scalar("state/time_s", time_s);
    v.scalar("state/step_count", step_count);
    particles.for_each_named_field([&](const char* name, auto& field) { v.array(std::string("particles/") + name, field, 1); });
    lists_.visit_state(v, settings_.history_slots);
    if (!v.optional_scalar("diagnostics/largest_overlap_m", largest_overlap_m)) largest_overlap_m = 0;
    walls_.visit_state(v);
    if (!v.optional_scalar("diagnostics/pair_contacts", pair_contacts)) pair_contacts = 0;
    if (!v.optional_scalar("diagnostics/image_pair_contacts", image_pair_contacts)) image_pair_contacts = 0;
  }
  // What save_state writes: the pairs' history moved into the per-particle
  // slots, then every array.
  template <class V>
  void save_to(V& v) {
    require_step_end();
    half_.with_images(particles, [&] { lists_.stash_pair_history(particles); });
    visit_state(v);
  }

  // After visit_state has loaded a saved state into a scene built the same
  // way: the lists exactly as they were at the last build, keeping the
  // loaded forces.
  void resume_loaded_state() {
    configure();
    lists_.size_for(particles, 0);
    if (half_.on) {
      // The images of the saved build, from the positions of then.
      const ImageCells cells = choose_images(lists_.position_at_build());
      const std::vector<Vec3<T>> at_build = half_.images.positions_of(lists_.position_at_build());
      half_.with_images(particles, [&] { lists_.rebuild_as_saved(particles, walls_, &kick_split_, cells, &at_build); });
    } else {
      lists_.rebuild_as_saved(particles, walls_, &kick_split_);
    }
    seed_blocks();
    lists_.reserve_buffers();
    prepared_ = true;
  }

  const NeighborList& neighbor_list() const { return lists_.neighbor_list(); }
  const NearList<T>& near_list() const { return lists_.near_list(); }
  const CellGrid<T>& cell_grid() const { return lists_.cell_grid(); }
  double near_shell() const { return double(lists_.shell()); }
  double neighbour_travel_m() const { return lists_.neighbour_travel_m(); }
  const ContactTimeReport& contact_time_report() const { return contact_time_; }
  // Of the particles present, m (what largest_overlap_m is reported against).
  double smallest_radius_m() const {
    return particles.radius.empty() ? 0.0 : double(*std::min_element(particles.radius.begin(), particles.radius.end()));
  }

  // Sorts particles by cell and rebuilds every list (normally when the
  // travel bounds say so; tests call it to compare against brute force).
  // A half vessel stashes the history with the last build's images (their
  // ids are the keys), then turns the particles that crossed the seam back
  // into the half, then sorts and chooses the new images.
  void rebuild() {
    {
      ScopedTimer t(timers, Kernel::sort);
      if (half_.on) {
        half_.stash_and_turn(particles, lists_, walls_);
        lists_.sort_stashed(particles, walls_);
      } else {
        lists_.sort(particles, walls_);
      }
    }
    ScopedTimer t(timers, Kernel::neighbor);
    if (half_.on) {
      const ImageCells cells = choose_images(particles.position);
      half_.with_images(particles, [&] { lists_.build(particles, walls_, &kick_split_, cells); });
    } else {
      lists_.build(particles, walls_, &kick_split_);
    }
    seed_blocks();
  }

 private:
  void rebuild_near() {
    ScopedTimer t(timers, Kernel::neighbor);
    half_.with_images(particles, [&] { lists_.rebuild_near(particles, walls_, &kick_split_); });
    seed_blocks();
  }

  // The images for `position` (the particles within the largest pair
  // reach, 2 r_max + skin, of the seam) and their cells.
  ImageCells choose_images(const std::vector<Vec3<T>>& position) {
    return half_.choose(position, lists_.cell_grid(), T(2) * r_max_ + lists_.skin(), particles.id, particles.size());
  }

  // What prepare() and resume_loaded_state() share: input checks, contact
  // time and time step, skin, cell grid, wall groups.
  void configure() {
    if (particles.size() == 0) throw InputError("the scene has no particles");
    check_list_settings(settings_, 1);
    contact_time_ = contact_time();
    dt_ = choose_time_step(settings_, contact_time_);
    T r_max = 0, r_min = std::numeric_limits<T>::infinity();
    for (T r : particles.radius) r_max = std::max(r_max, r), r_min = std::min(r_min, r);
    check_precision(lo_, hi_, r_min);
    const T skin_m = settings_.skin_m > 0 ? T(settings_.skin_m) : T(0.2) * r_max;
    lists_.configure(lo_, hi_, r_max, skin_m, T(settings_.near_shell_fraction) * skin_m, settings_.history_slots);
    walls_.configure(particles.size());
    r_max_ = r_max;
    if (half_.on) half_.images.configure(half_.request, walls_.pieces.size());
  }

  void seed_blocks() {
    const auto& walls_close = walls_.close();
    seed_block_ranges(static_cast<std::int64_t>(particles.size()), lists_.near_list(), lists_.buffers(), walls_close, omp_get_max_threads(),
                      pair_split_, finish_split_);
  }

  // Pair pass, then the fused gather + walls (+ closing kick) pass, in one
  // parallel region (host/openmp/force_pass.hpp). The kernel timers get the
  // master thread's two phases. Returns the drift's sums of
  // FinishEnd::kick_drift.
  template <FinishEnd End>
  DriftSums evaluate_forces(ContactClock<T> clock, bool record_stress) {
    RigidMotionZ<T> motion[kMaxWallPieces];
    WallLoad<T> load[kMaxWallPieces];
    WallPass<T> pass = walls_.pass(motion);
    const std::size_t owned = particles.size();
    DriftSums drift;
    half_.with_images(particles, [&] { drift = evaluate_forces_of<End>(owned, clock, record_stress, load, pass); });
    if (record_stress) {
      contact_stress.resize(owned);
      contact_stress_alternatives.resize(owned);
    }
    return drift;
  }
  // The force pass over the first `owned` particles of the store (the
  // images, if any, after them).
  template <FinishEnd End>
  DriftSums evaluate_forces_of(std::size_t owned, ContactClock<T> clock, bool record_stress, WallLoad<T>* load, WallPass<T>& pass) {
    if (record_stress) {
      contact_stress.assign(particles.size(), Mat3<T>{});
      contact_stress_alternatives.assign(particles.size(), StressAlternatives<T>{});
      pass.stress = contact_stress.data();
      pass.alternatives = contact_stress_alternatives.data();
      pass.face_basis = stress_face_basis;
    }
    const ForcePassTimes ft = force_pass<Model, End>(particles, std::int64_t(owned), lists_.near_list(), table, lists_.buffers(), pass,
                                                     clock, cast<T>(settings_.gravity_m_s2), lo_, hi_, walls_.block_loads(), load,
                                                     pair_split_, finish_split_, time_phases ? &phase_ticks_ : nullptr);
    pair_contacts = ft.contacts;
    image_pair_contacts = ft.image_contacts;
    add_force_pass_times(timers, ft, time_phases);
    kick_split_.follow(finish_split_);
    largest_overlap_m = std::max(largest_overlap_m, ft.largest_pair_overlap_m);
    for (std::size_t k = 0; k < walls_.pieces.size(); ++k) {
      walls_.pieces[k].load = load[k];
      largest_overlap_m = std::max(largest_overlap_m, double(load[k].largest_overlap_m));
    }
    if (record_stress)
      add_pair_contact_stress(particles, lists_.neighbor_list(), lists_.near_list(), lists_.buffers(), contact_stress.data(),
                              contact_stress_alternatives.data(), stress_face_basis);
    return ft.drift;
  }

  std::vector<std::string> material_names_;
  HalfVessel<T> half_;        // a half vessel, periodic across half a turn, if asked for
  T r_max_ = 0;               // m, the largest radius (configure)
  bool drift_ahead_ = false;  // the last step ran the next one's opening kick and drift
  DriftSums ahead_sums_;      // that drift's checks
  double dt_ = 0;
  ContactTimeReport contact_time_;
  ContactLists<T, Model::has_history> lists_;
  WallSet<T> walls_;
  std::vector<FinishPhaseTicks> phase_ticks_;  // per thread, with time_phases
  BlockSplit pair_split_, finish_split_;
  BlockSplit kick_split_;  // the finish pass's ranges (kick + drift runs each block on the core that finished it)
};

}  // namespace mixstress
