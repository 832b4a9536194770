#pragma once
// A picture the render tests read back: it exists under its final name (no
// .part left), has the size asked for and is not blank; and a count of its
// pixels that pass a colour test (a series drawn, a marker present).
#include <gtest/gtest.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <filesystem>

namespace mixstress::testing {

inline void expect_png(const std::filesystem::path& p, int w, int h) {
  ASSERT_TRUE(std::filesystem::exists(p)) << p;
  EXPECT_FALSE(std::filesystem::exists(p.string() + ".part"));
  vtkNew<vtkPNGReader> r;
  r->SetFileName(p.c_str());
  r->Update();
  int* d = r->GetOutput()->GetDimensions();
  EXPECT_EQ(d[0], w) << p;
  EXPECT_EQ(d[1], h) << p;
  // Not blank: the image's value range is wide.
  double range[2];
  r->GetOutput()->GetScalarRange(range);
  EXPECT_GT(range[1] - range[0], 100) << p;
}

template <class F>
int count_pixels(const std::filesystem::path& p, F&& f) {
  vtkNew<vtkPNGReader> r;
  r->SetFileName(p.c_str());
  r->Update();
  int* d = r->GetOutput()->GetDimensions();
  int n = 0;
  for (int y = 0; y < d[1]; ++y)
    for (int x = 0; x < d[0]; ++x) {
      auto* c = static_cast<unsigned char*>(r->GetOutput()->GetScalarPointer(x, y, 0));
      n += f(c[0], c[1], c[2]);
    }
  return n;
}

}  // namespace mixstress::testing
