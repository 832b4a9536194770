// The periodic half vessel (host/half_turn.hpp): a stirred bed that is the
// same after half a turn about z, run whole and as its half, stays the
// same run (every particle of the half where the whole's particle or its
// image is, the impeller's torque twice the half's) while particles cross
// the seam; the half gives the same bits on 1 and 2 threads and when
// resumed from a file; a particle within reach of its own image is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "host/bed_config_file.hpp"
#include "host/bed_run.hpp"
#include "host/run_file.hpp"
#include "host/run_file_reader.hpp"
#include "host/state_file.hpp"
#include "mixer_fixture.hpp"
#include "scratch_dir.hpp"
#include "small_bed.hpp"

namespace mixstress::testing {
namespace {

using Sim = Simulation<double, BedModel>;
constexpr double kRpm = 300, kDt = 7.5e-7;
// The half simulated: the side this direction points into, its seam 5 deg
// ahead of blade 1 (at 0 deg at the start), which pushes particles across.
const double kDirection = -85 * M_PI / 180;
const Vec3<double> kInto{std::cos(kDirection), std::sin(kDirection), 0};

// The scene without particles; `half`: as a half vessel (the half that
// `direction_rad` points into).
Sim empty_mixer(bool half, double direction_rad = kDirection) {
  const MixerScene m = small_mixer_scene(kRpm, kDt);
  Sim s(3);
  build_mixer_scene(s, m);
  if (half) s.set_half_turn_periodic(mixer_half_turn(m.geometry, direction_rad));
  return s;
}

struct Seed {
  Vec3<double> x, v, w;
  double r;
};

// The fixture's lattice particles in the half, clear of the seam (by r +
// 0.2 mm, so none overlaps its image), each given a swirl about the axis
// (40 rad/s) and random motion, so that many cross the seam in the run.
std::vector<Seed> seeds() {
  auto lattice = small_mixer(2400, kRpm, kDt);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Seed> out;
  const auto& p = lattice.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3<double> x = p.position[i];
    const double r = p.radius[i];
    if (dot(x, kInto) <= r + 2e-4) continue;
    const Vec3<double> swirl{-40 * x.y, 40 * x.x, 0};
    out.push_back({x, swirl + Vec3<double>{0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng)}, {50 * u(rng), 50 * u(rng), 50 * u(rng)}, r});
  }
  return out;
}

void add(Sim& s, const Seed& k) { s.add_sphere(k.x, k.v, k.w, k.r, MixerScene{}.contacts.density_kg_m3, kParticle); }

// Particle k of the half (id k) is where the whole's particle 2k or its
// image 2k + 1 is: the largest distance, m (by ids).
double largest_distance(const Sim& half, const Sim& whole) {
  std::vector<Vec3<double>> hx(half.particles.size()), wx(whole.particles.size());
  for (std::size_t i = 0; i < half.particles.size(); ++i) hx[half.particles.id[i]] = half.particles.position[i];
  for (std::size_t i = 0; i < whole.particles.size(); ++i) wx[whole.particles.id[i]] = whole.particles.position[i];
  double d = 0;
  for (std::size_t k = 0; k < hx.size(); ++k) d = std::max(d, std::sqrt(std::min(norm2(hx[k] - wx[2 * k]), norm2(hx[k] - wx[2 * k + 1]))));
  return d;
}

