#pragma once
// The walls of a scene: the analytic pieces, the rigid bodies that turn some
// of them about the z axis, and the per-particle wall state (which pieces are
// near each particle, which it touched in the last step, and the tangential
// spring of each such contact). The wall kernels (kernels/wall_forces.hpp)
// receive it as one `WallPass` view per force evaluation.
#include <fmt/format.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <variant>
#include <vector>

#include "../kernels/particle_store.hpp"
#include "../kernels/wall_forces.hpp"
#include "../kernels/wall_geometry.hpp"
#include "errors.hpp"
#include "openmp/permute.hpp"
#include "openmp/wall_marks.hpp"

namespace mixstress {

template <class T>
using WallGeometry = std::variant<PlaneWall<T>, CylinderInsideWall<T>, DiscPrism<T>, RectanglePrism<T>, ArcBandPrism<T>>;

template <class T>
struct WallPiece {
  std::string name;
  WallGeometry<T> geometry;
  int material = 0;
  int body = -1;     // index of the rotating body it belongs to, -1 = fixed
  WallLoad<T> load;  // of the last force evaluation
};

// A rigid body turning about the z axis at a prescribed rate.
struct RotatingBody {
  std::string name;
  double angle_rad = 0;
  double omega_rad_s = 0;
  double angle_at_build_rad = 0;       // at the last neighbour build (wall candidates)
  double angle_at_near_build_rad = 0;  // at the last near-list build (close wall pieces)
  double reach_m = 0;                  // farthest point of its pieces from the axis
};

template <class T>
class WallSet {
 public:
  std::vector<WallPiece<T>> pieces;
  std::vector<RotatingBody> bodies;

  // A piece of material `material` (of the scene's `materials`), turned by
  // `body` (-1: fixed).
  void add(std::string name, WallGeometry<T> geometry, int material, int materials, int body) {
    if (material < 0 || material >= materials)
      throw InputError(fmt::format("wall '{}': unknown material {} (the scene has materials 0..{})", name, material, materials - 1));
    if (pieces.size() >= std::size_t(kMaxWallPieces))
      throw InputError(
          fmt::format("wall '{}': the scene has {} wall pieces already; at most {} are supported", name, pieces.size(), kMaxWallPieces));
    if (body < -1 || body >= static_cast<int>(bodies.size()))
      throw InputError(fmt::format("wall '{}': unknown body {} (the scene has bodies 0..{})", name, body, int(bodies.size()) - 1));
    WallPiece<T> w;
    w.name = std::move(name);
    w.geometry = geometry;
    w.material = material;
    w.body = body;
    pieces.push_back(std::move(w));
  }

  // A body turning about z at omega from `angle_rad`; returns its index.
  int add_body(std::string name, double omega_rad_s, double angle_rad) {
    bodies.push_back({std::move(name), angle_rad, omega_rad_s});
    return static_cast<int>(bodies.size()) - 1;
  }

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

  // Sorts the pieces into the per-type arrays the wall kernel loops over,
  // finds how far each rotating body reaches from the axis, and sizes the
  // per-particle state for n particles.
  void configure(std::size_t n, bool particle_history = true) {
    for (auto& b : bodies) {
      b.reach_m = 0;
      for (const auto& w : pieces)
        if (w.body == static_cast<int>(&b - bodies.data()))
          std::visit([&](const auto& geo) { b.reach_m = std::max(b.reach_m, double(reach_of(geo))); }, w.geometry);
    }
    std::apply([](auto&... g) { (g.clear(), ...); }, groups_);
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      std::visit(
          [&](const auto& geo) {
            using G = std::decay_t<decltype(geo)>;
            std::get<std::vector<PlacedWall<T, G>>>(groups_).push_back({geo, static_cast<int>(k), pieces[k].material});
          },
          pieces[k].geometry);
    }
    // The spheres' wall history per (particle, piece); an engine that keeps
    // its own (the rods', per point) passes false and none is allocated.
    const std::size_t rows = particle_history ? n : 0;
    history_.resize(rows * pieces.size(), Vec3<T>{0, 0, 0});
    touching_.resize(rows, 0);
    scratch_history_.resize(history_.size());
  }

