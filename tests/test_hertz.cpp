// Hertz-Mindlin (kernels/hertz_slots.hpp) against the closed forms: the
// elastic impact's contact time, deepest overlap and peak force (two
// spheres head-on, a sphere on a plane of another material), the
// restitution the damping gives, the sliding sphere's transition to
// rolling, and the time-step limit from the Hertz contact time.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "host/bed_config_file.hpp"
#include "host/bed_run.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

constexpr double kR = 1.5e-3, kG = 9.81;
const ElasticMaterial kSoft{1e8, 0.3}, kSteel{2e11, 0.3};

HertzMindlin::Params hertz_params(ElasticMaterial a, ElasticMaterial b, double e, double mu = 0, double v_ref = 1) {
  HertzMindlin::Params p;
  p.normal.i = a;
  p.normal.j = b;
  p.normal.reference_impact_velocity_m_s = v_ref;
  p.damping.restitution = e;
  p.tangential.sliding_friction = mu;
  return p;
}

// Closed forms of the undamped Hertz impact at relative speed v0.
struct HertzImpact {
  double delta_max_m, peak_force_N, contact_time_s;
};
HertzImpact hertz_impact(double e_star, double r_star, double m_star, double v0) {
  HertzImpact h;
  h.delta_max_m = std::pow(15 * m_star * v0 * v0 / (16 * e_star * std::sqrt(r_star)), 0.4);
  h.peak_force_N = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(h.delta_max_m, 1.5);
  h.contact_time_s = 2.868 * std::pow(m_star * m_star / (r_star * e_star * e_star * v0), 0.2);
  return h;
}

struct Measured {
  double restitution, contact_time_s, deepest_m, peak_force_N;
};

// Steps until the contact has ended; entry and exit interpolated linearly
// in the overlap (not quantised to dt); the peak force is particle 0's.
template <class Sim, class Overlap, class Speed>
Measured run_impact(Sim& s, Overlap overlap, double v_in, Speed v_out_of) {
  s.prepare();
  double t_start = -1, t_end = -1, prev = overlap(s), prev_t = s.time_s, deepest = 0, peak = 0;
  for (int k = 0; k < 200000 && t_end < 0; ++k) {
    s.step();
    const double o = overlap(s);
    deepest = std::max(deepest, o);
    peak = std::max(peak, std::sqrt(norm2(s.particles.force[0])));
    if (t_start < 0 && prev <= 0 && o > 0) t_start = prev_t + (s.time_s - prev_t) * (-prev) / (o - prev);
    if (t_start >= 0 && prev > 0 && o <= 0) t_end = prev_t + (s.time_s - prev_t) * prev / (prev - o);
    prev = o;
    prev_t = s.time_s;
  }
  return {std::abs(v_out_of(s) / v_in), t_end - t_start, deepest, peak};
}