TEST(HalfTurn, HalfVesselRunsAsTheWholeOne) {
  omp_set_num_threads(2);
  const std::vector<Seed> all = seeds();
  Sim whole = empty_mixer(false), half = empty_mixer(true);
  for (const Seed& k : all) {
    add(whole, k);
    add(whole, {half_turn(k.x), half_turn(k.v), half_turn(k.w), k.r});
    add(half, k);
  }
  ASSERT_GT(all.size(), 600u);
  double largest = 0, torque_error = 0, torque_scale = 0;
  for (int block = 0; block < 80; ++block) {
    whole.run(100);
    half.run(100);
    const double d = largest_distance(half, whole);
    const double tw = whole.body_load(0).torque.z, th = half.body_load(0).torque.z;
    largest = std::max(largest, d);
    torque_error = std::max(torque_error, std::abs(tw - 2 * th));
    torque_scale = std::max(torque_scale, std::abs(tw));
  }
  std::printf(
      "%zu particles in the half, %zu images, %lld seam crossings, %lld neighbour builds; largest distance %.3g m, "
      "torque |T_whole - 2 T_half| %.3g of %.3g N m\n",
      half.particles.size(), half.image_count(), (long long)half.seam_crossings(), (long long)half.neighbor_list().builds, largest,
      torque_error, torque_scale);
  EXPECT_GT(half.seam_crossings(), 50);
  EXPECT_GT(half.image_count(), 50u);
  EXPECT_GT(torque_scale, 1e-4);
  EXPECT_LT(largest, 1e-9);  // a lost seam contact or spring moves particles by micrometres
  EXPECT_LT(torque_error, 1e-6 * torque_scale);
  EXPECT_LT(std::abs(whole.kinetic_energy() - 2 * half.kinetic_energy()), 1e-9 * whole.kinetic_energy());
}

// Runs across the seam x = 0 of the half x >= 0 (the blades far from it),
// whole and half, with the lists rebuilt by hand at step `rebuild_at`,
// after a particle has crossed while it touches: it is then turned to the
// other end of the seam, its springs with it. How far the half's particles
// are from the whole's (largest over the run; and the velocity plus r
// times the angular velocity at the end).
struct SeamRun {
  double distance_m = 0, motion_m_s = 0;
  std::int64_t crossings = 0;
  // Steps at which the whole's touching pairs differ from the half's
  // counted for the whole vessel; the half's seam contacts summed over steps.
  std::int64_t contact_mismatches = 0, seam_contacts = 0;
};

SeamRun run_across_seam(const std::vector<Seed>& seeds, int steps, int rebuild_at, bool gravity) {
  omp_set_num_threads(1);
  Sim whole = empty_mixer(false), half = empty_mixer(true, 0);
  if (!gravity) whole.edit_settings().gravity_m_s2 = half.edit_settings().gravity_m_s2 = {0, 0, 0};
  for (const Seed& k : seeds) {
    add(whole, k);
    add(whole, {half_turn(k.x), half_turn(k.v), half_turn(k.w), k.r});
    add(half, k);
  }
  SeamRun c;
  for (int s = 0; s < steps; ++s) {
    whole.step();
    half.step();
    if (s == rebuild_at) {
      half.rebuild();
      whole.rebuild();
    }
    c.distance_m = std::max(c.distance_m, largest_distance(half, whole));
    c.contact_mismatches += whole.pair_contacts != half.vessel_pair_contacts();
    c.seam_contacts += half.image_pair_contacts;
  }
  const auto& h = half.particles;
  const auto& w = whole.particles;
  for (std::size_t i = 0; i < h.size(); ++i) {
    double d = 1e300;
    for (std::size_t k = 0; k < w.size(); ++k)
      if (w.id[k] / 2 == h.id[i])
        d = std::min(d, std::sqrt(norm2(h.velocity[i] - w.velocity[k])) +
                            std::sqrt(norm2(h.angular_velocity[i] - w.angular_velocity[k])) * h.radius[i]);
    c.motion_m_s = std::max(c.motion_m_s, d);
  }
  c.crossings = half.seam_crossings();
  return c;
}

void expect_same_run(const SeamRun& c, const char* what) {
  std::printf("%s: %lld seam crossings; largest distance %.3g m, motion difference %.3g m/s; %lld seam contacts summed over the steps\n",
              what, (long long)c.crossings, c.distance_m, c.motion_m_s, (long long)c.seam_contacts);
  EXPECT_EQ(c.contact_mismatches, 0) << what;
  EXPECT_EQ(c.crossings, 1) << what;
  EXPECT_LT(c.distance_m, 1e-13) << what;
  EXPECT_LT(c.motion_m_s, 1e-10) << what;
}

