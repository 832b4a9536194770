// What the HDF5 layer does when a file goes wrong: a state damaged on disk
// is refused, naming the file and the dataset, never loaded; a full disk
// gives one IoError naming the file and the system's reason, leaves no file
// behind and does not crash; a folder that cannot hold the file is named
// with the reason. HDF5 itself prints nothing.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "host/run_file.hpp"
#include "host/state_file.hpp"
#include "mixer_fixture.hpp"
#include "flip_bytes.hpp"
#include "scratch_dir.hpp"
#include "test_support.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

// A tmpfs of the given size (and options) mounted at dir for one test,
// unmounted at its end; mounted() is false where mounting is not allowed.
struct Tmpfs {
  fs::path dir;
  bool ok = false;
  Tmpfs(const fs::path& d, const std::string& options) : dir(d) {
    fs::create_directories(dir);
    ok = std::system(("mount -t tmpfs -o " + options + " tmpfs '" + dir.string() + "' 2>/dev/null").c_str()) == 0;
  }
  ~Tmpfs() {
    if (ok) (void)std::system(("umount '" + dir.string() + "'").c_str());
  }
  bool mounted() const { return ok; }
};

void put_bytes(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

// A copy of `from` with the bytes [at, at + n) inverted.
void flipped_copy(const fs::path& from, const fs::path& to, std::size_t at, std::size_t n) {
  ASSERT_LE(at + n, fs::file_size(from));
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  flip_bytes(to, std::streamoff(at), n);
}

// The names of a state's per-particle (and per-pair) arrays.
struct ArrayNames {
  std::vector<std::string> names;
  template <class X>
  void array(const std::string& name, std::vector<X>&, std::size_t) {
    names.push_back(name);
  }
  template <class X>
  void scalar(const std::string&, X&) {}
  template <class X>
  bool optional_scalar(const std::string&, X&) {
    return true;
  }
};

// The dataset among `names` one of whose chunks holds file offset `at`, or "".
std::string dataset_at(const fs::path& file, const std::vector<std::string>& names, haddr_t at) {
  std::string found;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  for (const std::string& name : names) {
    const hid_t ds = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    hsize_t chunks = 0;
    if (H5Dget_num_chunks(ds, space, &chunks) < 0) chunks = 0;  // (compact: no chunks)
    for (hsize_t k = 0; k < chunks; ++k) {
      hsize_t offset[2];
      unsigned mask;
      haddr_t addr;
      hsize_t size;
      if (H5Dget_chunk_info(ds, space, k, offset, &mask, &addr, &size) >= 0 && at >= addr && at < addr + size) found = name;
    }
    H5Sclose(space);
    H5Dclose(ds);
  }
  H5Fclose(f);
  return found;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The message of the E that f throws (a test failure if it throws none or
// another kind), and what was printed on stderr meanwhile.
struct Failure {
  std::string message, stderr_text;
};
template <class E, class F>
Failure failure_of(F&& f) {
  ::testing::internal::CaptureStderr();
  std::string message;
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const E& e) {
    message = e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "another kind of exception: " << e.what();
    message = e.what();
  }
  return {message, ::testing::internal::GetCapturedStderr()};
}

// A small mixer after 200 steps, its state saved at `path`.
auto saved_small_mixer(const fs::path& path) {
  auto sim = small_mixer(1200, 200);
  sim.run(200);
  save_state(sim, path.string(), "damage-test");
  return sim;
}

TEST(FileErrors, DamagedStateIsRefusedNamingFileAndDataset) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("damaged");
  const fs::path good = dir / "state.h5";
  auto sim = saved_small_mixer(good);
  const std::size_t size = fs::file_size(good);
  ASSERT_GT(size, 64u * 1024);

  // 256 bytes in the middle: particle data, in a Fletcher32 chunk.
  const fs::path middle = dir / "middle.h5";
  const std::size_t mid = size / 2 - 128;
  flipped_copy(good, middle, mid, 256);
  ArrayNames arrays;
  sim.visit_state(arrays);
  const std::string hit = dataset_at(good, arrays.names, mid);
  EXPECT_NE(hit, "") << "the middle of the state is expected to lie in a chunk of particle data";
  auto a = small_mixer(0, 200);
  const Failure m = failure_of<InputError>([&] { load_state(a, middle.string(), "damage-test"); });
  EXPECT_TRUE(contains(m.message, middle.string() + ": dataset " + hit + " fails its checksum: the file is corrupt")) << m.message;
  EXPECT_EQ(m.stderr_text, "");  // one message, from the exception, not HDF5's stack

  // 256 bytes in the first KiB: the superblock and the root group's header.
  const fs::path head = dir / "head.h5";
  flipped_copy(good, head, 256, 256);
  auto b = small_mixer(0, 200);
  const Failure h = failure_of<InputError>([&] { load_state(b, head.string(), "damage-test"); });
  EXPECT_TRUE(contains(h.message, head.string() + ": ")) << h.message;
  EXPECT_TRUE(contains(h.message, "corrupt")) << h.message;
  EXPECT_EQ(h.stderr_text, "");
  EXPECT_EQ(state_key(head.string()), "");  // a damaged cache is regenerated

  // The undamaged file loads (and the flips were what broke the others).
  auto c = small_mixer(0, 200);
  load_state(c, good.string(), "damage-test");
  EXPECT_TRUE(same_bits(c.particles.position, sim.particles.position));
}

// Whether HDF5 alone (its Fletcher32 filter, not our digest) reads dataset
// `name` of `file` without an error.
bool hdf5_reads(const fs::path& file, const std::string& name) {
  H5E_auto2_t func;
  void* data;
  H5Eget_auto2(H5E_DEFAULT, &func, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  bool ok = false;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = f < 0 ? -1 : H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (ds >= 0) {
    const hid_t type = H5Dget_type(ds), space = H5Dget_space(ds);
    std::vector<char> buf(H5Tget_size(type) * std::size_t(H5Sget_simple_extent_npoints(space)));
    ok = H5Dread(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0;
    H5Sclose(space);
    H5Tclose(type);
    H5Dclose(ds);
  }
  if (f >= 0) H5Fclose(f);
  H5Eset_auto2(H5E_DEFAULT, func, data);
  return ok;
}

// A chunked dataset changed behind our back, HDF5's own checksums valid:
// as an HDF5 tool's edit leaves it, or a run of zero bytes turned to 0xFF
// as an erased flash page reads, which Fletcher32 can miss (it sums 16-bit
// words modulo 65535, where 0x0000 and 0xFFFF are the same; the settled
// bed of test_agitated_bed had such a run go through). The dataset's
// digest (host/byte_digest.hpp) refuses it, naming the dataset.
TEST(FileErrors, DatasetChangedWithValidChecksumsIsRefused) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("edited");
  const fs::path path = dir / "state.h5";
  saved_small_mixer(path);
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "particles/velocity", H5P_DEFAULT);
    const hid_t file_space = H5Dget_space(ds);
    const hsize_t start[2] = {7, 0}, count[2] = {1, 3};
    H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t memory = H5Screate_simple(2, count, nullptr);
    const double v[3] = {1.0, 2.0, 3.0};
    ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, memory, file_space, H5P_DEFAULT, v), 0);
    H5Sclose(memory);
    H5Sclose(file_space);
    H5Dclose(ds);
    H5Fclose(f);
  }
  EXPECT_TRUE(hdf5_reads(path, "particles/velocity"));  // HDF5 alone sees nothing wrong
  auto a = small_mixer(0, 200);
  const Failure m = failure_of<InputError>([&] { load_state(a, path.string(), "damage-test"); });
  EXPECT_TRUE(contains(m.message, path.string() + ": dataset particles/velocity fails its checksum: the file is corrupt")) << m.message;
  EXPECT_EQ(m.stderr_text, "");
}

