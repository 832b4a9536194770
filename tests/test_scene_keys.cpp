// Every input that changes a cached state is in its key: the settled bed's
// (bed_config.hpp; a changed value settles a new bed) and the stirred
// scene's (mixer_scene.hpp, which bench_mixer's --state key holds). A
// parameter added to the table must be put on one side or the other here.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "host/bed_config.hpp"
#include "host/mixer_scene.hpp"
#include "host/state_file.hpp"

namespace mixstress {
namespace {

// A value other than v (also when v is 0).
double changed(double v, double scale) { return v * 1.5 + scale; }

TEST(SceneKeys, SettledBedKeyHasEveryInputOfTheSettledBed) {
  // What does not change a settled bed: the impeller rests while the bed
  // settles; the rest is about the run after it, or only allows a time step.
  const std::set<std::string> not_in_key = {"impeller.rpm",
                                            "impeller.ramp_s",
                                            "time.force_dt",
                                            "time.revolutions",
                                            "time.max_spinup_revolutions",
                                            "time.steady_tolerance",
                                            "output.sample_interval_s",
                                            "output.snapshot_interval_rev",
                                            "output.checkpoint_minutes",
                                            "guard.overlap_warning",
                                            "guard.overlap_error",
                                            "run.threads",
                                            "lists.near_shell_fraction"};  // (changes no force: test_bed_study)
  // Each contact model's key holds its own parameters, not the other's.
  for (const std::string model : {"linear", "hertz-mindlin"}) {
    BedConfig base;
    base.contacts.model = model;
    const std::string key = settled_bed_key(base);
    int in_key = 0;
    for (const auto& p : bed_params()) {
      BedConfig c = base;
      p.ref(c) = changed(p.ref(c), p.scale);
      const std::string name = p.section + "." + p.key;
      const bool expected = applies(p, base) && !not_in_key.count(name) && p.section != "measurement" && p.section != "attrition";
      EXPECT_EQ(settled_bed_key(c) != key, expected) << name << " (" << model << ")";
      in_key += expected;
    }
    EXPECT_GE(in_key, 25) << model;  // bed, contact, vessel, impeller shape, time step, settling
  }
  const BedConfig base;
  const std::string key = settled_bed_key(base);
  BedConfig hertz = base;
  hertz.contacts.model = "hertz-mindlin";
  EXPECT_NE(settled_bed_key(hertz), key);
  BedConfig flat = base;
  flat.blade = "flat";
  EXPECT_NE(settled_bed_key(flat), key);
}

TEST(SceneKeys, MixerSceneKeyHasEveryContactGeometryAndSetting) {
  const MixerScene base;
  const std::string key = mixer_scene_key(base);
  int contacts = 0;
  for (const auto& p : bed_params()) {
    BedConfig c;
    c.contacts = base.contacts;
    c.geometry = base.geometry;
    p.ref(c) = changed(p.ref(c), p.scale);
    MixerScene s = base;
    if (p.section == "contact" || p.key == "density_kg_m3") {
      s.contacts = c.contacts;
      ++contacts;
    } else if (p.section == "impeller" || p.section == "vessel") {
      if (p.key == "ramp_s") continue;  // not a MixerGeometry field
      s.geometry = c.geometry;
    } else {
      continue;
    }
    EXPECT_NE(mixer_scene_key(s), key) << p.section << "." << p.key;
  }
  EXPECT_GE(contacts, 10);
  auto differs = [&](auto&& change, const char* what) {
    MixerScene s = base;
    change(s);
    EXPECT_NE(mixer_scene_key(s), key) << what;
  };
  differs([](MixerScene& s) { s.geometry.blade = BladeShape::flat; }, "blade shape");
  differs([](MixerScene& s) { s.geometry.blade_count = 3; }, "blade count");
  differs([](MixerScene& s) { s.geometry.shaft_top_m = 0.3; }, "shaft top");
  differs([](MixerScene& s) { s.settings.dt_s = 1e-6; }, "dt");
  differs([](MixerScene& s) { s.settings.dt_fraction_of_contact_time = 0.1; }, "dt / t_c");
  differs([](MixerScene& s) { s.settings.skin_m = 3e-4; }, "skin");
  differs([](MixerScene& s) { s.settings.force_dt = true; }, "force_dt");
  differs([](MixerScene& s) { s.settings.history_slots = 8; }, "history slots");
  differs([](MixerScene& s) { s.settings.gravity_m_s2.z = -9.8; }, "gravity");
  differs([](MixerScene& s) { set_mixer_domain(s, 0.004); }, "domain");
  // The near-list shell changes no force (test_determinism): not in the key.
  MixerScene shell = base;
  shell.settings.near_shell_fraction = 0.5;
  EXPECT_EQ(mixer_scene_key(shell), key);
}

}  // namespace
}  // namespace mixstress

// A file of another kind (a settled bed given to --resume) is named as such,
// not listed input by input; two keys of one kind still list what differs.
TEST(SceneKeys, AnotherKindOfFileIsSaidToBeOne) {
  const std::string inputs(200, 'x');
  const std::string kinds =
      mixstress::detail::key_difference("rod_mixer settled v1 vessel=0.047 " + inputs, "rod_mixer run v1 vessel=0.047 " + inputs);
  EXPECT_EQ(kinds, "(it is a 'rod_mixer settled v1' file, not a 'rod_mixer run v1' one)");
  const std::string values = mixstress::detail::key_difference("rod_box vessel=0.05 " + inputs, "rod_box vessel=0.047 " + inputs);
  EXPECT_NE(values.find("its vessel=0.05 where this run has vessel=0.047"), std::string::npos) << values;
}