  // Turns the bodies through one step; true if one has turned its reach
  // past half the skin since the neighbour build (its wall candidates are
  // then stale).
  bool turn(double dt_s, double skin_m) {
    bool moved = false;
    for (auto& b : bodies) {
      b.angle_rad += b.omega_rad_s * dt_s;
      moved = moved || std::abs(b.angle_rad - b.angle_at_build_rad) * b.reach_m > 0.5 * skin_m;
    }
    return moved;
  }
  // How far any wall point has moved since the near build, m.
  double travel_since_near_build_m() const {
    double travel_m = 0;
    for (const auto& b : bodies) travel_m = std::max(travel_m, std::abs(b.angle_rad - b.angle_at_near_build_rad) * b.reach_m);
    return travel_m;
  }

  // Wall pieces within reach (skin) of each particle, for the walls'
  // positions now.
  // `owned`: of the first particles only (-1: all; the rest are images).
  void mark_near(const ParticleStore<T>& p, T skin_m, std::int64_t owned = -1) {
    RigidMotionZ<T> motion[kMaxWallPieces];
    motions(motion);
    mark_near_walls(p, groups_, motion, skin_m, near_, nullptr, owned);
    for (auto& b : bodies) b.angle_at_build_rad = b.angle_rad;
  }
  // Of those, the pieces within the near shell now: the wall pass tests only
  // these (valid while a particle's and a wall's travel stay below the shell).
  void mark_close(const ParticleStore<T>& p, T shell_m, std::int64_t owned = -1) {
    RigidMotionZ<T> motion[kMaxWallPieces];
    motions(motion);
    mark_near_walls(p, groups_, motion, shell_m, close_, near_.data(), owned);
    for (auto& b : bodies) b.angle_at_near_build_rad = b.angle_rad;
  }
  const std::vector<std::uint32_t>& close() const { return close_; }

  // Moves the per-particle rows into the order of a sort (the rows of
  // particles that touch no piece hold nothing that is read).
  void permute(const std::vector<std::int32_t>& order) {
    if (pieces.empty() || touching_.empty()) return;
    const std::size_t n_pieces = pieces.size();
    permute_gather_rows(history_, n_pieces, order, scratch_history_,
                        [&](std::int32_t i) { return touching_[i] != 0 ? n_pieces : std::size_t(0); });
    permute_gather(touching_, order, scratch_touching_);
  }

  // Particle i carried half a turn about z (a periodic half vessel,
  // host/half_turn.hpp): its wall springs turned with it, and each moved
  // to the piece that is its old piece's image (`image_of[k]`).
  void turn_rows_half(std::int64_t i, const std::vector<int>& image_of) {
    if (touching_.empty() || touching_[i] == 0) return;
    const std::size_t n_pieces = pieces.size();
    Vec3<T>* row = history_.data() + std::size_t(i) * n_pieces;
    Vec3<T> turned[kMaxWallPieces];
    std::uint32_t bits = 0;
    for (std::size_t k = 0; k < n_pieces; ++k) turned[k] = Vec3<T>{0, 0, 0};
    for (std::size_t k = 0; k < n_pieces; ++k) {
      if (!((touching_[i] >> k) & 1u)) continue;
      const int m = image_of[k];
      turned[m] = Vec3<T>{-row[k].x, -row[k].y, row[k].z};
      bits |= std::uint32_t(1) << m;
    }
    for (std::size_t k = 0; k < n_pieces; ++k) row[k] = turned[k];
    touching_[i] = bits;
  }

  // The kernels' view of the walls for one force evaluation (`motion`:
  // kMaxWallPieces entries, filled here).
  WallPass<T> pass(RigidMotionZ<T>* motion) {
    motions(motion);
    lanes_.resize(std::size_t(omp_get_max_threads()));
    return WallPass<T>{&groups_, static_cast<int>(pieces.size()), motion, history_.data(), touching_.data(), close_.data(), lanes_.data()};
  }
  std::vector<WallLoad<T>>& block_loads() { return block_loads_; }

