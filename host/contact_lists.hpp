#pragma once
// The lists that say who may touch whom, and the memory of each contact: the
// cell grid and sort, the neighbour (Verlet) list, the near list inside it,
// the per-pair buffers, and the contact history kept per particle across
// rebuilds. A rebuild sorts the particles by cell and permutes every
// per-particle array (the store's registry, the history rows and the walls'
// rows) by the same order, so a field cannot be left behind.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "../kernels/capsule_geometry.hpp"
#include "../kernels/cell_list.hpp"
#include "../kernels/contact_history.hpp"
#include "../kernels/near_list.hpp"
#include "../kernels/neighbor_list.hpp"
#include "../kernels/pair_buffers.hpp"
#include "../kernels/particle_store.hpp"
#include "../kernels/rigid_rotation.hpp"
#include "errors.hpp"
#include "openmp/block_split.hpp"
#include "openmp/cell_sort.hpp"
#include "openmp/contact_history_pass.hpp"
#include "openmp/near_build.hpp"
#include "openmp/neighbor_build.hpp"
#include "openmp/permute.hpp"
#include "wall_set.hpp"

namespace mixstress {

template <class T, bool HasHistory>
class ContactLists {
 public:
  // Rebuild the near list when a particle may have moved this fraction of
  // the shell, the neighbour list this fraction of the skin (half of it
  // closes a gap; the rest is margin for rounding).
  static constexpr double kTravelLimit = 0.45;

  // The grid for cells of at least 2 r_max + skin over the domain box (r_max:
  // the largest bounding radius, r + a for rods); the
  // near shell; the history's slots per particle; the contact points per
  // pair (1 for spheres, 2 for rods: history is kept per point).
  void configure(Vec3<T> lo, Vec3<T> hi, T r_max, T skin_m, T shell_m, int history_slots, int points_per_pair = 1) {
    if (points_per_pair != 1 && points_per_pair != 2)
      throw InputError(fmt::format("contact points per pair = {} must be 1 or 2", points_per_pair));
    skin_ = skin_m;
    shell_ = shell_m;
    grid_ = CellGrid<T>::make(lo, hi, T(2) * r_max + skin_);
    history_.slots = history_slots;
    buffers_.points = points_per_pair;
  }
  // Sizes the history and the sort's scratch arrays for n particles: their
  // pages faulted in on the first rebuild of a run cost ~50 M cycles on
  // this VM (24 ms, 1.4 % of a 5000-step benchmark), more than ten later
  // rebuilds.
  void size_for(const ParticleStore<T>& p, std::size_t n_new_history) {
    if (n_new_history > 0) history_.resize(n_new_history);
    const std::size_t n = p.size();
    scratch_vec_.resize(n);
    scratch_real_.resize(n);
    scratch_i32_.resize(n);
    if (p.oriented()) scratch_quat_.resize(n);
    scratch_partner_.resize(history_.partner.size());
    scratch_tangential_.resize(history_.tangential.size());
  }

  // Room in the per-pair arrays for 1/8 more pairs than the neighbour list
  // holds now, so later builds do not reallocate: fresh pages fault in at
  // ~25k cycles per 4 KB on this VM (10-18 ms for the near list's arrays).
  void reserve_buffers() {
    const std::size_t m = nlist_.upper.size(), room = m + m / 8;
    nlist_.reserve(room);
    buffers_.tangential.reserve(room * std::size_t(buffers_.points));
    buffers_.touching.reserve(room * std::size_t(buffers_.points));
    near_.reserve(room, buffers_);
  }

  // Moves the pairs' history into the per-particle slots (before a sort, or
  // before the state is saved).
  void stash_pair_history(const ParticleStore<T>& p) {
    put_back_near(near_, buffers_);
    if constexpr (HasHistory) {
      if (nlist_.upper_offset.empty()) return;
      const std::int64_t bad = stash_history(nlist_, buffers_, p.id, history_);
      if (bad >= 0)
        throw RunError(
            fmt::format("contact history overflow: particle {} has more than {} contacts with larger-id partners "
                        "(raise the history slots)",
                        p.id[bad], history_.slots));
    }
  }

