// A run saved half way and resumed from the file ends bitwise where the
// uninterrupted run ends; a state is refused by a different scene, and a
// state sorted in another cell order (an older version's) is refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "host/state_file.hpp"
#include "mixer_fixture.hpp"
#include "scratch_dir.hpp"

namespace mixstress::testing {
namespace {

TEST(Restart, ResumedRunIsBitwiseIdentical) {
  omp_set_num_threads(2);
  const std::string path = (scratch_dir("restart") / "restart.h5").string();
  auto full = small_mixer(1200, 200);
  full.run(3000);
  auto first = full;  // same state at step 3000
  full.run(3000);

  save_state(first, path, "restart-test");
  auto resumed = small_mixer(0, 200);  // the same scene, no particles
  load_state(resumed, path, "restart-test");
  EXPECT_EQ(resumed.step_count, 3000);
  resumed.run(3000);
  EXPECT_EQ(resumed.step_count, full.step_count);
  EXPECT_TRUE(same_bits(resumed.particles.position, full.particles.position));
  EXPECT_TRUE(same_bits(resumed.particles.velocity, full.particles.velocity));
  EXPECT_TRUE(same_bits(resumed.particles.angular_velocity, full.particles.angular_velocity));
  EXPECT_TRUE(same_bits(resumed.particles.id, full.particles.id));
  EXPECT_EQ(resumed.body_load(0).torque.z, full.body_load(0).torque.z);
  EXPECT_NE(full.body_load(0).torque.z, 0.0);  // the impeller was working
  EXPECT_GT(full.neighbor_list().builds, 1);

  // A different scene key is refused, with both keys named.
  auto other = small_mixer(0, 200);
  const std::string another = message_of<InputError>([&] { load_state(other, path, "another-scene"); });
  EXPECT_NE(another.find("saved for another scene (restart-test)"), std::string::npos) << another;
  std::filesystem::remove(path);
  // Long keys (an agitated-bed run's is ~2,500 characters): the message names
  // the inputs that differ, not both keys whole.
  {
    std::string saved = "agitated-bed run v1", wanted = saved;
    for (int k = 0; k < 60; ++k) {
      saved += fmt::format(" section.key_{}={}", k, k);
      wanted += fmt::format(" section.key_{}={}", k, k == 17 ? 78.5 : double(k));
    }
    const std::string long_path = (scratch_dir("restart") / "long-key.h5").string();
    save_state(full, long_path, saved);
    auto again = small_mixer(0, 200);
    const std::string m = message_of<InputError>([&] { load_state(again, long_path, wanted); });
    EXPECT_NE(m.find("its section.key_17=17 where this run has section.key_17=78.5"), std::string::npos) << m;
    EXPECT_LT(m.size(), 300u) << m;
    // A key word only one side holds (a contact model's) shifts no other:
    // it alone is named.
    const std::string with_model = "agitated-bed run v1 contact.tangential=slip" + saved.substr(19);
    const std::string model_path = (std::filesystem::path(long_path).parent_path() / "model-key.h5").string();
    save_state(full, model_path, with_model);
    const std::string d = message_of<InputError>([&] { load_state(again, model_path, saved); });
    EXPECT_NE(d.find("(its contact.tangential=slip where this run has no contact.tangential)"), std::string::npos) << d;
    const std::string e = message_of<InputError>([&] { load_state(again, long_path, with_model); });
    EXPECT_NE(e.find("(no contact.tangential in it where this run has contact.tangential=slip)"), std::string::npos) << e;
    // A name given several times (the sectors) is matched time by time:
    // only the word that differs is named.
    const std::string sectors = saved + " sector=10 sector=25 sector=40";
    save_state(full, model_path, sectors + " run.precision=float");
    const std::string s = message_of<InputError>([&] { load_state(again, model_path, sectors); });
    EXPECT_NE(s.find("(its run.precision=float where this run has no run.precision)"), std::string::npos) << s;
    EXPECT_EQ(s.find("sector"), std::string::npos) << s;
    std::filesystem::remove(model_path);
  }

  // A state written before the cell order was stored (its particles sorted
  // z slowest) is not a cache to load (state_key is empty) and is refused
  // by load_state, naming both orders.
  const std::string old_path = (scratch_dir("restart") / "old-order.h5").string();
  {
    h5::File f = h5::File::create(old_path);
    f.write_string("scene_key", "restart-test");
    f.write_scalar<std::int32_t>("real_bytes", sizeof(double));
    f.write_scalar<std::int64_t>("particle_count", static_cast<std::int64_t>(first.particles.size()));
    f.write_scalar<std::int32_t>("history_slots", first.settings().history_slots);
    detail::StateWriter w{f};
    first.visit_state(w);
    f.commit();
  }
  EXPECT_EQ(state_key(old_path), "");
  auto stale = small_mixer(0, 200);
  const std::string order = message_of<InputError>([&] { load_state(stale, old_path, "restart-test"); });
  EXPECT_NE(order.find("sorted in cell order z-y-x"), std::string::npos) << order;
  EXPECT_NE(order.find(std::string("this version sorts ") + kCellKeyOrder), std::string::npos) << order;
  std::filesystem::remove(old_path);
}

// Half a step ahead (a step told nothing reads the particles: the finish pass ran the next step's
// drift) the state is not a step's end: saving it is refused, and no file
// is left; after the next step() it saves, and the run goes on in the
// bits of one that was never fused.
TEST(Restart, StateHalfAStepAheadIsNotSaved) {
  omp_set_num_threads(2);
  const std::string path = (scratch_dir("restart") / "ahead.h5").string();
  auto s = small_mixer(1200, 200);
  auto plain = s;
  s.run(100);
  s.step({.read_particles = false});
  ASSERT_TRUE(s.drift_ahead());
  EXPECT_THROW(save_state(s, path, "ahead-test"), std::logic_error);
  EXPECT_FALSE(std::filesystem::exists(path));
  s.step();
  EXPECT_FALSE(s.drift_ahead());
  save_state(s, path, "ahead-test");
  EXPECT_TRUE(std::filesystem::exists(path));
  for (int k = 0; k < 102; ++k) plain.step();
  EXPECT_TRUE(same_bits(s.particles.position, plain.particles.position));
  EXPECT_TRUE(same_bits(s.particles.velocity, plain.particles.velocity));
  std::filesystem::remove(path);
}

// The neighbour list is rebuilt when the bound on the particles' travel
// since the last build reaches 0.45 skin, so the bound is part of the
// state: saved and loaded to the bit (a gas in a fixed box, where only the
// particles' travel triggers rebuilds), and the resumed run rebuilds at the
// same steps and ends in the same bits.
TEST(Restart, TravelBoundSinceTheLastBuildIsSaved) {
  omp_set_num_threads(2);
  const std::string path = (scratch_dir("restart") / "gas.h5").string();
  auto full = gas_box<SpringDashpot>();
  full.run(700);
  auto first = full;  // saved; the original runs on untouched
  save_state(first, path, "gas-test");
  auto resumed = gas_box<SpringDashpot>(false);
  load_state(resumed, path, "gas-test");
  const double saved = full.neighbour_travel_m(), loaded = resumed.neighbour_travel_m();
  EXPECT_GT(saved, 0.0);
  EXPECT_EQ(std::memcmp(&saved, &loaded, sizeof(double)), 0) << saved << " saved, " << loaded << " loaded";
  // So is the deepest contact so far (a run's diagnostic spans its resumes).
  EXPECT_GT(first.largest_overlap_m, 0.0);
  EXPECT_EQ(resumed.largest_overlap_m, first.largest_overlap_m);
  const std::int64_t full0 = full.neighbor_list().builds, resumed0 = resumed.neighbor_list().builds;
  for (int chunk = 1; chunk <= 30; ++chunk) {
    full.run(50);
    resumed.run(50);
    ASSERT_EQ(resumed.neighbor_list().builds - resumed0, full.neighbor_list().builds - full0) << "after " << 50 * chunk << " steps";
  }
  EXPECT_GT(full.neighbor_list().builds - full0, 5);  // rebuilt by the particles' travel
  EXPECT_TRUE(same_bits(resumed.particles.position, full.particles.position));
  EXPECT_TRUE(same_bits(resumed.particles.velocity, full.particles.velocity));
  std::filesystem::remove(path);
}

// A file of an earlier version lacks the newer entries: asking for one
// under a group it does not have answers no, without HDF5's error stack on
// stderr (what H5Lexists prints for a path through a missing group).
TEST(Restart, EntryUnderAMissingGroupIsAbsentQuietly) {
  const std::string path = (scratch_dir("restart") / "old.h5").string();
  {
    h5::File f = h5::File::create(path);
    f.write_scalar<double>("x", 1.0);
    f.commit();
  }
  const h5::File f = h5::File::open(path);
  ::testing::internal::CaptureStderr();
  const bool missing = f.has("diagnostics/largest_overlap_m"), present = f.has("x");
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_FALSE(missing);
  EXPECT_TRUE(present);
  EXPECT_EQ(err, "");
  std::filesystem::remove(path);
}

TEST(Restart, UncommittedFileLeavesNothingBehind) {
  const std::string path = (scratch_dir("partial") / "partial.h5").string();
  std::filesystem::remove(path);
  {
    h5::File f = h5::File::create(path);
    f.write_scalar<double>("x", 1.0);
    EXPECT_TRUE(std::filesystem::exists(path + ".part"));
    // destroyed without commit, as when an exception unwinds a writer
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
}

}  // namespace
}  // namespace mixstress::testing