// Read as another element type, a dataset's bytes are HDF5's conversion,
// not those its digest covers: read, not refused as corrupt.
TEST(FileErrors, DatasetReadAsAnotherTypeIsConverted) {
  const fs::path path = scratch_dir("converted") / "doubles.h5";
  std::vector<double> v(4096);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = 0.5 * double(k);
  {
    h5::File f = h5::File::create(path.string());
    f.write("x", v);
    f.commit();
  }
  const h5::File f = h5::File::open(path.string());
  std::vector<float> as_float(v.size());
  f.read("x", as_float.data(), as_float.size());
  EXPECT_EQ(as_float[4095], 2047.5f);
  std::vector<double> as_double(v.size());
  f.read("x", as_double.data(), as_double.size());
  EXPECT_EQ(as_double, v);
}

// A string past an object header's 64 KiB (a rod report of many sections)
// is written and read back whole, and a damaged byte of it is refused.
TEST(FileErrors, LongStringIsWrittenWholeAndChecked) {
  const fs::path path = scratch_dir("long_string") / "text.h5";
  std::string text;
  for (int k = 0; text.size() < 200000; ++k) text += "line " + std::to_string(k) + " of the report\n";
  {
    h5::File f = h5::File::create(path.string());
    f.write_string("short", "key");
    f.write_string("report", text);
    f.commit();
  }
  {
    const h5::File f = h5::File::open(path.string());
    EXPECT_EQ(f.read_string("short"), "key");
    EXPECT_EQ(f.read_string("report"), text);
  }
  // The text's bytes lie in the file as written: damage one of its lines.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const std::size_t at = bytes.find("line 4000 of the report");
  ASSERT_NE(at, std::string::npos);
  flip_bytes(path, std::streamoff(at + 5), 1);
  const h5::File f = h5::File::open(path.string());
  const Failure m = failure_of<InputError>([&] { f.read_string("report"); });
  EXPECT_TRUE(contains(m.message, "dataset report fails its checksum: the file is corrupt")) << m.message;
}