  // A rebuild, in two parts (timed apart): sort the particles by cell and
  // permute every per-particle array; then build the neighbour and near
  // lists and the walls' candidates.
  void sort(ParticleStore<T>& p, WallSet<T>& walls) {
    stash_pair_history(p);
    sort_stashed(p, walls);
  }
  // The sort's second part, after the history was stashed (a half vessel
  // stashes with its images there and turns the particles that crossed
  // the seam in between, host/simulation.hpp).
  void sort_stashed(ParticleStore<T>& p, WallSet<T>& walls) {
    near_.invalidate();
    sort_cells(sort_, grid_, p.position);
    p.for_each_field([&](auto& field) { permute(field); });
    // The rows by the counts and masks before those are permuted.
    const auto used_slots = [&](std::int32_t i) { return history_.count[i]; };
    permute_gather_rows(history_.partner, history_.slots, sort_.order, scratch_partner_, used_slots);
    permute_gather_rows(history_.tangential, history_.slots, sort_.order, scratch_tangential_, used_slots);
    permute_gather(history_.count, sort_.order, scratch_i32_);
    walls.permute(sort_.order);
  }
  // With `images`, the store's slots from images.owned on are images
  // (host/half_turn.hpp): in the lists, not in the walls' marks.
  void build(const ParticleStore<T>& p, WallSet<T>& walls, const BlockSplit* split, ImageCells images = {}) {
    images_ = images;
    build_from(p, p.position, split);
    const std::int64_t owned = owned_of(p);
    position_at_build_.assign(p.position.begin(), p.position.begin() + owned);
    neighbour_travel_m_ = 0;
    walls.mark_near(p, skin_, owned);
    walls.mark_close(p, shell_, owned);
  }

  // The near list from the neighbour list, for the positions now (the
  // images of the last build appended, if it had them).
  void rebuild_near(const ParticleStore<T>& p, WallSet<T>& walls, const BlockSplit* split) {
    put_back_near(near_, buffers_, split);
    build_near(p, split);
    walls.mark_close(p, shell_, owned_of(p));
  }

  // After a stash, before the particles marked in `crossing` are turned
  // half a turn (host/half_turn.hpp): each spring of a pair with one of
  // them is copied into the other particle's slots too (as seen from it,
  // -xi, keyed by the owner's id), because across the seam each of the two
  // computes the pair, its own way round. Pairs with images already have a
  // spring on each side.
  void mirror_history_of_crossing(const ParticleStore<T>& p, const std::vector<std::uint8_t>& crossing) {
    if constexpr (HasHistory) {
      if (nlist_.upper_offset.empty()) return;  // never built
      const std::int64_t owned = static_cast<std::int64_t>(crossing.size());
      for (std::int64_t i = 0; i < owned; ++i)
        for (std::int32_t e = nlist_.upper_offset[i]; e < nlist_.upper_offset[i + 1]; ++e) {
          const std::int32_t j = nlist_.upper[e];
          const Vec3<T> xi = buffers_.tangential[std::size_t(e)];
          if (j >= owned || !(crossing[i] || crossing[j]) || (xi.x == T(0) && xi.y == T(0) && xi.z == T(0))) continue;
          std::int32_t& c = history_.count[j];
          if (c == history_.slots)
            throw RunError(
                fmt::format("contact history overflow: particle {} has more than {} contacts as it crosses the seam "
                            "(raise the history slots)",
                            p.id[j], history_.slots));
          history_.partner[std::size_t(j) * history_.slots + c] = history_key<1>(p.id[i], 0);
          history_.tangential[std::size_t(j) * history_.slots + c] = Vec3<T>{-xi.x, -xi.y, -xi.z};
          ++c;
        }
    }
  }

