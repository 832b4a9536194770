// The XDMF sidecars the project writes resolve against their HDF5 files
// (tests/xdmf_check.hpp): every DataItem names a dataset of the file with
// its Dimensions and its number type. The agitated bed's run file from
// snapshots with contact stresses, one without them (an empty
// contact_stress: its sidecar has no such attribute) and one of no
// particles; the rod mixer's run file of three rods; and the checker itself
// refuses wrong sidecars (a wrong shape, type, path or file, and XML that is
// not well-formed), among them the sidecar of a snapshot without stresses as
// the writer had it (a Tensor of N x 9 over a dataset of 0 x 9).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "host/rod_run_file.hpp"
#include "host/rod_simulation.hpp"
#include "host/run_file.hpp"
#include "scratch_dir.hpp"
#include "xdmf_check.hpp"

namespace mixstress::testing {
namespace {

namespace fs = std::filesystem;

// n particles on a line; with or without their contact stresses.
Snapshot snapshot_of(std::size_t n, double t, bool stresses) {
  Snapshot s{t, 2 * t, 0.1 * t, {}, {}, {}, {}, {}, {}};
  for (std::size_t i = 0; i < n; ++i) {
    s.position.push_back({0.01 * double(i), 0.0, 0.02});
    s.velocity.push_back({0.0, 0.0, -0.1});
    s.angular_velocity.push_back({0.0, 0.0, 1.0});
    s.radius.push_back(0.002);
    s.id.push_back(std::int32_t(i));
    Mat3<double> m{};
    m.m[8] = -1e-3 * double(i);
    if (stresses) s.contact_stress.push_back(m);
  }
  return s;
}

std::size_t count(const std::string& s, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) ++n;
  return n;
}

TEST(Xdmf, BedRunFileSidecarResolves) {
  const fs::path dir = scratch_dir("xdmf_bed");
  BedResult r;
  r.particles = 5;
  r.snapshots = {snapshot_of(5, 0.1, true), snapshot_of(5, 0.2, false), snapshot_of(0, 0.3, true)};
  r.run.series.time_s = {0.0, 0.1};
  write_run_file((dir / "run.h5").string(), BedConfig{}, r);
  const XdmfReport x = check_xdmf_file(dir / "run.xmf");
  EXPECT_TRUE(x.ok()) << x.text();
  // Geometry and 4 attributes; without the stresses 3; of no particles all 5.
  EXPECT_EQ(x.data_items, 5 + 4 + 5);
  const std::string xmf = slurp(dir / "run.xmf");
  EXPECT_EQ(count(xmf, "<Grid Name=\"t"), 3u);
  EXPECT_EQ(count(xmf, "/contact_stress_Nm</DataItem>"), 2u);
  EXPECT_FALSE(contains(xmf, "snapshots/00001/contact_stress_Nm")) << xmf;
  // (The file still has the snapshot's empty dataset.)
  const h5::File f = h5::File::open((dir / "run.h5").string());
  EXPECT_EQ(f.rows("snapshots/00001/contact_stress_Nm"), 0u);
}

// A dataset renamed in the HDF5 file after the sidecar was written: the
// check fails, naming the DataItem's path.
TEST(Xdmf, DatasetRenamedInTheFileFailsTheCheck) {
  const fs::path dir = scratch_dir("xdmf_renamed");
  BedResult r;
  r.particles = 4;
  r.snapshots = {snapshot_of(4, 0.1, true)};
  r.run.series.time_s = {0.0, 0.1};
  write_run_file((dir / "run.h5").string(), BedConfig{}, r);
  ASSERT_TRUE(check_xdmf_file(dir / "run.xmf").ok());
  {
    const hid_t f = H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    ASSERT_GE(H5Lmove(f, "snapshots/00000/velocity_m_s", f, "snapshots/00000/speed", H5P_DEFAULT, H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  const XdmfReport x = check_xdmf_file(dir / "run.xmf");
  EXPECT_FALSE(x.ok());
  EXPECT_TRUE(contains(x.text(), "snapshots/00000/velocity_m_s")) << x.text();
}

TEST(Xdmf, RodRunFileSidecarResolves) {
  const fs::path dir = scratch_dir("xdmf_rods");
  RodSimulation<double, SpringDashpotFriction> sim(1);
  sim.set_domain({-0.05, -0.05, 0}, {0.05, 0.05, 0.05});
  for (int k = 0; k < 3; ++k) sim.add_rod({0.01 * k, 0, 0.01}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0, 0}, 1.5e-3, 3e-3, 1500, 0);
  sim.time_s = 0.25;
  const RodMixerRunState st;  // no samples
  write_rod_run_file((dir / "rods.h5").string(), RodMixerConfig{}, sim, st, RodStressSummary{}, "report");
  const XdmfReport x = check_xdmf_file(dir / "rods.xmf");
  EXPECT_TRUE(x.ok()) << x.text();
  EXPECT_EQ(x.data_items, 6);  // position, axis, half length, radius, largest stress, id
  EXPECT_TRUE(contains(slurp(dir / "rods.xmf"), "NumberOfElements=\"3\""));
}

// A grid of 5 nodes over n.h5: float64 5 x 3 and 5, int32 5, float32 5, and
// a float64 0 x 9 (a snapshot's contact stresses that were not recorded).
constexpr const char* kGood =
    "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n<Grid Name=\"g\"><Time Value=\"0.5\"/>\n"
    "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"5\"/>\n"
    "<Geometry GeometryType=\"XYZ\"><DataItem Dimensions=\"5 3\" NumberType=\"Float\" Precision=\"8\" "
    "Format=\"HDF\">n.h5:/g/x</DataItem></Geometry>\n"
    "<Attribute Name=\"r\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"5\" NumberType=\"Float\" "
    "Precision=\"8\" Format=\"HDF\">n.h5:/g/r</DataItem></Attribute>\n"
    "<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\"><DataItem Dimensions=\"5\" NumberType=\"Int\" "
    "Precision=\"4\" Format=\"HDF\">n.h5:/g/id</DataItem></Attribute>\n"
    "<Attribute Name=\"f\" Center=\"Node\"><DataItem Dimensions=\"5\" Format=\"HDF\">n.h5:/g/f</DataItem></Attribute>\n"
    "</Grid>\n</Domain>\n</Xdmf>\n";

constexpr const char* kStressOverEmpty =
    "<Attribute Name=\"s\" AttributeType=\"Tensor\" Center=\"Node\"><DataItem Dimensions=\"5 9\" NumberType=\"Float\" "
    "Precision=\"8\" Format=\"HDF\">n.h5:/g/s</DataItem></Attribute>\n</Grid>";

struct Wrong {
  std::string from, to, expected;  // kGood with its first `from` replaced by `to`: a problem containing `expected`
};

const std::vector<Wrong>& wrong_sidecars() {
  static const std::vector<Wrong> w = {
      {"Dimensions=\"5 3\"", "Dimensions=\"4 3\"", "n.h5:/g/x: the dataset's shape is [5 3], the DataItem's Dimensions [4 3]"},
      {"n.h5:/g/x", "n.h5:/g/nothing", "n.h5:/g/nothing: no such dataset"},
      {"n.h5:/g/x", "m.h5:/g/x", "m.h5: cannot open the HDF5 file"},
      {"n.h5:/g/x", "n.h5:/g", "n.h5:/g: not a dataset"},
      {"n.h5:/g/r", "n.h5/g/r", "not of the form file.h5:/path"},
      {"Precision=\"8\" Format=\"HDF\">n.h5:/g/r", "Precision=\"4\" Format=\"HDF\">n.h5:/g/r",
       "the dataset is float64, the DataItem says float32"},
      {"NumberType=\"Int\"", "NumberType=\"Float\"", "the dataset is int32, the DataItem says float32"},
      {"NumberType=\"Int\"", "NumberType=\"UInt\"", "the dataset is int32, the DataItem says uint32"},
      {"Precision=\"4\" Format=\"HDF\">n.h5:/g/id", "Precision=\"8\" Format=\"HDF\">n.h5:/g/id",
       "the dataset is int32, the DataItem says int64"},
      {"Dimensions=\"5\" Format", "Dimensions=\"5\" Precision=\"8\" Format", "the dataset is float32, the DataItem says float64"},
      {"NumberType=\"Int\"", "NumberType=\"Integer\"", "is not a number type"},
      {"Format=\"HDF\">n.h5:/g/r", "Format=\"XML\">n.h5:/g/r", "Format is \"XML\", not \"HDF\""},
      {"NumberOfElements=\"5\"", "NumberOfElements=\"6\"", "not [N 3] of the Topology's N = 6"},
      {"Name=\"r\" AttributeType=\"Scalar\"", "Name=\"r\" AttributeType=\"Vector\"",
       "Attribute r: Dimensions [5] are not [N 3] of a Vector"},
      {"Name=\"f\"", "Name=\"r\"", "the name twice"},
      {"</Grid>", kStressOverEmpty, "n.h5:/g/s: the dataset's shape is [0 9], the DataItem's Dimensions [5 9]"},
      {"Value=\"0.5\"", "Value=\"half\"", "Time Value \"half\" is not a number"},
      {"</Geometry>", "", "not well-formed: line 10: </Grid> closes <Geometry>"},
      {"Precision=\"8\"", "Precision=8", "not well-formed: line 6: '\"' expected"},
      {"</Xdmf>\n", "", "not well-formed: line 12: <Xdmf> is not closed"},
      {"n.h5:/g/r", "n.h5:/g/r&amp;", "not well-formed: line 7: '&' in the text of <DataItem>"},
      {"<Domain>", "<!-- x --><Domain>", "not well-formed: line 3: a comment"},
  };
  return w;
}

TEST(Xdmf, CheckerRefusesWrongSidecars) {
  const fs::path dir = scratch_dir("xdmf_wrong");
  {
    h5::File f = h5::File::create((dir / "n.h5").string());
    const std::vector<double> x(15, 0.5), r(5, 0.002);
    const std::vector<std::int32_t> id{0, 1, 2, 3, 4};
    const std::vector<float> fl(5, 1.0f);
    f.group("/g");
    f.write("/g/x", x.data(), 5, 3);
    f.write("/g/r", r);
    f.write("/g/id", id);
    f.write("/g/f", fl);
    f.write("/g/s", static_cast<const double*>(nullptr), 0, 9);
    f.commit();
  }
  const XdmfReport good = check_xdmf(kGood, dir);
  EXPECT_TRUE(good.ok()) << good.text();
  EXPECT_EQ(good.data_items, 4);
  for (const Wrong& w : wrong_sidecars()) {
    std::string xml = kGood;
    const std::size_t at = xml.find(w.from);
    ASSERT_NE(at, std::string::npos) << w.from;
    xml.replace(at, w.from.size(), w.to);
    const XdmfReport bad = check_xdmf(xml, dir);
    EXPECT_FALSE(bad.ok()) << w.to;
    EXPECT_TRUE(contains(bad.text(), w.expected)) << w.to << " gave:\n" << bad.text();
  }
  EXPECT_FALSE(check_xdmf("<Xdmf/>", dir).ok());  // no DataItem
  EXPECT_TRUE(contains(check_xdmf_file(dir / "none.xmf").text(), "no such file"));
}

}  // namespace
}  // namespace mixstress::testing