constexpr double kR = 0.0015, kY = 0.025;

// Two spheres in flight colliding across the seam, spun the same way about
// z (their surfaces slide past each other): the pair's spring (the crossing one's pair with its partner
// becomes two pairs with images, one computed by each).
TEST(HalfTurn, PairSpringCrossesTheSeam) {
  const std::vector<Seed> pair = {{{4e-7, kY, kR - 1e-6}, {-0.05, 0, 0}, {0, 0, 300}, kR},
                                  {{2 * kR + 2e-7, kY, kR - 1e-6}, {-0.25, 0, 0}, {0, 0, -300}, kR}};
  const SeamRun c = run_across_seam(pair, 200, 20, true);
  expect_same_run(c, "colliding pair");
  EXPECT_GT(c.seam_contacts, 20);  // (each of the pair counts it, with the other's image)
}

// A sphere set sliding slowly on the base just inside the seam: its spring
// with the base soon holds it (below the friction limit), as it crosses;
// the wall spring turns with it.
TEST(HalfTurn, WallSpringCrossesTheSeam) {
  const std::vector<Seed> one = {{{1e-9, kY, kR}, {-1e-4, 0, 0}, {0, 0, 0}, kR}};
  expect_same_run(run_across_seam(one, 400, 30, true), "sliding sphere");
}

// The lattice bed's half after 6000 steps: on 1 and 2 threads, and saved
// at step 4500 and resumed, the same bits.
TEST(HalfTurn, SameBitsOnAnyThreadsAndResumed) {
  const std::vector<Seed> all = seeds();
  const auto run = [&](int threads, int steps) {
    omp_set_num_threads(threads);
    Sim half = empty_mixer(true);
    for (const Seed& k : all) add(half, k);
    half.run(steps);
    return half;
  };
  const Sim one = run(1, 6000), two = run(2, 6000);
  Sim first = run(2, 4500);
  const std::string path = (scratch_dir("half_turn") / "half.h5").string();
  save_state(first, path, "half-turn-test");
  Sim resumed = empty_mixer(true);
  load_state(resumed, path, "half-turn-test");
  resumed.run(1500);
  std::printf("%lld seam crossings, %zu images\n", (long long)one.seam_crossings(), one.image_count());
  EXPECT_GT(first.seam_crossings(), 5);  // before the save, and after it
  EXPECT_GT(one.seam_crossings(), first.seam_crossings() + 5);
  for (const Sim* s : {&two, static_cast<const Sim*>(&resumed)}) {
    EXPECT_TRUE(same_bits(s->particles.position, one.particles.position));
    EXPECT_TRUE(same_bits(s->particles.velocity, one.particles.velocity));
    EXPECT_TRUE(same_bits(s->particles.angular_velocity, one.particles.angular_velocity));
    EXPECT_TRUE(same_bits(s->particles.id, one.particles.id));
    EXPECT_EQ(s->body_load(0).torque.z, one.body_load(0).torque.z);
  }
}

// A half vessel without a hub or shaft: a particle near the axis would be
// within reach of its own image; refused, naming it and the distances.
TEST(HalfTurn, ParticleNearTheAxisIsRefused) {
  MixerScene m = small_mixer_scene(kRpm, kDt);
  Sim s(3);
  set_hare_contacts(s, m.contacts);
  s.edit_settings() = m.settings;
  s.set_domain(m.domain_lo_m, m.domain_hi_m);
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, kVessel);
  s.set_half_turn_periodic({M_PI / 2, {0}});
  s.add_sphere({0.003, 0.001, 0.01}, {0, 0, 0}, {0, 0, 0}, 0.0015, m.contacts.density_kg_m3, kParticle);
  const std::string message = message_of<RunError>([&] { s.prepare(); });
  EXPECT_NE(message.find("particle 0 is 3.162 mm from the axis"), std::string::npos) << message;
  EXPECT_NE(message.find("own image"), std::string::npos) << message;
}