// Two equal spheres head-on at +-v/2 (dt = 1 % of the Hertz time at v).
Measured two_spheres(double e, double v) {
  auto s = make_sim<double, HertzMindlin>(hertz_params(kSoft, kSoft, e, 0, v), hertz_params(kSoft, kSteel, e, 0, v), {-0.01, -0.01, -0.01},
                                          {0.01, 0.01, 0.01});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.01;
  s.add_sphere({-kR - 1e-5, 0, 0}, {v / 2, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
  s.add_sphere({kR + 1e-5, 0, 0}, {-v / 2, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
  auto x_of = [](const auto& sim, std::int32_t id, bool vel) {
    for (std::size_t i = 0; i < 2; ++i)
      if (sim.particles.id[i] == id) return vel ? sim.particles.velocity[i].x : sim.particles.position[i].x;
    return 0.0;
  };
  return run_impact(
      s, [&](const auto& sim) { return 2 * kR - (x_of(sim, 1, false) - x_of(sim, 0, false)); }, v,
      [&](const auto& sim) { return x_of(sim, 1, true) - x_of(sim, 0, true); });
}

// A sphere of the soft material onto a steel plane at v.
Measured sphere_on_steel(double e, double v) {
  auto s = make_sim<double, HertzMindlin>(hertz_params(kSoft, kSoft, e, 0, v), hertz_params(kSoft, kSteel, e, 0, v), {-0.01, -0.01, -0.001},
                                          {0.01, 0.01, 0.02});
  s.edit_settings().gravity_m_s2 = {0, 0, 0};
  s.edit_settings().dt_fraction_of_contact_time = 0.01;
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  s.add_sphere({0, 0, kR + 1e-5}, {0, 0, -v}, {0, 0, 0}, kR, kDensity, 0);
  return run_impact(
      s, [&](const auto& sim) { return kR - sim.particles.position[0].z; }, v, [](const auto& sim) { return sim.particles.velocity[0].z; });
}

double e_star(ElasticMaterial a, ElasticMaterial b) { return effective_youngs_modulus_Pa(a, b); }

// With dt = t_c / 100, velocity Verlet's error and the sampled peak's
// ((pi dt / t_c)^2 / 8 ~ 1.2e-4 at worst) are of order (dt / t_c)^2 = 1e-4;
// measured: 2e-5 to 4e-5 relative. 5e-4 leaves room and still fails for a
// wrong exponent, modulus or coefficient (2.868 vs 2.94: 2.5 %). The
// undamped rebound keeps its energy to O((dt / t_c)^2) (measured 5e-6).
void expect_impact(const char* what, const Measured& m, const HertzImpact& h) {
  std::printf("%s: t_c = %.6g s (closed form %.6g), deepest overlap %.6g m (%.6g), peak force %.6g N (%.6g), e = %.6f\n", what,
              m.contact_time_s, h.contact_time_s, m.deepest_m, h.delta_max_m, m.peak_force_N, h.peak_force_N, m.restitution);
  EXPECT_NEAR(m.contact_time_s, h.contact_time_s, 5e-4 * h.contact_time_s);
  EXPECT_NEAR(m.deepest_m, h.delta_max_m, 5e-4 * h.delta_max_m);
  EXPECT_NEAR(m.peak_force_N, h.peak_force_N, 5e-4 * h.peak_force_N);
  EXPECT_NEAR(m.restitution, 1.0, 2e-5);  // no damping at e = 1
}

TEST(Hertz, EffectiveModuli) {
  // Steel on glass by hand: E* = 1 / (0.91 / 200e9 + 0.9516 / 63e9),
  // G* = 1 / (2 * 1.7 * 1.3 / 200e9 + 2 * 1.78 * 1.22 / 63e9).
  const ElasticMaterial glass{6.3e10, 0.22};
  EXPECT_NEAR(effective_youngs_modulus_Pa(kSteel, glass), 1 / (0.91 / 200e9 + 0.9516 / 63e9), 1.0);
  EXPECT_NEAR(effective_shear_modulus_Pa(kSteel, glass), 1 / (2 * 1.7 * 1.3 / 200e9 + 2 * 1.78 * 1.22 / 63e9), 1.0);
}

TEST(Hertz, TwoSpheresHeadOnElastic) {
  omp_set_num_threads(1);
  const double v = 1.0, m = sphere_mass(kR);
  expect_impact("two spheres", two_spheres(1.0, v), hertz_impact(e_star(kSoft, kSoft), kR / 2, m / 2, v));
}

TEST(Hertz, SphereOnSteelPlaneElastic) {
  omp_set_num_threads(1);
  const double v = 0.5, m = sphere_mass(kR);
  expect_impact("sphere on steel", sphere_on_steel(1.0, v), hertz_impact(e_star(kSoft, kSteel), kR, m, v));
}

// The damping 2 sqrt(5/6) beta sqrt(S_n m*) gives a restitution that does
// not depend on the impact speed, and equals the input e only
// approximately (the linear oscillator's relation carried over to a
// stiffening spring by the fitted 2 sqrt(5/6)): measured 0.4187 for 0.42
// (-0.3 %) and 0.8999 for 0.9 at dt = t_c / 100; the tolerance 1 % of e.
TEST(Hertz, RestitutionFromDamping) {
  omp_set_num_threads(1);
  for (const double e : {0.42, 0.9}) {
    const Measured slow = two_spheres(e, 0.2), fast = two_spheres(e, 2.0), wall = sphere_on_steel(e, 1.0);
    std::printf("e = %.2f: two spheres at 0.2 m/s %.5f, at 2 m/s %.5f; sphere on steel at 1 m/s %.5f\n", e, slow.restitution,
                fast.restitution, wall.restitution);
    EXPECT_NEAR(slow.restitution, fast.restitution, 2e-3);
    EXPECT_NEAR(wall.restitution, slow.restitution, 2e-3);
    EXPECT_NEAR(slow.restitution, e, 0.01 * e);
  }
}

// A sphere sliding on a plane with Mindlin friction rolls from
// t = 2 v0 / (7 mu g) at 5/7 v0 (no rolling resistance).
TEST(Hertz, SlidingSphereReachesRollingAtFiveSevenths) {
  omp_set_num_threads(1);
  const double v0 = 1.0, mu = 0.5, m = sphere_mass(kR);
  auto s = make_sim<double, HertzMindlin>(hertz_params(kSoft, kSoft, 0.42, mu), hertz_params(kSoft, kSteel, 0.42, mu), {-1, -0.01, -0.001},
                                          {1, 0.01, 0.01});
  s.edit_settings().dt_fraction_of_contact_time = 0.02;
  s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
  const double rest = std::pow(m * kG / (4.0 / 3.0 * e_star(kSoft, kSteel) * std::sqrt(kR)), 2.0 / 3.0);  // static overlap
  s.add_sphere({0, 0, kR - rest}, {v0, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
  s.prepare();
  expect_rolling_at_five_sevenths(s, v0, mu, kR, kG, "Hertz-Mindlin");
}

// The time step is checked against the Hertz contact time at the reference
// impact speed (the shortest pair: the sphere on the stiffer steel plane).
TEST(Hertz, TimeStepLimitIsTheHertzContactTime) {
  omp_set_num_threads(1);
  const double v_ref = 2.0, m = sphere_mass(kR);
  const double tc = hertz_impact(e_star(kSoft, kSteel), kR, m, v_ref).contact_time_s;
  auto scene = [&](double dt) {
    auto s = make_sim<double, HertzMindlin>(hertz_params(kSoft, kSoft, 0.5, 0.5, v_ref), hertz_params(kSoft, kSteel, 0.5, 0.5, v_ref),
                                            {-0.01, -0.01, -0.001}, {0.01, 0.01, 0.02});
    s.add_wall("base", PlaneWall<double>{{0, 0, 0}, {0, 0, 1}}, 1);
    s.add_sphere({0, 0, 0.005}, {0, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
    s.add_sphere({0, 0, 0.010}, {0, 0, 0}, {0, 0, 0}, kR, kDensity, 0);
    s.edit_settings().dt_s = dt;
    return s;
  };
  const auto report = scene(1e-7).contact_time();
  std::printf("Hertz time-step limit: t_c = %.6g s (closed form %.6g s), %s pair, %s\n", report.contact_time_s, tc, report.pair.c_str(),
              report.law.c_str());
  EXPECT_NEAR(report.contact_time_s, tc, 1e-3 * tc);
  EXPECT_NE(report.pair.find("particle-wall"), std::string::npos) << report.pair;
  auto ok = scene(0.19 * report.contact_time_s);
  EXPECT_NO_THROW(ok.prepare());
  auto refused = scene(0.3 * report.contact_time_s);
  const std::string msg = message_of<InputError>([&] { refused.prepare(); });
  std::printf("dt = 0.3 t_c refused: %s\n", msg.c_str());
  EXPECT_NE(msg.find(fmt::format("exceeds the stability limit {:.4g} s", 0.2 * report.contact_time_s)), std::string::npos) << msg;
  EXPECT_NE(msg.find("Hertz, undamped, at the reference impact speed 2 m/s"), std::string::npos) << msg;
}

// The agitated bed's scene file selects the model; its keys enter the run
// and settled-bed keys only for it, and a key of the other model is refused.
TEST(Hertz, SceneFileSelectsTheModel) {
  const auto dir = std::filesystem::temp_directory_path() / "mixstress_test_hertz";
  std::filesystem::create_directories(dir);
  auto apply = [&](const std::string& text, BedConfig& c) {
    std::ofstream((dir / "scene.toml").string()) << text;
    apply_scene_file((dir / "scene.toml").string(), c);
  };
  BedConfig linear, hertz;
  apply("[contact]\nyoungs_modulus_particle_Pa = 2e9\npoisson_ratio_vessel = 0.25\nimpact_velocity_m_s = 3\nmodel = \"hertz-mindlin\"\n",
        hertz);
  EXPECT_EQ(hertz.contacts.model, "hertz-mindlin");
  EXPECT_EQ(hertz.contacts.particle.youngs_modulus_Pa, 2e9);
  EXPECT_EQ(hertz.contacts.vessel.poisson_ratio, 0.25);
  EXPECT_EQ(hertz.contacts.impact_velocity_m_s, 3);
  for (const std::string& key : {run_key(linear), settled_bed_key(linear)}) {
    EXPECT_EQ(key.find("model"), std::string::npos) << key;
    EXPECT_EQ(key.find("youngs_modulus"), std::string::npos) << key;
    EXPECT_NE(key.find("contact.kn_particle_N_m=120000"), std::string::npos) << key;
  }
  for (const std::string& key : {run_key(hertz), settled_bed_key(hertz)}) {
    EXPECT_NE(key.find(" contact.model=hertz-mindlin"), std::string::npos) << key;
    EXPECT_NE(key.find("contact.youngs_modulus_particle_Pa=2000000000"), std::string::npos) << key;
    EXPECT_NE(key.find("contact.impact_velocity_m_s=3"), std::string::npos) << key;
    EXPECT_EQ(key.find("kn_particle"), std::string::npos) << key;
  }
  const std::string wrong = message_of<InputError>([&] {
    BedConfig c;
    apply("[contact]\npoisson_ratio_particle = 0.3\n", c);
  });
  EXPECT_NE(wrong.find("contact.poisson_ratio_particle applies to contact.model = \"hertz-mindlin\" only"), std::string::npos) << wrong;
  const std::string unknown = message_of<InputError>([&] {
    BedConfig c;
    apply("[contact]\nmodel = \"hooke\"\n", c);
  });
  EXPECT_NE(unknown.find("contact.model = \"hooke\" must be \"linear\" or \"hertz-mindlin\""), std::string::npos) << unknown;
  // The bed's particle-impeller pair gets E* of the particle and steel.
  Simulation<double, HertzMindlinRolling> sim(3);
  set_hare_contacts(sim, hertz.contacts);
  EXPECT_EQ(sim.table(kParticle, kImpeller).normal.four_thirds_e_star,
            4.0 / 3.0 * effective_youngs_modulus_Pa(hertz.contacts.particle, hertz.contacts.impeller));
  EXPECT_EQ(sim.table.pair(kParticle, kVessel).damping.restitution, hertz.contacts.restitution);
}

}  // namespace
}  // namespace mixstress::testing