// A state written before the checksums (no integrity marker) is not a cache
// (state_key is empty) and is refused by load_state, saying why.
TEST(FileErrors, StateWithoutChecksumsIsRefused) {
  omp_set_num_threads(1);
  const fs::path path = scratch_dir("unverified") / "old.h5";
  auto sim = small_mixer(300, 200);
  sim.run(10);
  {
    h5::File f = h5::File::create(path.string());
    f.write_string("scene_key", "old-test");
    f.write_string("cell_key_order", kCellKeyOrder);
    f.write_scalar<std::int32_t>("real_bytes", sizeof(double));
    f.write_scalar<std::int64_t>("particle_count", static_cast<std::int64_t>(sim.particles.size()));
    f.write_scalar<std::int32_t>("history_slots", sim.settings().history_slots);
    detail::StateWriter w{f};
    sim.visit_state(w);
    f.commit();
  }
  EXPECT_EQ(state_key(path.string()), "");
  auto loaded = small_mixer(0, 200);
  const Failure m = failure_of<InputError>([&] { load_state(loaded, path.string(), "old-test"); });
  EXPECT_TRUE(contains(m.message, path.string() + ": written by an older version without checksums")) << m.message;
}

// A state that was wrong when written (a velocity that is NaN) is refused
// on load, naming the particle.
TEST(FileErrors, StateWithNonFiniteVelocityIsRefused) {
  omp_set_num_threads(1);
  const fs::path path = scratch_dir("nonfinite") / "nan.h5";
  auto sim = small_mixer(300, 200);
  sim.run(10);
  sim.particles.velocity[7].y = std::numeric_limits<double>::quiet_NaN();
  const std::int32_t id = sim.particles.id[7];
  save_state(sim, path.string(), "nan-test");
  auto loaded = small_mixer(0, 200);
  const Failure m = failure_of<InputError>([&] { load_state(loaded, path.string(), "nan-test"); });
  EXPECT_TRUE(contains(m.message, path.string() + ": particle " + std::to_string(id) + " has a position or velocity that is not finite"))
      << m.message;
}

// A run file with three snapshots of a mixer's particles (about 600 kB).
BedResult result_with_snapshots(const Simulation<double, BedModel>& sim) {
  BedResult r;
  r.particles = sim.particles.size();
  for (int k = 0; k < 3; ++k)
    r.snapshots.push_back({0.1 * k, 0.2 * k, 0.3 * k, sim.particles.position, sim.particles.velocity, sim.particles.angular_velocity,
                           sim.particles.radius, sim.particles.id, std::vector<Mat3<double>>(sim.particles.size(), Mat3<double>{})});
  r.run.series.time_s = {0.0, 0.1};
  return r;
}