  // A particle turned half a turn about z (host/half_turn.hpp): its
  // stashed springs turned with it.
  void turn_history_half(std::int64_t i) {
    for (int s = 0; s < history_.count[i]; ++s) {
      Vec3<T>& xi = history_.tangential[std::size_t(i) * history_.slots + s];
      xi = Vec3<T>{-xi.x, -xi.y, xi.z};
    }
  }
  const std::vector<Vec3<T>>& position_at_build() const { return position_at_build_; }

  // After a saved state was loaded: the neighbour list exactly as at the
  // last build (from the positions of that build, which are already in
  // sorted order, so the sort is the identity), and the walls' candidates.
  // With images (appended to `p`), `images_at_build` holds the positions
  // at the build of the particles and their images.
  void rebuild_as_saved(ParticleStore<T>& p, WallSet<T>& walls, const BlockSplit* split, ImageCells images = {},
                        const std::vector<Vec3<T>>* images_at_build = nullptr) {
    sort_cells(sort_, grid_, position_at_build_);
    for (std::size_t k = 0; k < sort_.order.size(); ++k)
      if (sort_.order[k] != static_cast<std::int32_t>(k))
        throw InputError("saved state is inconsistent: its particles are not in cell order of their last neighbour build");
    near_.invalidate();
    images_ = images;
    build_from(p, images_at_build ? *images_at_build : position_at_build_, split);
    if (neighbour_travel_m_ < 0) {
      // A file without the travel bound: a gap closes by at most the
      // displacements since the build, so the largest one is a bound.
      double moved2 = 0;
      for (std::size_t i = 0; i < position_at_build_.size(); ++i)
        moved2 = std::max(moved2, norm2(cast<double>(p.position[i]) - cast<double>(position_at_build_[i])));
      neighbour_travel_m_ = std::sqrt(moved2);
    }
    walls.remark_as_at_build(p, position_at_build_, skin_, shell_, owned_of(p));
  }

  // A step's largest travel (m) added to both bounds; which list is due.
  enum class Due { nothing, near, neighbour };
  Due travel(double step_travel_m, bool walls_moved, double wall_travel_m) {
    near_travel_m_ += step_travel_m;
    neighbour_travel_m_ += step_travel_m;
    // A particle-particle gap closes by twice a particle's travel, a
    // particle-wall gap by a particle's plus a wall's.
    const double limit = kTravelLimit * double(shell_);
    if (neighbour_travel_m_ >= kTravelLimit * double(skin_) || walls_moved) return Due::neighbour;
    if (near_travel_m_ >= limit || near_travel_m_ + wall_travel_m >= 2 * limit) return Due::near;
    return Due::nothing;
  }

  // The state an exact restart needs (the history in its slots: stashed
  // before a save).
  template <class V>
  void visit_state(V& v, int history_slots) {
    history_.slots = history_slots;
    v.array("history/count", history_.count, 1);
    v.array("history/partner", history_.partner, history_.slots);
    v.array("history/tangential", history_.tangential, history_.slots);
    v.array("neighbour/position_at_build", position_at_build_, 1);
    // Absent in files of earlier versions (which tested the displacement):
    // then bounded on resume by the largest displacement since the build.
    if (!v.optional_scalar("neighbour/travel_m", neighbour_travel_m_)) neighbour_travel_m_ = -1;
  }

  const NeighborList& neighbor_list() const { return nlist_; }
  const NearList<T>& near_list() const { return near_; }
  PairBuffers<T>& buffers() { return buffers_; }
  const PairBuffers<T>& buffers() const { return buffers_; }
  const CellGrid<T>& cell_grid() const { return grid_; }
  // The last sort's order (new slot k holds old slot order[k]): for
  // per-particle arrays kept outside the store and the walls.
  const std::vector<std::int32_t>& sort_order() const { return sort_.order; }
  const ContactHistory<T>& history() const { return history_; }
  T skin() const { return skin_; }
  T shell() const { return shell_; }
  // Bound on any particle's displacement since the neighbour build, m.
  double neighbour_travel_m() const { return neighbour_travel_m_; }