  // Total load of the pieces of a body (-1: the fixed ones).
  WallLoad<T> body_load(int body) const {
    WallLoad<T> l;
    for (const auto& w : pieces)
      if (w.body == body) l += w.load;
    return l;
  }
  std::int64_t contacts() const {
    std::int64_t c = 0;
    for (const auto& w : pieces) c += w.load.contacts;
    return c;
  }

  // The per-particle state an exact restart needs.
  template <class V>
  void visit_state(V& v) {
    v.array("walls/tangential", history_, pieces.size());
    v.array("walls/touching", touching_, 1);
    visit_bodies(v);
    visit_loads(v);
  }
  // The loads of the last force evaluation (diagnostics: a function of the
  // saved state, kept so a resumed run reports them before its first step;
  // absent in older files, then zero).
  template <class V>
  void visit_loads(V& v) {
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      WallLoad<T>& l = pieces[k].load;
      const std::string at = fmt::format("diagnostics/walls/{}/", k);
      T* parts[] = {&l.force.x, &l.force.y, &l.force.z, &l.torque.x, &l.torque.y, &l.torque.z, &l.largest_overlap_m};
      const char* names[] = {"force_x_N", "force_y_N", "force_z_N", "torque_x_N_m", "torque_y_N_m", "torque_z_N_m", "largest_overlap_m"};
      for (int c = 0; c < 7; ++c)
        if (!v.optional_scalar(at + names[c], *parts[c])) *parts[c] = T(0);
      if (!v.optional_scalar(at + "contacts", l.contacts)) l.contacts = 0;
    }
  }
  // The bodies' part of it (a rod scene keeps its own per-particle rows).
  template <class V>
  void visit_bodies(V& v) {
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      v.scalar(fmt::format("bodies/{}/angle_rad", b), bodies[b].angle_rad);
      v.scalar(fmt::format("bodies/{}/omega_rad_s", b), bodies[b].omega_rad_s);
      v.scalar(fmt::format("bodies/{}/angle_at_build_rad", b), bodies[b].angle_at_build_rad);
    }
  }

  // The wall candidates as they were at the last neighbour build (positions
  // and angles of then), then the close pieces for now: what a resumed run
  // needs to continue exactly.
  void remark_as_at_build(ParticleStore<T>& p, const std::vector<Vec3<T>>& position_at_build, T skin_m, T shell_m,
                          std::int64_t owned = -1) {
    std::vector<Vec3<T>> now = p.position;
    std::vector<double> angles;
    for (auto& b : bodies) {
      angles.push_back(b.angle_rad);
      b.angle_rad = b.angle_at_build_rad;
    }
    std::copy(position_at_build.begin(), position_at_build.end(), p.position.begin());
    mark_near(p, skin_m, owned);
    p.position = now;
    for (std::size_t k = 0; k < bodies.size(); ++k) bodies[k].angle_rad = angles[k];
    mark_close(p, shell_m, owned);
  }

 private:
  template <class G>
  static T reach_of(const G& geo) {
    if constexpr (requires { geo.bound_radius; }) return geo.bound_radius;
    else return T(0);
  }
  void motions(RigidMotionZ<T>* motion) const {
    for (std::size_t k = 0; k < pieces.size(); ++k) motion[k] = motion_of(pieces[k]);
  }

  WallGroups<T> groups_;
  std::vector<Vec3<T>> history_;           // n x pieces, m
  std::vector<std::uint32_t> touching_;    // n, bit k: touching piece k
  std::vector<std::uint32_t> near_;        // n, bit k: piece k within reach since the last build
  std::vector<std::uint32_t> close_;       // n, bit k: piece k within the near shell since the near build
  std::vector<WallLaneStorage<T>> lanes_;  // per thread
  std::vector<WallLoad<T>> block_loads_;
  std::vector<Vec3<T>> scratch_history_;
  std::vector<std::uint32_t> scratch_touching_;
};

}  // namespace mixstress