// The agitated bed as a half vessel (run.vessel = "half"): half the
// particles, filled and kept in the half centred on the sectors, the same
// bed height and mass (reported for the whole vessel), its own settled bed,
// and the choice in the run file.
TEST(HalfTurn, AgitatedBedAsAHalf) {
  omp_set_num_threads(2);
  const auto dir = scratch_dir("half_bed");
  BedConfig whole = small_bed_config(dir);
  whole.max_spinup_revolutions = 0.03;
  whole.revolutions = 0.02;
  whole.output = (dir / "whole.h5").string();
  BedConfig half = whole;
  half.vessel = "half";
  half.output = (dir / "half.h5").string();
  const BedResult w = run_agitated_bed(whole, BedRunControl<>{});
  const BedResult h = run_agitated_bed(half, BedRunControl<>{});
  std::printf("whole: %zu particles, %.4g kg, bed %.2f mm, torque %.4g N m; half: %zu particles, %.4g kg, bed %.2f mm, torque %.4g N m\n",
              w.particles, w.bed_mass_kg, w.settled.height_m * 1e3, w.mean_torque_measured_Nm, h.particles, h.bed_mass_kg,
              h.settled.height_m * 1e3, h.mean_torque_measured_Nm);
  EXPECT_NE(settled_bed_key(half), settled_bed_key(whole));
  EXPECT_NE(h.settled.file, w.settled.file);
  EXPECT_NEAR(double(h.particles), 0.5 * double(w.particles), 0.03 * double(w.particles));
  EXPECT_NEAR(h.bed_mass_kg, w.bed_mass_kg, 0.02 * w.bed_mass_kg);
  EXPECT_NEAR(h.settled.height_m, w.settled.height_m, 0.25 * whole.sizes.median_diameter_m);
  // (Over the start-up's first 0.05 revolution the torque is its first
  // impacts on two different fills: the same sign, not the same value.)
  EXPECT_LT(h.mean_torque_measured_Nm, 0);
  EXPECT_LT(w.mean_torque_measured_Nm, 0);
  write_run_file(half.output, half, h);
  const RunFileReader f(half.output);
  EXPECT_EQ(f.config().vessel, "half");
  // Every particle of the half's last snapshot is in the half (within the
  // lists' skin: particles are turned back at the neighbour builds).
  const Vec3<double> into{std::cos(half.measurement.centre_deg * M_PI / 180), std::sin(half.measurement.centre_deg * M_PI / 180), 0};
  ASSERT_FALSE(h.snapshots.empty());
  double deepest = 0;
  for (const auto& x : h.snapshots.back().position) deepest = std::min(deepest, dot(x, into));
  EXPECT_GT(deepest, -0.1 * half.sizes.median_diameter_m);
}

// The scene key and its refusals: by name, with the two values allowed;
// an impeller with an odd number of blades has no half-turn symmetry.
TEST(HalfTurn, SceneKeyAndRefusals) {
  BedConfig c;
  apply_scene_table(toml::parse("[run]\nvessel = \"half\"\n"), "scene.toml", c);
  EXPECT_TRUE(c.half_vessel());
  const std::string bad = message_of<InputError>([&] { apply_scene_table(toml::parse("[run]\nvessel = \"quarter\"\n"), "scene.toml", c); });
  EXPECT_NE(bad.find("scene.toml: run.vessel = \"quarter\" must be \"whole\" or \"half\""), std::string::npos) << bad;
  MixerGeometry g;
  g.blade_count = 3;
  const std::string odd = message_of<InputError>([&] { mixer_half_turn(g, 0); });
  EXPECT_NE(odd.find("even number of blades"), std::string::npos) << odd;
  EXPECT_NE(odd.find("has 3"), std::string::npos) << odd;
}

}  // namespace
}  // namespace mixstress::testing