 private:
  template <class X>
  void permute(std::vector<X>& v) {
    if constexpr (std::is_same_v<X, Vec3<T>>) permute_gather(v, sort_.order, scratch_vec_);
    else if constexpr (std::is_same_v<X, T>) permute_gather(v, sort_.order, scratch_real_);
    else if constexpr (std::is_same_v<X, std::int32_t>) permute_gather(v, sort_.order, scratch_i32_);
    else if constexpr (std::is_same_v<X, Quat<T>>) permute_gather(v, sort_.order, scratch_quat_);
    else static_assert(sizeof(X) == 0, "no scratch buffer for this field type");
  }

  // The neighbour list for `position` (sorted), the per-pair buffers for its
  // entries (history restored from the slots) and the near list.
  // Oriented shapes (rods): candidates by their bounding spheres (radius
  // r + a), near entries by the exact distance of the capsules.
  void build_from(const ParticleStore<T>& p, const std::vector<Vec3<T>>& position, const BlockSplit* split) {
    if (p.oriented()) {
      bounding_radius_.resize(p.size());
      for (std::size_t i = 0; i < p.size(); ++i) bounding_radius_[i] = p.radius[i] + p.half_length[i];
    }
    build_neighbor_list(nlist_, grid_, sort_, position, p.oriented() ? bounding_radius_ : p.radius, p.id, skin_, images_);
    buffers_.fit(nlist_);
    if constexpr (HasHistory) restore_history(nlist_, p.id, history_, buffers_);
    else std::fill(buffers_.touching.begin(), buffers_.touching.end(), std::uint8_t(0));
    build_near(p, split);
  }
  void build_near(const ParticleStore<T>& p, const BlockSplit* split) {
    near_.first_image = images_.cells ? images_.owned : std::numeric_limits<std::int32_t>::max();
    if (p.oriented()) {
      const Vec3<T>* __restrict x = p.position.data();
      const Quat<T>* __restrict q = p.orientation.data();
      const T* __restrict r = p.radius.data(), * __restrict a = p.half_length.data();
      const T shell = shell_;
      const auto near = [=](std::int32_t i, std::int32_t j) {
        return capsules_within(x[i], body_axis(q[i]), a[i], r[i], x[j], body_axis(q[j]), a[j], r[j], shell);
      };
      build_near_list_marked(near_, nlist_, p, buffers_, split,
                             [&](int t, std::int64_t i0, std::int64_t i1) { near_.mark_rows_by(nlist_, near, buffers_, t, i0, i1); });
    } else {
      build_near_list(near_, nlist_, p, shell_, buffers_, split);
    }
    near_travel_m_ = 0;
  }

  std::int64_t owned_of(const ParticleStore<T>& p) const { return images_.cells ? images_.owned : static_cast<std::int64_t>(p.size()); }

  ImageCells images_;              // of the last build
  T skin_ = 0, shell_ = 0;         // m
  double near_travel_m_ = 0;       // bound on any particle's displacement since the near build
  double neighbour_travel_m_ = 0;  // the same since the neighbour build
  CellGrid<T> grid_;
  CellSort sort_;
  NeighborList nlist_;
  NearList<T> near_;
  ContactHistory<T> history_;
  PairBuffers<T> buffers_;
  std::vector<Vec3<T>> position_at_build_;
  std::vector<T> bounding_radius_;  // oriented shapes: r + a, in sorted order
  std::vector<Vec3<T>> scratch_vec_;
  std::vector<T> scratch_real_;
  std::vector<std::int32_t> scratch_i32_;
  std::vector<Quat<T>> scratch_quat_;
  // One scratch per array size: a shared one would be reallocated (and its
  // pages faulted in) at every switch between sizes (measured: 10 ms per
  // rebuild instead of 3).
  std::vector<std::int32_t> scratch_partner_;
  std::vector<Vec3<T>> scratch_tangential_;
};

}  // namespace mixstress