TEST(FileErrors, FullDiskGivesOneIoErrorAndLeavesNothing) {
  omp_set_num_threads(1);
  const Tmpfs disk(scratch_dir("full") / "mnt", "size=256k");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root and mount permission): no full disk to test with";
  auto sim = small_mixer(1200, 200);
  sim.run(10);  // (the contact history's arrays filled: about 1 MB)
  const auto files = [&] { return std::distance(fs::directory_iterator(disk.dir), fs::directory_iterator{}); };

  // A state (about 1 MB) fails while writing its datasets.
  const std::string state = (disk.dir / "state.h5").string();
  const Failure m = failure_of<IoError>([&] { save_state(sim, state, "full-test"); });
  EXPECT_TRUE(contains(m.message, state + ".part: No space left on device")) << m.message;
  EXPECT_TRUE(m.message.rfind("cannot write dataset ", 0) == 0) << m.message;
  EXPECT_EQ(m.stderr_text, "");
  EXPECT_EQ(files(), 0) << "a file was left on the full disk";

  // A run file, with its XDMF sidecar: neither is left.
  BedConfig c;
  const std::string run = (disk.dir / "run.h5").string();
  const Failure r = failure_of<IoError>([&] { write_run_file(run, c, result_with_snapshots(sim)); });
  EXPECT_TRUE(contains(r.message, run + ".part: No space left on device")) << r.message;
  EXPECT_EQ(r.stderr_text, "");
  EXPECT_EQ(files(), 0) << "a file was left on the full disk";

  // A file whose datasets were written but whose metadata finds the disk
  // full at the commit (the flush and the close fail: HDF5 1.10 then
  // keeps a file id whose structures it freed, which crashed at exit).
  const std::string late = (disk.dir / "late.h5").string();
  const Failure l = failure_of<IoError>([&] {
    h5::File f = h5::File::create(late);
    // append, not "x" + ...: GCC 12's -Wrestrict misreads the latter (its bug 105329).
    for (int k = 0; k < 40; ++k) f.write_scalar<double>(std::string("x").append(std::to_string(k)), k);
    {
      std::ofstream filler(disk.dir / "filler", std::ios::binary);
      const std::string block(4096, 'x');
      while (filler.write(block.data(), block.size())) {
      }
    }
    f.commit();
  });
  EXPECT_EQ(l.message, "cannot flush " + late + ".part: No space left on device");
  EXPECT_EQ(l.stderr_text, "");
  fs::remove(disk.dir / "filler");
  EXPECT_EQ(files(), 0) << "a file was left on the full disk";

  // The process goes on: with room again, the same names are written and
  // read back.
  for (const std::string& p : {state, late}) {
    h5::File f = h5::File::create(p);
    f.write_scalar<double>("x", 2.5);
    f.commit();
    EXPECT_EQ(h5::File::open(p).read_scalar<double>("x"), 2.5);
  }
}

TEST(FileErrors, FolderThatCannotHoldTheFileIsNamedWithTheReason) {
  omp_set_num_threads(1);
  const fs::path dir = scratch_dir("folders");
  put_bytes(dir / "plain_file", "not a folder");
  auto sim = small_mixer(50, 200);
  struct Case {
    fs::path path;
    std::string reason;
  };
  std::vector<Case> cases = {{dir / "missing" / "state.h5", "No such file or directory"},
                             {dir / "plain_file" / "state.h5", "Not a directory"}};
  if (::geteuid() != 0) {  // (root writes whatever the permissions)
    fs::create_directories(dir / "locked");
    fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    cases.push_back({dir / "locked" / "state.h5", "Permission denied"});
  }
  const Tmpfs ro(dir / "ro", "ro,size=64k");
  if (ro.mounted()) cases.push_back({ro.dir / "state.h5", "Read-only file system"});
  for (const Case& c : cases) {
    const Failure m = failure_of<IoError>([&] { save_state(sim, c.path.string(), "folder-test"); });
    EXPECT_EQ(m.message, "cannot create " + c.path.string() + ".part: " + c.reason);
    EXPECT_EQ(m.stderr_text, "");
  }
  // Reading: a file that is not there is an input error naming it.
  const std::string missing = (dir / "nothing.h5").string();
  EXPECT_EQ(failure_of<InputError>([&] { (void)h5::File::open(missing); }).message, "file not found: " + missing);
  if (::geteuid() != 0) fs::permissions(dir / "locked", fs::perms::owner_all);
}

}  // namespace
}  // namespace mixstress::testing
