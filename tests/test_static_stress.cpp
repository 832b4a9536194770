// The cell stresses of a real bed against its weight (docs/measurement.md,
// "the settled bed against its weight"): a small settled bed with the
// impeller at rest, every layer's cell-averaged sigma_zz by each stress
// estimator between Janssen's solution (wall friction fully mobilised, the
// measured K) and the overburden.
#include <gtest/gtest.h>
#include <omp.h>

#include <cstdio>
#include <filesystem>

#include "host/settled_bed.hpp"
#include "host/static_stress.hpp"
#include "scratch_dir.hpp"
#include "small_bed.hpp"

namespace mixstress {
namespace {

TEST(StaticStress, SettledBedLayersCarryTheirOverburden) {
  const std::filesystem::path dir = testing::scratch_dir("static_stress");
  const BedConfig c = testing::small_bed_config(dir, 0.15);
  omp_set_num_threads(1);
  Simulation<double, BedModel> sim(3);
  build_bed_scene(sim, c);
  const SettledBed bed = settled_bed(sim, c);
  // Four layers of 8 mm (2 diameters: a layer thinner than a few diameters
  // reads the particle volume its centres bring, in a 90 deg sector of a
  // 0.15 kg bed +-15 %; docs/measurement.md).
  const StaticProfile p = static_stress_profile(sim, c, bed.height_m, 4);
  ASSERT_EQ(p.layers.size(), 4u);
  std::printf("%s", static_profile_table(p).c_str());
  // Janssen lies below the overburden (the walls carry weight).
  for (const auto& L : p.layers) EXPECT_LT(L.janssen_Pa, L.overburden_Pa);
  // Below the rough top layer, the full and normal-only estimators lie
  // between Janssen's lower bound and the overburden, within the 30 % the
  // layering allows; normal-only within 10 % of the full sum (friction
  // carries little in a bed at rest: this catches a contact, e.g. the
  // base's, missing from it); per-face loses the z share of every contact
  // nearer the horizontal than 45 deg and reads 0.5-0.95 of the full one.
  for (std::size_t k = 0; k + 1 < p.layers.size(); ++k) {
    const StaticLayer& L = p.layers[k];
    for (int e : {0, 1}) {
      EXPECT_GT(L.sigma_zz_Pa[e], 0.85 * L.janssen_Pa) << "layer " << k << " estimator " << e;
      EXPECT_LT(L.sigma_zz_Pa[e], 1.3 * L.overburden_Pa) << "layer " << k << " estimator " << e;
    }
    EXPECT_NEAR(L.sigma_zz_Pa[1], L.sigma_zz_Pa[0], 0.1 * L.sigma_zz_Pa[0]) << "layer " << k;
    EXPECT_GT(L.sigma_zz_Pa[2], 0.5 * L.sigma_zz_Pa[0]) << "layer " << k;
    EXPECT_LT(L.sigma_zz_Pa[2], 0.95 * L.sigma_zz_Pa[0]) << "layer " << k;
    if (k > 0) {
      EXPECT_LT(L.sigma_zz_Pa[0], p.layers[k - 1].sigma_zz_Pa[0]) << "sigma_zz grows with depth";
    }
  }
  // The stress ratio of a poured bed in the annulus.
  EXPECT_GT(p.K_janssen, 0.3);
  EXPECT_LT(p.K_janssen, 1.2);
}

}  // namespace
}  // namespace mixstress
