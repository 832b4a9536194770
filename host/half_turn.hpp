#pragma once
// A periodic half vessel: a scene that is the same after half a turn about
// the z axis (a two-blade impeller in a round vessel) is simulated in one
// half, {x : x . d >= 0} for a unit direction d in the xy plane, and the
// other half is the first one turned by 180 degrees. Each particle within
// `band_m` of the seam has an image, the particle turned half a turn
// ((x, y, z) -> (-x, -y, z), exact in floating point, for the position,
// the velocity and the angular velocity), appended after the particles for
// the lists and the force pass only (host/simulation.hpp), so everything
// else sees the particles alone. A particle owns its pairs with images
// (kernels/neighbor_list.hpp): both particles of a pair across the seam
// compute it, each its own force. An image carries its particle's id, so
// the contact history of a pair is kept when a partner crosses the seam.
// At each neighbour build a particle that has crossed (x . d < 0) is turned
// into the half, with its springs (pair and wall, the wall's on the image
// piece). The images move with their particles, so the lists' travel
// bounds hold for them too.
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "../kernels/cell_list.hpp"
#include "../kernels/particle_store.hpp"
#include "errors.hpp"
#include "openmp/cell_sort.hpp"

namespace mixstress {

template <class T>
MIXSTRESS_INLINE Vec3<T> half_turn(Vec3<T> v) {
  return {-v.x, -v.y, v.z};
}

// What a scene asks for.
struct HalfTurnPeriodic {
  double direction_rad = M_PI / 2;  // d = (cos, sin): the half simulated is x . d >= 0
  std::vector<int> piece_image;     // per wall piece: the piece it is turned into (itself if symmetric)
};

template <class T>
class HalfTurnImages {
 public:
  void configure(const HalfTurnPeriodic& h, std::size_t pieces) {
    if (h.piece_image.size() != pieces)
      throw InputError(fmt::format("half-turn periodic vessel: {} piece images for {} wall pieces", h.piece_image.size(), pieces));
    for (std::size_t k = 0; k < pieces; ++k)
      if (h.piece_image[k] < 0 || std::size_t(h.piece_image[k]) >= pieces || std::size_t(h.piece_image[h.piece_image[k]]) != k)
        throw InputError(fmt::format("half-turn periodic vessel: the image of wall piece {} ({}) is not a piece whose image is {}", k,
                                     h.piece_image[k], k));
    cos_ = T(std::cos(h.direction_rad));
    sin_ = T(std::sin(h.direction_rad));
    piece_image_ = h.piece_image;
  }
  const std::vector<int>& piece_image() const { return piece_image_; }

  // Signed distance from the seam's plane, m (>= 0 in the half).
  T side(Vec3<T> x) const { return x.x * cos_ + x.y * sin_; }

  // Per particle: 1 if it has left the half (side < 0).
  std::vector<std::uint8_t> crossing(const ParticleStore<T>& p) const {
    std::vector<std::uint8_t> out(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) out[i] = side(p.position[i]) < T(0);
    return out;
  }
  // Particle i turned back into the half: its motion and the loads of the
  // last evaluation (which the next opening kick reads if the turn comes
  // between an evaluation and a step); the caller turns its springs.
  static void turn(ParticleStore<T>& p, std::size_t i) {
    for (auto* v : {&p.position, &p.velocity, &p.angular_velocity, &p.force, &p.torque}) (*v)[i] = half_turn((*v)[i]);
  }

  // Which particles have images: those within `band_m` of the seam in
  // `position` (the sorted positions of the build), the images in cell
  // order of their own positions. Refuses a particle so close to the axis
  // that it would be within reach of its own image or of both a partner
  // and its image (`reach_m`: the largest pair reach, 2 r_max + skin).
  void choose(const std::vector<Vec3<T>>& position, const CellGrid<T>& grid, T band_m, T reach_m, const std::vector<std::int32_t>& id) {
    std::vector<std::int32_t> chosen;
    std::vector<Vec3<T>> at;
    for (std::size_t i = 0; i < position.size(); ++i) {
      const Vec3<T> x = position[i];
      if (side(x) >= band_m) continue;
      const T axis_m = std::sqrt(x.x * x.x + x.y * x.y);
      if (!(axis_m > reach_m))
        throw RunError(
            fmt::format("half-turn periodic vessel: particle {} is {:.4g} mm from the axis, within the largest pair reach "
                        "({:.4g} mm) of its own image; a half vessel needs a hub or shaft that keeps particles farther out",
                        id[i], double(axis_m) * 1e3, double(reach_m) * 1e3));
      chosen.push_back(std::int32_t(i));
      at.push_back(half_turn(x));
    }
    sort_cells(cells_, grid, at);
    source_.resize(chosen.size());
    for (std::size_t k = 0; k < chosen.size(); ++k) source_[k] = chosen[cells_.order[k]];
  }
  std::size_t count() const { return source_.size(); }
  const std::vector<std::int32_t>& source() const { return source_; }
  // The images' cells (slot k of the images in cell order), for the lists.
  const CellSort& cells() const { return cells_; }

  // Appends the images after the particles' first `owned` slots (every
  // field copied from the particle, the motion turned), or refreshes their
  // motion if they are there.
  void append(ParticleStore<T>& p, std::size_t owned) const {
    if (p.size() != owned + source_.size()) {
      p.for_each_field([&](auto& field) {
        field.resize(owned);
        field.reserve(owned + source_.size());  // no reallocation while an element is pushed
        for (std::int32_t s : source_) field.push_back(field[s]);
      });
    }
    for (std::size_t k = 0; k < source_.size(); ++k) {
      const std::int32_t s = source_[k];
      p.position[owned + k] = half_turn(p.position[s]);
      p.velocity[owned + k] = half_turn(p.velocity[s]);
      p.angular_velocity[owned + k] = half_turn(p.angular_velocity[s]);
    }
  }
  // The images' positions at the build for `position_at_build` (a resumed
  // run's lists).
  std::vector<Vec3<T>> positions_of(const std::vector<Vec3<T>>& position_at_build) const {
    std::vector<Vec3<T>> out = position_at_build;
    for (std::int32_t s : source_) out.push_back(half_turn(position_at_build[s]));
    return out;
  }
  static void drop(ParticleStore<T>& p, std::size_t owned) {
    p.for_each_field([&](auto& field) { field.resize(owned); });
  }

 private:
  T cos_ = 0, sin_ = 1;
  std::vector<int> piece_image_;
  std::vector<std::int32_t> source_;  // image k -> the particle's slot
  CellSort cells_;
};

}  // namespace mixstress
